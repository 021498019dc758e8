// The occupancy grid: obstacle and floor points of each frame (robot frame) become integer log-odds
// evidence per 2-D cell of the map frame, as a fixed world map or a robot-centred rolling window.
// Obstacle points hit their cell (eq. 9); floor cells and the cells along the rays from the sensor
// cell to every point are misses; unobserved evidence can decay toward the recorded prior.
// All memory is sized in the constructor; integrate(), recenter(), to_states() never allocate.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/fixed/status.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/common/pose2.h"

namespace stereonav::map {

// Evidence e is log-odds in units of 0.1 nat: P(occupied) = 1 / (1 + exp(-0.1 e)). The defaults
// give: hit 0.69, miss 0.40, clamps 0.12 .. 0.97, occupied above 0.57, free below 0.45.
struct OccupancyConfig {
  float resolution_m = 0.1f;  // cell side
  float width_m = 40.0f;      // extent along map x (rounded to whole cells)
  float height_m = 40.0f;     // extent along map y
  // Rolling: a window centred on the robot, moved by recenter(); its cell edges lie on multiples of
  // resolution_m from the map origin and origin_x_m/origin_y_m are unused.
  bool rolling = false;
  float origin_x_m = -20.0f;  // fixed map: map-frame position of cell (0,0)'s lower-left corner
  float origin_y_m = -20.0f;

  int hit = 8;              // added by a frame with enough obstacle points in the cell (after a reset to >= 0)
  int miss = 4;             // removed by a frame whose rays cross the cell or whose floor lies in it
  int evidence_min = -20;   // clamps; |value| <= 127 (int8 cells)
  int evidence_max = 35;
  // e > occupied_above: occupied. Below hit: one frame occupies (eq. 9, the default); at or above
  // hit, evidence accumulates: ceil((occupied_above + 1) / hit) full-weight frames occupy a cell.
  int occupied_above = 3;
  int free_below = -2;      // e <  free_below: free; in between (0 included): unknown

  // Obstacle support: a cell takes a hit only from a frame with at least this many obstacle points
  // in it (voxels, after the pipeline's voxel filter); fewer are neither a hit nor a miss. 1: any.
  int min_support = 1;
  // Evidence weighted with distance r from the sensor: beyond this range a hit adds
  // max(1, round(hit * (full_weight_range_m / r)^2)), the ratio of the depth uncertainties
  // (sigma_Z grows with Z^2). 0: every hit full weight.
  float full_weight_range_m = 0.0f;

  float max_ray_m = 8.0f;  // free-space carving stops this far from the sensor cell (stereo noise)
  // Seconds per evidence unit that an unobserved cell moves back toward its prior (unknown where no
  // prior was loaded). 0 disables decay: the default, because a fixed map that is being recorded
  // must not forget what it saw. Time comes in through integrate(dt_s); nothing reads a clock.
  float decay_interval_s = 0.0f;

  // Free space seen before an obstacle appeared beside it is stale: when a free cell turns occupied
  // (something new stands there; a first sighting of unknown space does not count), the free cells
  // within this radius that the same frame did not observe (out of view, or behind the
  // new obstacle) become unknown, flagged stale until evidence makes them free or occupied again.
  // The obstacle's unseen sides are then not "known free" (a box dropped in a seen-free room is
  // seen from one side). 0: off.
  float stale_radius_m = 0.0f;
};

// The first invalid field (`.field`); false when the config is usable.
ConfigError validate(const OccupancyConfig& c);

// Counts for one integrate() call.
struct UpdateStats {
  std::uint32_t obstacle_points = 0;  // offered
  std::uint32_t floor_points = 0;     // offered
  std::uint32_t hit_cells = 0;        // distinct cells that took a hit
  std::uint32_t weak_cells = 0;       // cells with obstacle points, fewer than min_support: no hit
  std::uint32_t miss_cells = 0;       // distinct cells that took a miss (never a hit cell)
  std::uint32_t rays_cast = 0;        // rays traversed
  std::uint32_t rays_shared = 0;      // not traversed: an earlier ray this frame ended in the same cell
  std::uint32_t rays_clipped = 0;     // longer than max_ray_m: carved up to max_ray_m only
  std::uint64_t ray_cells = 0;        // cells stepped through by the rays, repeats included (cost)
  std::uint32_t points_outside = 0;   // x,y outside the grid: no hit or floor cell; the ray is clipped at the border
  std::uint32_t points_invalid = 0;   // non-finite x or y: skipped
  std::uint32_t decay_steps = 0;      // evidence units of decay applied this frame
  std::uint32_t decayed_cells = 0;    // cells whose evidence the decay moved
  std::uint32_t staled_cells = 0;     // free cells made unknown and stale beside a new obstacle
};

// What the last integrate() changed in the trinary view: the planner replans when this touches its
// path. The box is in cells of geometry() and inclusive; a recenter() that moves the window and
// load_prior() empty it.
struct ChangeSummary {
  std::uint32_t changed_cells = 0;   // cells whose CellState changed
  std::uint32_t newly_occupied = 0;  // of those, now occupied
  std::uint32_t newly_free = 0;      // of those, now free
  int min_i = 0, min_j = 0, max_i = -1, max_j = -1;
  bool empty() const { return changed_cells == 0; }
};

// Counts for one load_prior() call.
struct PriorStats {
  std::uint32_t cells_loaded = 0;            // grid cells that took a recorded value
  std::uint32_t recorded_cells_outside = 0;  // recorded cells that fall outside the grid
};

class OccupancyGrid {
 public:
  // Allocates everything. An invalid config (see validate) gives an empty grid that refuses every
  // call with kInvalidArgument.
  explicit OccupancyGrid(const OccupancyConfig& c);

  bool ready() const { return ready_; }
  const OccupancyConfig& config() const { return config_; }

  // One frame. Points are in the robot frame (x forward, y left; z is ignored: eq. 9 projects on
  // x,y); robot_in_map places the robot; (sensor_x_m, sensor_y_m) is the ray origin in the robot
  // frame; dt_s the seconds since the previous call (decay only; 0 for the first). Each cell changes
  // at most once per frame and a hit wins over every miss of the same frame. kInvalidArgument for a
  // non-finite pose, sensor position or dt, a negative dt, or a non-empty view without x/y: nothing
  // changes then.
  Status integrate(cloud::CloudView obstacles_robot, cloud::CloudView floor_robot, const Pose2& robot_in_map,
                   float sensor_x_m, float sensor_y_m, float dt_s, UpdateStats* stats = nullptr);

  // Rolling window: moves the window by whole cells so the robot's cell is the centre cell
  // (width/2, height/2); evidence that stays inside keeps its world position, new cells are
  // unknown (no allocation, in place). kInvalidArgument on a fixed map or a non-finite pose.
  Status recenter(const Pose2& robot_in_map);

  // The trinary view, row-major in the current geometry: `out` takes geometry() without allocating
  // (kCapacityExceeded when its capacity is smaller than cell_count()).
  Status to_states(StateGrid* out) const;

  // Seeds the grid from a recorded trinary map (a map recorded in one run is the global map of the
  // next): occupied -> evidence_max, free -> evidence_min, unknown -> 0, and the same values become
  // the prior that decay returns to. Everything else is reset to unknown. The recorded map needs the
  // same resolution, no rotation and an origin on this grid's cell lattice (its extent may differ:
  // the overlap is copied); anything else is kInvalidArgument and changes nothing.
  Status load_prior(const StateGrid& recorded, PriorStats* stats = nullptr);

  // The state of cell (i, j), which must lie inside geometry().
  CellState state(int i, int j) const { return state_of(evidence_.at(i, j)); }
  CellState state_of(std::int8_t evidence) const { return state_lut_[static_cast<std::uint8_t>(evidence)]; }
  const ChangeSummary& last_change() const { return change_; }
  const Grid<std::int8_t>& evidence() const { return evidence_; }
  // Per cell, row-major in geometry(): 1 while the cell is stale (stale_radius_m), i.e. unknown
  // since an obstacle appeared beside it, and not free or occupied again since; else 0.
  const std::uint8_t* stale() const { return stale_.data(); }
  bool stale(int i, int j) const { return stale_[geometry().index(i, j)] != 0; }
  const GridGeometry& geometry() const { return evidence_.geometry(); }

 private:
  struct RayFrame;
  void next_frame();
  void apply(std::size_t k, const std::int8_t* lut);
  void apply_hit(std::size_t k, float gx, float gy, const RayFrame& f);
  void note_change(std::size_t k, CellState now);
  void cast_ray(float gx, float gy, const RayFrame& f, UpdateStats& st);
  void decay(std::uint32_t steps, UpdateStats& st);
  void mark_stale(std::uint16_t base, UpdateStats& st);
  void track(std::size_t k, CellState now, CellState was, bool hit);
  static constexpr std::uint8_t kNewObstacleBit = 1;  // track_: turned occupied from free this frame
  static constexpr std::uint8_t kWasFreeBit = 2;      // track_: hits took it out of free, not yet occupied

  OccupancyConfig config_;
  bool ready_ = false;
  Grid<std::int8_t> evidence_;
  Grid<std::int8_t> prior_;  // where decay returns to: 0 (unknown) unless load_prior set it
  // Per-cell frame stamp: frame_ * 4 + kHitBit/kRayEndBit for cells touched this frame; older
  // values mean untouched. It makes each cell change once per frame and lets rays ending in the
  // same cell share one traversal.
  FixedVector<std::uint16_t> stamp_;
  FixedVector<std::uint8_t> support_;  // obstacle points in the cell this frame (valid with the hit bit)
  FixedVector<std::uint8_t> stale_;    // 1: stale (stale())
  FixedVector<std::uint8_t> track_;    // kNewObstacleBit, kWasFreeBit (stale_radius_m > 0 only)
  std::uint16_t frame_ = 0;
  std::int8_t hit_lut_[256] = {};
  std::int8_t miss_lut_[256] = {};
  CellState state_lut_[256];
  ChangeSummary change_;
  double decay_clock_s_ = 0.0;    // seconds of unobserved time not yet turned into decay steps
  int window_i_ = 0, window_j_ = 0;  // rolling: lattice index of cell (0,0)
};

}  // namespace stereonav::map
