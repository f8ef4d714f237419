// Runs the afeis program as a user would, for the CLI tests: a real process
// started from the source root, its exit code and what it printed.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "temp_dir.hpp"

namespace afeis::testing {

struct Outcome {
  int code = -1;
  std::string out;  // stdout and stderr together
};

// Runs the shell command `cmd` and collects what it writes to its stdout.
inline Outcome run_shell(const std::string& cmd) {
  Outcome r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p != nullptr) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return r;
}

// `afeis ARGS` (AFEIS_BINARY, from AFEIS_SOURCE_DIR) with standard input from
// `input`, its redirections `redirect` ("2>&1": both streams in the outcome).
inline Outcome run_afeis_redirected(const std::string& args, const std::string& input, const std::string& redirect) {
  const TempDir dir("cli");
  const std::string in = dir.write("stdin", input);
  return run_shell(std::string("cd '") + AFEIS_SOURCE_DIR + "' && '" + AFEIS_BINARY + "' " + args + " < '" + in +
                   "' " + redirect);
}

// `afeis ARGS` with standard input from `input`: stdout and stderr together.
inline Outcome run_afeis(const std::string& args, const std::string& input = "") {
  return run_afeis_redirected(args, input, "2>&1");
}

// `afeis ARGS` with its standard output sent to `stdout_to` (a file, or
// /dev/full for a full disk): the outcome holds what went to stderr alone.
inline Outcome run_afeis_stdout_to(const std::string& args, const std::string& stdout_to) {
  // 2>&1 first: stderr joins the pipe before stdout leaves it.
  return run_afeis_redirected(args, "", "2>&1 > '" + stdout_to + "'");
}

}  // namespace afeis::testing
