// Fuzzes the command line's parsing and checks: the input is the arguments,
// separated by NUL bytes. Nothing is run (CliMain's parse_only).
#include <string>
#include <vector>

#include "commands.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args{"mstep"};
  std::string arg;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(arg);
      arg.clear();
    } else {
      arg.push_back(static_cast<char>(data[i]));
    }
  }
  if (!arg.empty()) args.push_back(arg);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  const int code = mstep::CliMain(static_cast<int>(argv.size()), argv.data(), /*parse_only=*/true);
  if (code != 0 && code != 2) std::abort();  // 0: fine or --help; 2: bad input, said on one line
  return 0;
}
