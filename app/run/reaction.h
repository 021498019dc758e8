// Reaction time (summary.json `reaction`): an obstacle appears when a camera frame shows it (the
// simulator says which boxes a frame shows, SimHooks::shown_obstacles) inside the corridor the
// robot's path ahead sweeps: a box that stands still the first time a frame shows it (a box seen
// before is in the map already), a moving box whenever it comes into the way. Measured from that
// frame's capture to the send of the first setpoint that reacts (a new plan, a slowdown, a stop)
// once the map holds it (a moving box: an occupied cell in its footprint; one standing still:
// more of them than before the capture). Time between cycles is the
// loop clock's (simulated time on the sim board) or the cycle's wall-clock compute when that was
// longer (an overrun a real loop would have); in the last cycle the wall-clock compute up to the
// send. On a real clock that sum is the real latency; in simulated time it adds the compute that
// is free there. Sized at init; nothing allocates after (report() aside).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/costmap.h"  // plan::Point2

namespace stereonav::app {

// A box a frame shows (footprint in the map frame).
struct ShownObstacle {
  std::uint32_t id = 0;
  bool moving = false;
  float min_x_m = 0.f, min_y_m = 0.f, max_x_m = 0.f, max_y_m = 0.f;
};

// The robot's path ahead: from the robot through the path's remaining points; `corridor_m` is how
// near to it an obstacle counts as in the way (no points: nothing is).
struct PathAhead {
  float robot_x_m = 0.f, robot_y_m = 0.f;
  const plan::Point2* points = nullptr;
  std::size_t count = 0;
  float corridor_m = 0.f;
};
// Distance (m) from the segment a-b to the rectangle; 0 when they touch.
float segment_rect_distance(float ax, float ay, float bx, float by, const ShownObstacle& r);

struct ObstacleAppearance {
  std::uint32_t id = 0;
  std::uint64_t frame_sequence = 0;
  std::int64_t stamp_ns = 0;  // capture, loop clock
  float min_x_m = 0.f, min_y_m = 0.f, max_x_m = 0.f, max_y_m = 0.f;  // footprint, map frame
};

struct ReactionReport {
  std::uint64_t appeared = 0;     // appearances seen
  std::uint64_t events = 0;       // of those, reacted to (the statistics are over these)
  std::uint64_t unmapped = 0;     // never in the map within give_up_s
  std::uint64_t unreacted = 0;    // in the map, but no reacting setpoint within give_up_s
  std::uint64_t dropped = 0;      // more pending at once than the meter holds, or ids beyond it
  double p50_ms = 0.0, max_ms = 0.0;
  double mapped_p50_ms = 0.0;     // capture -> the cycle whose map holds it (loop clock)
  std::uint64_t cycles_max = 0;   // control cycles from the capture's to the reacting one
};

class ReactionMeter {
 public:
  static constexpr double kGiveUpS = 5.0;
  // Box ids below `ids`; at most `pending` appearances followed at once, `history` results kept.
  // Allocates.
  void init(std::size_t ids = 256, std::size_t pending = 16, std::size_t history = 256);

  // A cycle begins at loop time now_ns; the previous one's wall-clock compute took prev_compute_ns.
  void cycle_start(std::int64_t now_ns, std::int64_t prev_compute_ns);
  // The frame `seq`, captured at stamp_ns, shows `shown`; `map_before` is the map before it is
  // integrated. Returns how many appearances it starts (newest(0) .. newest(n - 1)).
  std::size_t frame(std::uint64_t seq, std::int64_t stamp_ns, const ShownObstacle* shown, std::size_t n,
                    const PathAhead& path, const map::StateGrid& map_before);
  const ObstacleAppearance& newest(std::size_t k) const { return pending_[count_ - 1 - k].a; }
  // After this cycle's map update: which pending ones the map now holds (an occupied cell whose
  // centre lies in the footprint grown by one cell).
  void map_updated(const map::StateGrid& states);
  // A setpoint sent compute_ns of wall-clock time into the cycle; `reacts`: it is a new plan, a
  // slowdown or a stop. Returns the appearance it completed (the first, oldest), or null.
  const ObstacleAppearance* setpoint(bool reacts, std::int64_t compute_ns, double* reaction_ms);
  std::size_t pending() const { return count_; }

  ReactionReport report() const;  // output time: allocates

 private:
  struct Pending {
    ObstacleAppearance a;
    std::int64_t elapsed_ns = 0;  // since capture, up to this cycle's start
    std::int64_t mapped_ns = -1;  // elapsed when the map first held it
    std::int64_t cycles = 0;
    std::uint32_t baseline = 0;   // occupied cells in the footprint before the capture's frame
  };
  void remove(std::size_t k);
  void appeared(const ObstacleAppearance& a);
  static std::uint32_t occupied_in(const map::StateGrid& states, const ObstacleAppearance& a);

  std::vector<std::uint8_t> in_way_;  // per box id: bit 0 this frame, bit 1 the previous one showed
                                      // it in the way; bit 2 some frame showed it
  std::vector<Pending> pending_;  // [0, count_) in use, oldest first
  std::size_t count_ = 0;
  std::vector<double> reaction_ms_, mapped_ms_;  // reserved at init; full: the oldest kept
  std::int64_t last_now_ns_ = 0;
  bool started_ = false;
  ObstacleAppearance done_;
  ReactionReport r_;
};

}  // namespace stereonav::app
