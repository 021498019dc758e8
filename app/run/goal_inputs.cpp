// Goal socket and goal file, one dispatch (see goal_inputs.h).
#include "run/goal_inputs.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "run/schema.h"

namespace stereonav::app {

GoalCommand parse_goal_text(const char* text, float* x, float* y) {
  while (*text == ' ' || *text == '\t' || *text == '\n' || *text == '\r') ++text;
  if (std::strncmp(text, "rearm", 5) == 0) return GoalCommand::kRearm;
  if (std::strncmp(text, "cancel", 6) == 0) return GoalCommand::kCancel;
  char* end = nullptr;
  const double a = std::strtod(text, &end);
  if (end == text) return GoalCommand::kNone;
  while (*end == ' ' || *end == ',' || *end == '\t') ++end;
  char* end2 = nullptr;
  const double b = std::strtod(end, &end2);
  if (end2 == end || !std::isfinite(a) || !std::isfinite(b)) return GoalCommand::kNone;
  *x = static_cast<float>(a);
  *y = static_cast<float>(b);
  return GoalCommand::kGoal;
}

GoalCommand dispatch_goal_text(const char* text, const char* source, GoalSink& sink) {
  float x = 0.f, y = 0.f;
  const GoalCommand c = parse_goal_text(text, &x, &y);
  switch (c) {
    case GoalCommand::kGoal: sink.on_goal(x, y, source); break;
    case GoalCommand::kRearm: sink.on_rearm(source); break;
    case GoalCommand::kCancel: sink.on_cancel(source); break;
    case GoalCommand::kNone: sink.on_refused(text, source); break;
  }
  return c;
}

GoalInputs::~GoalInputs() {
  if (socket_fd_ >= 0) {
    ::close(socket_fd_);
    ::unlink(socket_path_.c_str());
  }
}

void GoalInputs::open(const std::string& socket_path, const std::string& file_path) {
  file_path_ = file_path;
  if (socket_path.empty()) return;
  socket_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (socket_fd_ < 0) throw ConfigFileError("goal.socket: cannot create a Unix socket: " + std::string(std::strerror(errno)));
  socket_path_ = socket_path;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socket_path.c_str());
  ::unlink(socket_path.c_str());
  if (::bind(socket_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    throw ConfigFileError("goal.socket: cannot bind " + socket_path + ": " + std::strerror(errno));
  }
  // Sending needs write permission on the socket: the service's group (operators are added to it;
  // docs/deploy.md) may send goals and `rearm`, others not, whatever the umask (the unit's is 027).
  if (::chmod(socket_path.c_str(), 0660) != 0) {
    throw ConfigFileError("goal.socket: cannot set the mode of " + socket_path + ": " + std::strerror(errno));
  }
}

void GoalInputs::poll(std::int64_t now_ns, GoalSink& sink) {
  char buf[256];
  if (socket_fd_ >= 0) {
    for (;;) {
      const ssize_t n = ::recv(socket_fd_, buf, sizeof buf - 1, 0);
      if (n <= 0) break;
      buf[n] = '\0';
      dispatch_goal_text(buf, "socket", sink);
    }
  }
  if (file_path_.empty() || now_ns < next_file_check_ns_) return;
  next_file_check_ns_ = now_ns + kFileCheckPeriodNs;
  struct stat st;
  if (::stat(file_path_.c_str(), &st) != 0 ||
      (st.st_mtim.tv_sec == file_mtime_.tv_sec && st.st_mtim.tv_nsec == file_mtime_.tv_nsec)) {
    return;
  }
  file_mtime_ = st.st_mtim;
  const int fd = ::open(file_path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return;
  buf[n] = '\0';
  // The last non-empty line counts.
  char* line = buf;
  for (char* p = buf; *p != '\0'; ++p) {
    if (*p == '\n' && p[1] != '\0' && p[1] != '\n') line = p + 1;
  }
  dispatch_goal_text(line, "goal file", sink);
}

}  // namespace stereonav::app
