// The planning costmap: which cells a robot of a given size may occupy, and what each cell costs.
// Built from a trinary map (StateGrid) with the exact distance transform: a cell whose centre lies
// closer to a blocked square than the lethal radius is lethal; beyond it a decaying cost keeps
// clearance (nav2's inflation layer, with an exact distance instead of a propagated one).
#pragma once

#include <cstdint>

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/distance_transform.h"

namespace stereonav::plan {

// A point of the map frame (metres).
struct Point2 {
  float x_m = 0.0f;
  float y_m = 0.0f;
};

// Cell costs (nav2's conventions, so pictures and tools read the same).
namespace cost {
constexpr std::uint8_t kFree = 0;
constexpr std::uint8_t kMaxInflated = 252;  // highest cost a robot centre may still stand on
constexpr std::uint8_t kLethal = 253;       // robot centre here: the robot overlaps a blocked cell
constexpr std::uint8_t kObstacle = 254;     // the cell itself is occupied (or out of bounds)
constexpr std::uint8_t kUnknown = 255;      // unknown and not allowed
}  // namespace cost

// Clearances equal to the lethal radius up to this (metres) count as equal: float rounding of
// e.g. 3.5 cells x 0.1 m must not close a passage exactly as wide as required.
constexpr float kClearanceToleranceM = 1e-4f;

struct InflationConfig {
  float robot_radius_m = 0.30f;       // the robot's circumscribed radius
  float drift_margin_m = 0.05f;       // odometry drift / control error allowance (paper 3.5)
  float min_passage_width_m = 0.70f;  // narrower passages are closed (paper: 7 cells of 0.1 m)
  float inflation_m = 0.50f;          // decaying cost extends this far beyond the lethal radius
  float cost_decay_per_m = 3.0f;      // cost = 252 * exp(-decay * (distance - lethal radius))
  bool allow_unknown = false;         // unknown cells traversable (as free) when set
  // With allow_unknown: unknown cells whose centre lies this close to an occupied cell are blocked
  // all the same: the unseen rest of what was seen (a wall's end and back face, a box's far side),
  // so a path does not hug an obstacle the map believes one cell thick. The cells under the robot
  // (build()'s `robot`) stay open: it stands there. 0: off.
  float unknown_shadow_m = 0.0f;

  // A robot centre closer than this to a blocked square collides (or breaks the width rule).
  float lethal_radius_m() const {
    const float r = robot_radius_m + drift_margin_m, w = 0.5f * min_passage_width_m;
    return r > w ? r : w;
  }
};
ConfigError validate(const InflationConfig& c);

class Costmap {
 public:
  Costmap() = default;
  // Buffers for maps up to max_width x max_height cells. Init-time only.
  Costmap(int max_width, int max_height) { reserve_at_init(max_width, max_height); }
  void reserve_at_init(int max_width, int max_height);

  // Builds the costs from states with config c. kInvalidArgument for a bad config or a map
  // larger than the init size (the costmap is then empty: nothing is traversable). No allocation.
  // `stale` (optional, per cell like states: the occupancy grid's stale()): non-zero cells are
  // blocked like unknown ones in the shadow, but for those under the robot.
  // After a build of the same geometry and config, only the cells within the clearance cap of
  // what changed are recomputed (the same values a whole rebuild gives), nothing when nothing did.
  Status build(const map::StateGrid& states, const InflationConfig& c, const Point2* robot = nullptr,
               const std::uint8_t* stale = nullptr);

  // What the last build() did: everything, a window round what changed, or nothing.
  enum class Update : std::uint8_t { kFull, kWindow, kUnchanged, kFailed };
  struct BuildInfo {
    Update update = Update::kFailed;
    std::size_t cells_recomputed = 0;  // costs written (the window's cells; all for kFull)
  };
  const BuildInfo& last_build() const { return last_build_; }
  // Forgets the last build: the next one recomputes every cell (benchmarks of a whole build).
  void invalidate() { incremental_ok_ = false; }

  const map::GridGeometry& geometry() const { return cost_.geometry(); }
  const InflationConfig& config() const { return config_; }
  // Changes whenever a build() changed the costs or clearances: what was computed from them (the
  // planner's reachability labels) can tell whether it is still current.
  std::uint64_t build_count() const { return build_count_; }
  float lethal_radius_m() const { return config_.lethal_radius_m(); }
  // Clearances are exact up to this (lethal radius + inflation + 0.5 m) and saturate there: nothing
  // farther changes a cost, and the cap keeps open space out of the distance transform's work.
  float clearance_cap_m() const { return cap_m_; }
  // Per cell: 0..252 traversable, 253 lethal, 254 obstacle, 255 unknown (see cost::).
  const map::Grid<std::uint8_t>& costs() const { return cost_; }
  // Per cell: metres from the cell centre to the nearest blocked cell's square (0 in blocked
  // cells), saturating at clearance_cap_m(). The TEB's clearance field.
  const map::Grid<float>& clearance_m() const { return clearance_; }
  // Per cell: 1 when blocked (occupied, or unknown and not allowed).
  const std::uint8_t* blocked() const { return blocked_.data(); }

  bool traversable(int i, int j) const {
    return cost_.geometry().contains(i, j) && cost_.at(i, j) <= cost::kMaxInflated;
  }

  // Exact minimum distance (metres) from the segment p0-p1 (map frame) to any blocked square within
  // `search_m` of it; returns search_m when none is that close. Outside the map counts as blocked.
  float segment_clearance_m(float x0, float y0, float x1, float y1, float search_m) const;

 private:
  // The last build's cell classes (0 not blocked, 1 blocked, 2 blocked and unknown: what a cost
  // depends on besides the distances), diffed against the next build's.
  bool same_inputs(const map::GridGeometry& g, const InflationConfig& c) const;
  Status build_whole(const map::GridGeometry& g, bool unknown_blocks, float cap_cells);
  Status build_window(const map::GridGeometry& g, DistanceTransform::Window changed, bool unknown_blocks,
                      float cap_cells);
  void set_cost_table(const InflationConfig& c, float res);

  InflationConfig config_;
  std::uint64_t build_count_ = 0;
  BuildInfo last_build_;
  bool incremental_ok_ = false;  // class_, clearance_ and cost_ hold a whole build for config_
  FixedVector<std::uint8_t> class_;
  FixedVector<std::uint8_t> row_diff_;  // one row's class changes
  FixedVector<float> scratch_;  // a window's squared distances; the shadow's distance field
  float cap_m_ = 0.0f;
  DistanceTransform edt_;
  FixedVector<std::uint8_t> blocked_;
  map::Grid<float> clearance_;
  map::Grid<std::uint8_t> cost_;
  FixedVector<std::uint8_t> cost_by_quarter_d2_;  // cost for squared distance in quarter cells^2
  float table_lethal_ = -1.0f, table_reach_ = -1.0f, table_decay_ = -1.0f, table_res_ = -1.0f;  // what it was built for
};

}  // namespace stereonav::plan
