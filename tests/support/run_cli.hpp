#pragma once
// Runs the `skinlaser` executable as a user would (through the shell), capturing its output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace skinlaser::test {

struct RunResult {
  int status = -1;
  std::string output;  ///< stdout and stderr
};

inline RunResult runSkinlaser(const std::string& args) {
  RunResult r;
  const std::string cmd = std::string(LASER_BINARY) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.output.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace skinlaser::test
