// Runs a piece of a test in a forked child, so that a crash (the stack overflow a parser test
// guards against) fails that test only, not the whole test binary.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <functional>
#include <string>

namespace stereonav::test {

struct ChildOutcome {
  bool exited = false;  // false: the child was killed by a signal (or could not report)
  std::string text;     // what `body` returned, when it exited
};

// `body` runs in the child; its returned text comes back through a pipe.
inline ChildOutcome in_child(const std::function<std::string()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid < 0) return {};
  if (pid == 0) {
    ::close(fds[0]);
    const std::string msg = body();
    const ssize_t n = ::write(fds[1], msg.data(), msg.size());
    ::_exit(n == static_cast<ssize_t>(msg.size()) ? 0 : 1);
  }
  ::close(fds[1]);
  std::string got;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ChildOutcome r;
  r.exited = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (r.exited) r.text = got;
  return r;
}

}  // namespace stereonav::test
