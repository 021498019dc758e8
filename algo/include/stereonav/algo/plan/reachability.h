// Which traversable cells of a costmap connect: the row runs of traversable cells, labelled by
// union-find in one scan per costmap build. 4-connectivity is the planner's: a diagonal move needs
// both orthogonal neighbours traversable, so it never joins cells that orthogonal moves do not.
// With it the planner knows before searching whether the goal is reachable, and finds the
// reachable cells closest to an unreachable goal in one pass over the runs, instead of a search
// that expands everything reachable (185 ms on a 1.7M-cell map). Sized at init; no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/plan/costmap.h"

namespace stereonav::plan {

class Reachability {
 public:
  Reachability() = default;
  Reachability(int max_width, int max_height) { reserve_at_init(max_width, max_height); }
  void reserve_at_init(int max_width, int max_height);

  // Labels cm's traversable cells (cost <= kMaxInflated). kCapacityExceeded (nothing labelled) for
  // a map with more cells or rows than the init size allows.
  Status build(const Costmap& cm);
  // Whether build() ran on this costmap as it is now (its build_count()).
  bool built_for(const Costmap& cm) const { return built_ && costmap_ == &cm && build_count_ == cm.build_count(); }

  // The component of cell (i, j): -1 when it is not traversable or off the map.
  std::int32_t component(int i, int j) const;
  // The cells of `component` at the smallest squared distance (in cells) from (gi, gj), which may
  // lie off the map, as cell indices: at most `max_out` of them (ties beyond are dropped), how many
  // returned; *d2 the distance squared. 0 when the component has no cell.
  std::size_t closest(std::int32_t component, int gi, int gj, std::int32_t* out, std::size_t max_out,
                      std::int64_t* d2) const;
  std::size_t runs() const { return runs_.size(); }

 private:
  struct Run {
    std::int32_t begin, end;  // columns [begin, end)
    std::int32_t parent;      // union-find over runs; after build() every run points at its root
  };
  std::int32_t find(std::int32_t r);

  FixedVector<Run> runs_;
  FixedVector<std::int32_t> row_first_;  // height + 1: row j's runs are [row_first_[j], row_first_[j + 1])
  int width_ = 0, height_ = 0;
  bool built_ = false;
  const Costmap* costmap_ = nullptr;
  std::uint64_t build_count_ = 0;
};

}  // namespace stereonav::plan
