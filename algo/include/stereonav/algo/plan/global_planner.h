// Global shortest path (paper eq. 10) over the costmap: A* on the 8-connected grid with an exact
// bucket queue sized at init, then string-pulling into straight segments that keep at least the
// clearance the cell path had. Unreachable goals (behind a passage narrower than the robot's
// width, inside an obstacle, or cut off) give the path to the reachable cell closest to the goal
// and reachable = false (Fig. 5d). Which cells are reachable is known before searching
// (reachability.h, once per costmap build): an unreachable goal's closest reachable cells are
// found from the labelled runs, and A* goes to them, instead of expanding everything reachable.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/reachability.h"

namespace stereonav::plan {

struct GlobalPlannerConfig {
  float cost_weight = 0.25f;        // step cost = length * (1 + cost_weight * cell cost / 252)
  float max_escape_m = 1.0f;        // start inside the inflation: escape to a free cell at most this far
  float keep_clearance_m = 0.15f;   // shortcuts stay this far beyond the lethal radius where the cell path did
  bool smooth = true;               // string-pull the cell path into straight segments
  // Reachability first (the default): an unreachable goal costs a pass over the costmap's runs and
  // a search to its closest reachable cells. false: the search alone finds out, expanding every
  // reachable cell (the planner before; tests and benchmarks compare the two).
  bool reachability = true;
};
ConfigError validate(const GlobalPlannerConfig& c);

enum class PlanOutcome : std::uint8_t {
  kReachedGoal,        // path ends at the goal
  kClosestReachable,   // goal unreachable: path ends at the reachable cell closest to it
  kStartOutsideMap,    // refused: start is not on the map
  kStartInObstacle,    // refused: start cell is occupied
  kStartTrapped,       // refused: start is in the inflation with no free cell within max_escape_m
  kGoalOutsideMap,     // goal off the map: planned to the closest reachable cell, reachable = false
  kInvalid,            // bad config, empty costmap, NaN coordinates
  kPathCapacity,       // the path did not fit its buffer (counted), no path returned
};
const char* to_string(PlanOutcome o);

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kInvalid;
  bool reachable = false;        // the path ends at the goal
  bool has_path = false;         // a path (possibly to the closest reachable point) was produced
  bool escaped_start = false;    // the path begins by leaving the inflation around the start
  Point2 end;                    // where the path ends (the goal, or the closest reachable point)
  float path_length_m = 0.0f;    // along the straight segments
  float cell_path_length_m = 0.0f;  // along the 8-connected cell path before smoothing
  float min_clearance_m = 0.0f;  // exact: segments (after any escape) to the nearest blocked square, up to Costmap::clearance_cap_m()
  std::uint32_t expanded = 0;    // cells expanded by A*
  std::uint64_t cost = 0;        // the cell path's search cost (1/1024 cell of length, weighted by cell cost)
  bool reachability_used = false;  // the goal's reachability came from the labelled runs
};

class GlobalPlanner {
 public:
  // Buffers for maps up to max_width x max_height cells. Init-time only.
  GlobalPlanner(int max_width, int max_height, const GlobalPlannerConfig& c = {});

  // Plans on `cm` from start to goal (map frame). Fills result; allocates nothing.
  // kOk when a path exists (result.reachable tells whether it reaches the goal); kInvalidArgument
  // for refused or invalid queries (result.outcome says why); kCapacityExceeded for path overflow.
  Status plan(const Costmap& cm, Point2 start, Point2 goal, PlanResult* result);

  // The last plan's vertices, start first: straight segments between them are collision-free.
  const FixedVector<Point2>& path() const { return path_; }
  // The last plan's 8-connected cell path (cell indices), start first.
  const FixedVector<std::int32_t>& cells() const { return cells_; }
  const GlobalPlannerConfig& config() const { return config_; }
  void set_config(const GlobalPlannerConfig& c) { config_ = c; }

 private:
  // targets (n_targets > 0): A* to the nearest of these cells instead of the goal cell.
  bool search(const Costmap& cm, std::int32_t start, std::int32_t goal_i, std::int32_t goal_j, bool escape,
              std::int32_t* end_cell, const std::int32_t* targets = nullptr, std::size_t n_targets = 0);
  bool smooth(const Costmap& cm, Point2 start, Point2 end, bool end_exact, std::size_t escape_cells);

  GlobalPlannerConfig config_;
  // Per cell search state, split hot (read for every neighbour) from cold (queue links, parent).
  // A cell's state is valid iff tag >> 1 == the current search's stamp_; tag & 1 = closed. Costs
  // are integers in 1/1024 cell, rounded up so the octile heuristic (rounded down) stays
  // consistent: A* stays exact and f never decreases, which lets a bucket queue (Dial) replace the
  // heap: O(1) push, decrease and pop.
  struct Hot {
    std::uint32_t tag;
    std::uint32_t g;  // cost from the start, 1/1024 cell
  };
  struct Link {
    std::int32_t next, prev;  // doubly linked bucket list (-1 ends); prev = -2 - bucket for a head
  };
  void bucket_insert(std::int32_t cell, std::uint32_t f);
  void bucket_remove(std::int32_t cell);
  std::uint32_t stamp_ = 0;  // < 2^31
  FixedVector<Hot> hot_;
  FixedVector<Link> links_;
  FixedVector<std::uint8_t> parent_;  // direction (0..7) towards the parent; 8 = root
  FixedVector<std::int32_t> bucket_head_;  // circular: bucket f % size holds the cells with that f
  std::size_t queued_ = 0;
  FixedVector<std::int32_t> cells_;
  FixedVector<std::int32_t> scratch_cells_;
  FixedVector<Point2> path_;
  Reachability reach_;
  std::uint32_t expanded_ = 0;
  std::uint64_t end_g_ = 0;  // the search's cost to its end cell
};

}  // namespace stereonav::plan
