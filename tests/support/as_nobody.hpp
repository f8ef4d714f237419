// Runs part of a test as an unprivileged user, for what root cannot see: a
// file without read permission is readable to root (it bypasses the
// permission bits), so a test of "Permission denied" drops to `nobody` in a
// child process when it runs as root, and runs as it is otherwise.
#pragma once

#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>

namespace afeis::testing {

// Calls `body` in a child process, as uid/gid 65534 when the test runs as
// root; returns what `body` returned (its exit code), or -1 when the child
// could not be made or drop its privileges.
inline int as_nobody(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0)) {
      ::_exit(255);
    }
    ::_exit(body());
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) == 255) return -1;
  return WEXITSTATUS(status);
}

}  // namespace afeis::testing
