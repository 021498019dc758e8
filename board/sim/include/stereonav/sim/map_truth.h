// A recorded occupancy map scored against the simulated world (summary.json `map_quality`).
// Truth obstacles are the world's boxes the robot cannot pass under. A map cell is a true obstacle
// cell when its centre lies within `tolerance_m` of such a box (in the floor plane); precision is
// the share of occupied cells that are. Recall is over the boxes' boundary cells (centre within half
// a cell of a box edge) the camera has SEEN: at some observed frame the cell centre lay inside the
// camera's horizontal field of view, at a distance along the camera's heading (the optical Z of a
// level camera) between its minimum and usable range, and the line of sight
// from the camera to it entered no box more than `tolerance_m` before the cell (so a box hides what
// lies behind it, and its own far side). A seen boundary cell is found when an occupied cell's
// centre lies within `tolerance_m` of its centre. Heights are ignored (the floor-plane view).
// Sizes its flags in the constructor; observe() and score() never allocate.
#pragma once

#include <cstdint>
#include <vector>

#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/sim/sim_world.h"

namespace stereonav::sim {

struct MapQuality {
  std::uint32_t occupied_cells = 0;        // occupied in the map
  std::uint32_t false_occupied_cells = 0;  // of those, farther than tolerance_m from every true obstacle
  double precision = 1.0;                  // 1 - false / occupied; 1 when nothing is occupied
  std::uint32_t seen_cells = 0;            // true boundary cells the camera saw (still there now)
  std::uint32_t missed_cells = 0;          // of those, no occupied cell within tolerance_m
  double recall = 1.0;                     // 1 - missed / seen; 1 when nothing was seen
};

// The camera's view in the floor plane: a wedge at the camera's position and heading.
struct ViewWedge {
  float x_m = 0.f, y_m = 0.f, yaw_rad = 0.f;  // the camera in the robot frame
  float half_fov_rad = 0.785f;                // half the horizontal field of view
  float min_range_m = 0.1f, max_range_m = 5.f;  // along the heading: the usable range (what perception keeps)
};

struct MapTruthConfig {
  ViewWedge view;
  float tolerance_m = 0.15f;
  float robot_height_m = 0.6f;  // boxes whose bottom is this high above the floor pass over the robot
};

class MapTruth {
 public:
  // `seen_lattice`: where the seen flags live (map frame, no rotation), e.g. the run's fixed map.
  MapTruth(const MapTruthConfig& c, const map::GridGeometry& seen_lattice);

  // One frame taken with the robot at `robot` (map frame = world frame) in `world` as it is now.
  void observe(const World& world, const Pose2& robot);
  // `map` (any geometry without rotation, map frame) against `world` as it is now.
  MapQuality score(const World& world, const map::StateGrid& map) const;

  std::uint64_t frames_observed() const { return frames_; }

 private:
  // Half a cell, and 0.1 mm for the centres that lie exactly half a cell from an edge.
  float half_band() const { return 0.5f * lattice_.resolution_m + 1e-4f; }
  bool obstacle(const World& world, std::size_t k) const;
  bool boundary_cell(const World& world, float x, float y) const;
  bool hidden(const World& world, float px, float py, float cx, float cy, float range) const;

  MapTruthConfig config_;
  map::GridGeometry lattice_;
  std::vector<std::uint8_t> seen_;  // per lattice cell: 1 once a frame saw it as a boundary cell
  std::uint64_t frames_ = 0;
};

}  // namespace stereonav::sim
