// A PNG picture of a plan: the map, the inflation around obstacles, the path, its vertices, the
// start, the goal and (when the goal is unreachable) the closest reachable point with the robot's
// lethal circle, as in the paper's Fig. 5d.
#pragma once

#include <string>

#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"

namespace stereonav::app {

// scale: pixels per cell (0: chosen so the picture is at least ~800 pixels wide, up to 8).
// Throws io::PngError when the file cannot be written.
void write_plan_picture(const std::string& path, const map::StateGrid& states, const plan::Costmap& costmap,
                        const FixedVector<plan::Point2>& vertices, plan::Point2 start, plan::Point2 goal,
                        const plan::PlanResult& result, int scale);

}  // namespace stereonav::app
