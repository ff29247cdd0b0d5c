// For tests that run a command line (graspctl, a shell pipeline): its standard output and its wait status.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace graspd::testing {

struct CommandResult {
  std::string out;   // everything the command wrote to stdout
  int status = -1;   // the wait status pclose returned (-1 when the command could not start)
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t n = 0; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  r.status = ::pclose(p);
  return r;
}

}  // namespace graspd::testing
