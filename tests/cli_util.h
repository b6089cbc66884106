// Running the mstep command from tests.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace mstep::test {

struct CliResult {
  int code;         // exit code, -1 if it did not exit normally
  std::string out;  // stdout and stderr
};

// env: VAR=value assignments for the command, if any.
inline CliResult RunCli(const std::string& args, const std::string& env = "") {
  const std::string cmd =
      (env.empty() ? "" : "env " + env + " ") + std::string(MSTEP_BINARY) + " " + args + " 2>&1";
  CliResult r{0, ""};
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p)) r.out += buf;
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace mstep::test
