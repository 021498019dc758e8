// The persisted e-stop latch (see latch_store.h).
#include "run/latch_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "run/schema.h"

namespace stereonav::app {

namespace fs = std::filesystem;

namespace {
bool write_small_file(const char* path, const char* text) {
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const std::size_t n = std::strlen(text);
  const bool ok = ::write(fd, text, n) == static_cast<ssize_t>(n) && ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}
}  // namespace

void LatchStore::open(const std::string& state_dir) {
  if (state_dir.empty()) return;
  std::error_code ec;
  fs::create_directories(state_dir, ec);
  if (ec) throw ConfigFileError("run.state_dir: cannot create " + state_dir + ": " + ec.message());
  latch_path_ = (fs::path(state_dir) / kLatchFile).string();
  running_path_ = (fs::path(state_dir) / kRunningFile).string();
}

bool LatchStore::start_latched(bool* unclean) const {
  if (!persisted()) return false;
  const bool latched_before = ::access(latch_path_.c_str(), F_OK) == 0;
  *unclean = ::access(running_path_.c_str(), F_OK) == 0;
  return latched_before || *unclean;
}

void LatchStore::mark_running() {
  if (!persisted()) return;
  if (!write_small_file(running_path_.c_str(), "running\n")) {
    throw ConfigFileError("run.state_dir: cannot write " + running_path_ + ": " + std::strerror(errno));
  }
}

void LatchStore::end_clean() {
  if (persisted()) ::unlink(running_path_.c_str());
}

bool LatchStore::persist(bool latched) {
  on_disk_ = latched;
  if (latch_path_.empty()) return true;
  return latched ? write_small_file(latch_path_.c_str(), "latched\n")
                 : (::unlink(latch_path_.c_str()) == 0 || errno == ENOENT);
}

}  // namespace stereonav::app
