// Row runs of traversable cells, joined by union-find where they overlap (see reachability.h).
#include "stereonav/algo/plan/reachability.h"

namespace stereonav::plan {

void Reachability::reserve_at_init(int max_width, int max_height) {
  const std::size_t w = static_cast<std::size_t>(max_width > 0 ? max_width : 0);
  const std::size_t h = static_cast<std::size_t>(max_height > 0 ? max_height : 0);
  // A row of width W holds at most ceil(W / 2) runs: (cells + rows) / 2 in all. Sized for maps of
  // up to max(w, h) rows and w * h cells; a map beyond is refused (the planner then searches).
  const std::size_t rows = w > h ? w : h;
  runs_.reserve_at_init((w * h + rows) / 2 + 1);
  row_first_.reserve_at_init(rows + 1);
}

std::int32_t Reachability::find(std::int32_t r) {
  Run* run = runs_.data();
  while (run[r].parent != r) {
    run[r].parent = run[run[r].parent].parent;  // path halving
    r = run[r].parent;
  }
  return r;
}

Status Reachability::build(const Costmap& cm) {
  built_ = false;
  runs_.clear();
  row_first_.clear();
  const map::GridGeometry& g = cm.geometry();
  const int w = g.valid() ? g.width : 0, h = g.valid() ? g.height : 0;
  const std::size_t max_runs = static_cast<std::size_t>(h) * static_cast<std::size_t>((w + 1) / 2);
  if (static_cast<std::size_t>(h) + 1 > row_first_.capacity() || max_runs > runs_.capacity()) {
    return Status::kCapacityExceeded;
  }
  width_ = w;
  height_ = h;
  const std::uint8_t* cost = cm.costs().data();
  for (int j = 0; j < h; ++j) {
    (void)row_first_.push_back(static_cast<std::int32_t>(runs_.size()));
    const std::uint8_t* row = cost + static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
    const std::int32_t prev_first = j > 0 ? row_first_[static_cast<std::size_t>(j) - 1] : 0;
    const std::int32_t prev_end = static_cast<std::int32_t>(runs_.size());
    std::int32_t p = prev_first;  // the previous row's runs, walked alongside this row's
    for (int i = 0; i < w;) {
      if (row[i] > cost::kMaxInflated) {
        ++i;
        continue;
      }
      const int a = i;
      while (i < w && row[i] <= cost::kMaxInflated) ++i;
      const std::int32_t me = static_cast<std::int32_t>(runs_.size());
      (void)runs_.push_back(Run{a, i, me});  // fits: capacity checked above
      // Join every run of the row below that shares a column with [a, i).
      while (p < prev_end && runs_[static_cast<std::size_t>(p)].end <= a) ++p;
      for (std::int32_t q = p; q < prev_end && runs_[static_cast<std::size_t>(q)].begin < i; ++q) {
        const std::int32_t x = find(me), y = find(q);
        if (x != y) runs_[static_cast<std::size_t>(x > y ? x : y)].parent = x < y ? x : y;  // the older root stays
      }
    }
  }
  (void)row_first_.push_back(static_cast<std::int32_t>(runs_.size()));
  for (std::size_t r = 0; r < runs_.size(); ++r) runs_[r].parent = find(static_cast<std::int32_t>(r));
  built_ = true;
  costmap_ = &cm;
  build_count_ = cm.build_count();
  return Status::kOk;
}

std::int32_t Reachability::component(int i, int j) const {
  if (!built_ || i < 0 || j < 0 || i >= width_ || j >= height_) return -1;
  // Binary search of row j's runs for the one holding column i.
  std::int32_t lo = row_first_[static_cast<std::size_t>(j)], hi = row_first_[static_cast<std::size_t>(j) + 1];
  while (lo < hi) {
    const std::int32_t mid = lo + (hi - lo) / 2;
    const Run& r = runs_[static_cast<std::size_t>(mid)];
    if (r.end <= i) {
      lo = mid + 1;
    } else if (r.begin > i) {
      hi = mid;
    } else {
      return r.parent;
    }
  }
  return -1;
}

std::size_t Reachability::closest(std::int32_t component, int gi, int gj, std::int32_t* out, std::size_t max_out,
                                  std::int64_t* d2) const {
  std::size_t n = 0;
  std::int64_t best = INT64_MAX;
  if (!built_ || component < 0) return 0;
  for (int j = 0; j < height_; ++j) {
    const std::int64_t dj = static_cast<std::int64_t>(j) - gj, dj2 = dj * dj;
    if (dj2 > best) continue;
    for (std::int32_t r = row_first_[static_cast<std::size_t>(j)]; r < row_first_[static_cast<std::size_t>(j) + 1]; ++r) {
      const Run& run = runs_[static_cast<std::size_t>(r)];
      if (run.parent != component) continue;
      // The run's column nearest gi.
      const int i = gi < run.begin ? run.begin : (gi >= run.end ? run.end - 1 : gi);
      const std::int64_t di = static_cast<std::int64_t>(i) - gi, dd = di * di + dj2;
      if (dd > best) continue;
      if (dd < best) {
        best = dd;
        n = 0;
      }
      if (n < max_out) out[n++] = static_cast<std::int32_t>(static_cast<std::int64_t>(j) * width_ + i);
    }
  }
  *d2 = best;
  return n;
}

}  // namespace stereonav::plan
