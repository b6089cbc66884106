cmake_minimum_required(VERSION 3.18)
project(mstep VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MSTEP_PYTHON "Build the Python extension (mstep._core)" ON)
option(MSTEP_TESTS "Build the C++ tests and benchmarks" ON)
option(MSTEP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MSTEP_FUZZ "Build the libFuzzer targets (clang)" OFF)

if(MSTEP_FUZZ)
  # The whole of mstep instrumented for the fuzzers' coverage, with the sanitizers.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(MSTEP_SANITIZED)
endif()
if(MSTEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # The sanitizers own malloc: the tests that count allocations skip.
  add_compile_definitions(MSTEP_SANITIZED)
endif()

# One MuJoCo for C++ and Python: the libmujoco and headers that the `mujoco`
# wheel ships (its version is pinned in pyproject.toml). CMake asks the Python
# interpreter where that package lies.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import mujoco, os; print(os.path.dirname(mujoco.__file__)); print(mujoco.__version__); print(os.path.dirname(mujoco.HEADERS_DIR))"
  OUTPUT_VARIABLE _mujoco_info
  RESULT_VARIABLE _mujoco_found
  OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _mujoco_found EQUAL 0)
  message(FATAL_ERROR "The Python package `mujoco` is not importable by ${Python_EXECUTABLE}; "
                      "run scripts/setup.sh or `pip install mujoco`.")
endif()
string(REPLACE "\n" ";" _mujoco_info "${_mujoco_info}")
list(GET _mujoco_info 0 MUJOCO_PACKAGE_DIR)
list(GET _mujoco_info 1 MUJOCO_VERSION)
list(GET _mujoco_info 2 MUJOCO_INCLUDE_DIR)
# Looked up again at each configure: a build folder configured for another MuJoCo
# release keeps that release's library in its cache.
unset(MUJOCO_LIBRARY CACHE)
find_library(MUJOCO_LIBRARY NAMES mujoco.so.${MUJOCO_VERSION} libmujoco.so.${MUJOCO_VERSION}
             PATHS "${MUJOCO_PACKAGE_DIR}" NO_DEFAULT_PATH REQUIRED)
file(READ "${CMAKE_SOURCE_DIR}/pyproject.toml" _pyproject)
string(REGEX MATCH "\"mujoco==([0-9.]+)\"" _pin "${_pyproject}")
if(NOT CMAKE_MATCH_1 STREQUAL MUJOCO_VERSION)
  message(FATAL_ERROR "pyproject.toml pins mujoco==${CMAKE_MATCH_1}, but ${Python_EXECUTABLE} "
                      "has mujoco ${MUJOCO_VERSION}")
endif()
message(STATUS "MuJoCo ${MUJOCO_VERSION} from ${MUJOCO_PACKAGE_DIR}")
add_library(mujoco::mujoco SHARED IMPORTED)
set_target_properties(mujoco::mujoco PROPERTIES
  IMPORTED_LOCATION ${MUJOCO_LIBRARY}
  IMPORTED_SONAME libmujoco.so.${MUJOCO_VERSION}
  INTERFACE_INCLUDE_DIRECTORIES ${MUJOCO_INCLUDE_DIR})
# Build-tree binaries find the wheel's libmujoco through their RPATH.
set(CMAKE_BUILD_RPATH "${MUJOCO_PACKAGE_DIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glfw3 REQUIRED)

add_library(mstep STATIC
  src/balance.cc
  src/config.cc
  src/controller.cc
  src/envelope.cc
  src/momentum_controller.cc
  src/nnls.cc
  src/reach.cc
  src/robot.cc
  src/simulation.cc
  src/stepping_geometry.cc
  src/tune.cc
)
target_include_directories(mstep PUBLIC include PRIVATE src)
find_package(Threads REQUIRED)
target_link_libraries(mstep PUBLIC mujoco::mujoco Eigen3::Eigen yaml-cpp fmt::fmt Threads::Threads)
target_compile_definitions(mstep PRIVATE MSTEP_DATA_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(mstep PRIVATE -Wall -Wextra)

# Rendering: MuJoCo's mjv/mjr in a GLFW context (hidden for offscreen video).
add_library(mstep_render STATIC src/render.cc src/viewer.cc)
target_include_directories(mstep_render PUBLIC include)
target_link_libraries(mstep_render PUBLIC mstep glfw)

# The command line, as a library so that the Python package's `mstep` command
# runs the very same code.
add_library(mstep_cli_lib STATIC apps/mstep.cc apps/bench.cc apps/commands.cc
            apps/render_command.cc apps/paper_command.cc)
target_include_directories(mstep_cli_lib PUBLIC apps)
target_link_libraries(mstep_cli_lib PUBLIC mstep mstep_render CLI11::CLI11)

add_executable(mstep_cli apps/main.cc)
set_target_properties(mstep_cli PROPERTIES OUTPUT_NAME mstep)
target_link_libraries(mstep_cli PRIVATE mstep_cli_lib)

if(MSTEP_PYTHON)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC python/mstep_core.cc)
  target_link_libraries(_core PRIVATE mstep_cli_lib)
  target_compile_definitions(_core PRIVATE MSTEP_MUJOCO_VERSION="${MUJOCO_VERSION}")
  # Installed beside the `mujoco` package: site-packages/mstep/_core.so loads
  # site-packages/mujoco/libmujoco.so.<version>, the one `import mujoco` loads.
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../mujoco")
  install(TARGETS _core LIBRARY DESTINATION mstep)
  install(DIRECTORY models config scenarios plots DESTINATION mstep/data)
endif()

if(MSTEP_FUZZ)
  # Coverage-guided fuzzing of the input loaders and the command line's
  # parsing (fuzz/README.md); each target with ASan and UBSan.
  foreach(target scenario config robot cli)
    add_executable(fuzz_${target} fuzz/fuzz_${target}.cc)
    target_link_libraries(fuzz_${target} PRIVATE mstep_cli_lib)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_definitions(fuzz_${target} PRIVATE MSTEP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

if(MSTEP_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark QUIET)
  enable_testing()
  include(GoogleTest)
  set(MSTEP_TESTS model nnls robot reach momentum_controller balance config controller stepping_geometry envelope tune simulation push_recovery stepping cli figures viewer)
  foreach(name ${MSTEP_TESTS})
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/test_${name}.cc)
      add_executable(test_${name} tests/test_${name}.cc)
      target_link_libraries(test_${name} PRIVATE mstep_cli_lib GTest::gtest GTest::gtest_main)
      target_include_directories(test_${name} PRIVATE src tests)
      target_compile_definitions(test_${name} PRIVATE
        MSTEP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        MSTEP_BINARY="$<TARGET_FILE:mstep_cli>"
        MSTEP_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
    endif()
  endforeach()

  # Speed is measured without the sanitizers' instrumentation only.
  if(benchmark_FOUND AND NOT MSTEP_SANITIZE)
    add_executable(bench_controller bench/bench_controller.cc)
    target_link_libraries(bench_controller PRIVATE mstep benchmark::benchmark)
    # Stage 1's solver against MuJoCo's box QP and, where installed, ProxSuite's
    # ProxQP, and stage 2's against ProxQP: its PyPI wheel (the dev extra)
    # carries the headers and CMake files in cmeel's prefix in site-packages,
    # with cereal's (cmeel-cereal).
    add_executable(bench_stage1 bench/bench_stage1.cc)
    target_link_libraries(bench_stage1 PRIVATE mstep benchmark::benchmark)
    add_executable(bench_stage2 bench/bench_stage2.cc)
    target_link_libraries(bench_stage2 PRIVATE mstep benchmark::benchmark)
    execute_process(
      COMMAND "${Python_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
      OUTPUT_VARIABLE _purelib OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND CMAKE_PREFIX_PATH "${_purelib}/cmeel.prefix")
    find_package(proxsuite CONFIG QUIET COMPONENTS proxsuite)
    if(proxsuite_FOUND)
      message(STATUS "ProxSuite ${proxsuite_VERSION}: bench_stage1 and bench_stage2 measure ProxQP too")
      foreach(_bench bench_stage1 bench_stage2)
        target_link_libraries(${_bench} PRIVATE proxsuite::proxsuite)
        target_compile_definitions(${_bench} PRIVATE MSTEP_HAVE_PROXSUITE)
      endforeach()
    endif()
  endif()
endif()
