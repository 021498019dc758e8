// The e-stop latch across restarts (run.state_dir / $STATE_DIRECTORY): a file while latched, and
// the marker of a run in progress (left behind by a crash, SIGKILL or a watchdog abort), so that
// such a start begins latched and the operator re-arms. Paths built at init; no allocation later.
#pragma once

#include <string>

namespace stereonav::app {

class LatchStore {
 public:
  static constexpr const char* kLatchFile = "estop-latched";
  static constexpr const char* kRunningFile = "running";

  // Init: creates `state_dir` ("" = not persisted). Throws ConfigFileError naming run.state_dir.
  void open(const std::string& state_dir);
  bool persisted() const { return !running_path_.empty(); }

  // At start: true when the previous run left its latch or its marker (*unclean: the marker).
  bool start_latched(bool* unclean) const;
  // This run's marker (throws ConfigFileError when it cannot be written); removed by end_clean().
  void mark_running();
  void end_clean();

  // The latch on disk follows the gate's; false when the file could not be updated (errno set).
  bool persist(bool latched);
  bool on_disk() const { return on_disk_; }
  const std::string& latch_path() const { return latch_path_; }
  const std::string& running_path() const { return running_path_; }

 private:
  std::string latch_path_, running_path_;
  bool on_disk_ = false;
};

}  // namespace stereonav::app
