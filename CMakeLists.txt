cmake_minimum_required(VERSION 3.16)
project(mstep VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Debian's mujocoConfig.cmake names a qhull include folder that its packages
# do not install, so the library is found directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(mujoco::mujoco UNKNOWN IMPORTED)
set_target_properties(mujoco::mujoco PROPERTIES
  IMPORTED_LOCATION ${MUJOCO_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${MUJOCO_INCLUDE_DIR})
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glfw3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

add_library(mstep
  src/balance.cc
  src/config.cc
  src/controller.cc
  src/momentum_controller.cc
  src/nnls.cc
  src/robot.cc
  src/simulation.cc
)
target_include_directories(mstep PUBLIC include PRIVATE src)
target_link_libraries(mstep PUBLIC mujoco::mujoco Eigen3::Eigen yaml-cpp fmt::fmt)
target_compile_definitions(mstep PRIVATE MSTEP_DATA_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(mstep PRIVATE -Wall -Wextra)

# Rendering: MuJoCo's mjv/mjr in a GLFW context (hidden for offscreen video).
add_library(mstep_render src/render.cc src/viewer.cc)
target_include_directories(mstep_render PUBLIC include)
target_link_libraries(mstep_render PUBLIC mstep glfw)

add_executable(mstep_cli apps/mstep.cc apps/bench.cc apps/commands.cc apps/render_command.cc apps/paper_command.cc)
set_target_properties(mstep_cli PROPERTIES OUTPUT_NAME mstep)
target_link_libraries(mstep_cli PRIVATE mstep mstep_render CLI11::CLI11)

enable_testing()
include(GoogleTest)
set(MSTEP_TESTS model nnls robot momentum_controller balance config controller push_recovery stepping cli figures viewer)
foreach(name ${MSTEP_TESTS})
  if(EXISTS ${CMAKE_SOURCE_DIR}/tests/test_${name}.cc)
    add_executable(test_${name} tests/test_${name}.cc)
    target_link_libraries(test_${name} PRIVATE mstep mstep_render GTest::gtest GTest::gtest_main)
    target_include_directories(test_${name} PRIVATE src tests)
    target_compile_definitions(test_${name} PRIVATE
      MSTEP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      MSTEP_BINARY="$<TARGET_FILE:mstep_cli>")
    gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endif()
endforeach()

if(benchmark_FOUND)
  add_executable(bench_controller bench/bench_controller.cc)
  target_link_libraries(bench_controller PRIVATE mstep benchmark::benchmark)
endif()
