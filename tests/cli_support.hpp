// Running the built `mforge` binary from the integration tests.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace mforge::testing {

struct CommandResult {
  int code = -1;     // exit code (-1 when the process did not exit normally)
  std::string out;   // stdout, plus stderr when captured
};

// Runs `mforge ARGS`; stderr is discarded unless capture_stderr.
inline CommandResult runMforge(const std::string& args, bool capture_stderr = false) {
  std::string cmd = std::string(MFORGE_EXE) + " " + args + (capture_stderr ? " 2>&1" : " 2>/dev/null");
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mforge::testing
