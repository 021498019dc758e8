// The composition root of `stereonav replay` (docs/recording.md): a recorded run's setup (board,
// config and scenario texts from the recording's metadata) and its inputs as the loop's ports: the
// cycle times on a fake clock, the camera frames, the CAN frames the drive received (into the
// unmodified driver, through the same tap), the e-stop line, the operator's goals and re-arms,
// and on the sim board the simulator's pose. Nothing is simulated: the same loop code runs on the
// recorded inputs, and each frame the driver sends is compared with the recorded one.
//
// The recording is read whole at init (allocates); the ports allocate nothing per cycle.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "run/config.h"
#include "run/loop.h"

namespace stereonav::app {

class ReplayBoard;

// What the replay found against the recording.
struct ReplayReport {
  std::uint64_t cycles_recorded = 0;
  std::uint64_t cycles_replayed = 0;     // cycles that found their recorded inputs
  std::uint64_t frames_recorded = 0;     // camera frames with images
  std::uint64_t can_rx_recorded = 0, can_rx_delivered = 0;
  std::uint64_t can_tx_recorded = 0, can_tx_compared = 0, can_tx_mismatched = 0, can_tx_extra = 0;
  std::string diverged;        // why the replay left the recording (a cycle time, a missing image): empty when it did not
  std::string first_mismatch;  // the first sent frame that differed from the recorded one
};

struct ReplaySetup {
  BoardConfig board;
  RunConfig config;
  std::string board_source, scenario_name;
};

// Reads `path`: throws ConfigFileError naming what the recording lacks (no setup metadata, images
// decimated, dropped messages, a board replay cannot rebuild).
std::shared_ptr<ReplayBoard> compose_replay(const std::string& path, ReplaySetup* setup, RunPorts* ports);
ReplayReport replay_report(const ReplayBoard& board);

}  // namespace stereonav::app
