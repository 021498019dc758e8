// Reaction time meter (reaction.h).
#include "run/reaction.h"

#include <algorithm>
#include <cmath>


namespace stereonav::app {

float segment_rect_distance(float ax, float ay, float bx, float by, const ShownObstacle& r) {
  // Clip the segment to the rectangle (Liang-Barsky): any part inside means they touch.
  float t0 = 0.f, t1 = 1.f;
  const float dx = bx - ax, dy = by - ay;
  const float p[4] = {-dx, dx, -dy, dy};
  const float q[4] = {ax - r.min_x_m, r.max_x_m - ax, ay - r.min_y_m, r.max_y_m - ay};
  bool inside = true;
  for (int k = 0; k < 4 && inside; ++k) {
    if (p[k] == 0.f) {
      if (q[k] < 0.f) inside = false;
    } else {
      const float t = q[k] / p[k];
      if (p[k] < 0.f) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) inside = false;
    }
  }
  if (inside) return 0.f;
  auto point_rect = [&r](float x, float y) {
    const float ex = std::max({r.min_x_m - x, 0.f, x - r.max_x_m}), ey = std::max({r.min_y_m - y, 0.f, y - r.max_y_m});
    return std::sqrt(ex * ex + ey * ey);
  };
  auto point_segment = [&](float x, float y) {
    const float len2 = dx * dx + dy * dy;
    const float t = len2 > 0.f ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.f, 1.f) : 0.f;
    return std::hypot(x - (ax + t * dx), y - (ay + t * dy));
  };
  return std::min({point_rect(ax, ay), point_rect(bx, by), point_segment(r.min_x_m, r.min_y_m),
                   point_segment(r.min_x_m, r.max_y_m), point_segment(r.max_x_m, r.min_y_m),
                   point_segment(r.max_x_m, r.max_y_m)});
}

void ReactionMeter::init(std::size_t ids, std::size_t pending, std::size_t history) {
  in_way_.assign(ids, 0);
  pending_.assign(pending, Pending{});
  count_ = 0;
  reaction_ms_.clear();
  reaction_ms_.reserve(history);
  mapped_ms_.clear();
  mapped_ms_.reserve(history);
  r_ = ReactionReport{};
  started_ = false;
}

void ReactionMeter::remove(std::size_t k) {
  for (std::size_t j = k + 1; j < count_; ++j) pending_[j - 1] = pending_[j];
  --count_;
}

void ReactionMeter::cycle_start(std::int64_t now_ns, std::int64_t prev_compute_ns) {
  if (started_) {
    const std::int64_t step = std::max(now_ns - last_now_ns_, prev_compute_ns);
    for (std::size_t k = 0; k < count_;) {
      Pending& p = pending_[k];
      p.elapsed_ns += step;
      ++p.cycles;
      if (static_cast<double>(p.elapsed_ns) * 1e-9 > kGiveUpS) {
        ++(p.mapped_ns < 0 ? r_.unmapped : r_.unreacted);
        remove(k);
      } else {
        ++k;
      }
    }
  }
  started_ = true;
  last_now_ns_ = now_ns;
}

void ReactionMeter::appeared(const ObstacleAppearance& a) {
  ++r_.appeared;
  if (count_ == pending_.size()) {
    ++r_.dropped;
    return;
  }
  Pending& p = pending_[count_++];
  p = Pending{};
  p.a = a;
  p.elapsed_ns = std::max<std::int64_t>(0, last_now_ns_ - a.stamp_ns);
}

std::size_t ReactionMeter::frame(std::uint64_t seq, std::int64_t stamp_ns, const ShownObstacle* shown, std::size_t n,
                                 const PathAhead& path, const map::StateGrid& map_before) {
  std::size_t started = 0;
  // Ids not shown now were not in the way in this frame.
  std::uint8_t* was = in_way_.data();
  for (std::size_t id = 0; id < in_way_.size(); ++id) was[id] = static_cast<std::uint8_t>((was[id] & 4u) | ((was[id] & 1u) << 1));
  for (std::size_t k = 0; k < n; ++k) {
    const ShownObstacle& o = shown[k];
    if (o.id >= in_way_.size()) {
      ++r_.dropped;
      continue;
    }
    const bool shown_before = (was[o.id] & 4u) != 0;
    was[o.id] |= 4u;
    // A box that stands still and was shown before is in the map: nothing new.
    if (!o.moving && shown_before) continue;
    bool in_way = false;
    float ax = path.robot_x_m, ay = path.robot_y_m;
    for (std::size_t j = 0; j < path.count && !in_way; ++j) {
      in_way = segment_rect_distance(ax, ay, path.points[j].x_m, path.points[j].y_m, o) <= path.corridor_m;
      ax = path.points[j].x_m;
      ay = path.points[j].y_m;
    }
    if (!in_way) continue;
    const bool before = (was[o.id] & 2u) != 0;
    was[o.id] |= 1u;
    if (before) continue;
    bool following = false;
    for (std::size_t j = 0; j < count_; ++j) following = following || pending_[j].a.id == o.id;
    if (following) continue;
    const std::uint64_t before_dropped = r_.dropped;
    const ObstacleAppearance a{o.id, seq, stamp_ns, o.min_x_m, o.min_y_m, o.max_x_m, o.max_y_m};
    appeared(a);
    if (r_.dropped == before_dropped) {
      // A moving box's cells are in the map whenever it is tracked: any there counts. A box that
      // stands still may share cells with what was there (a wall behind it): more than that.
      pending_[count_ - 1].baseline = o.moving ? 0u : occupied_in(map_before, a);
      ++started;
    }
  }
  return started;
}

// Occupied cells whose centre lies in the footprint grown by one cell (a grid without rotation:
// the sim's).
std::uint32_t ReactionMeter::occupied_in(const map::StateGrid& states, const ObstacleAppearance& a) {
  const float x0 = a.min_x_m, y0 = a.min_y_m, x1 = a.max_x_m, y1 = a.max_y_m;
  const map::GridGeometry& g = states.geometry();
  std::uint32_t n = 0;
  if (!g.valid()) return n;
  {
    const float grow = g.resolution_m;
    float gx0, gy0, gx1, gy1;
    g.world_to_grid(x0 - grow, y0 - grow, &gx0, &gy0);
    g.world_to_grid(x1 + grow, y1 + grow, &gx1, &gy1);
    // Cells whose centre (i + 0.5) lies in [gx0, gx1] (a grid without rotation: the sim's).
    const int i0 = std::max(0, static_cast<int>(std::ceil(std::min(gx0, gx1) - 0.5f)));
    const int i1 = std::min(g.width - 1, static_cast<int>(std::floor(std::max(gx0, gx1) - 0.5f)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(std::min(gy0, gy1) - 0.5f)));
    const int j1 = std::min(g.height - 1, static_cast<int>(std::floor(std::max(gy0, gy1) - 0.5f)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        if (states.at(i, j) == map::CellState::kOccupied) ++n;
      }
    }
  }
  return n;
}

void ReactionMeter::map_updated(const map::StateGrid& states) {
  for (std::size_t k = 0; k < count_; ++k) {
    Pending& p = pending_[k];
    if (p.mapped_ns < 0 && occupied_in(states, p.a) > p.baseline) p.mapped_ns = p.elapsed_ns;
  }
}

const ObstacleAppearance* ReactionMeter::setpoint(bool reacts, std::int64_t compute_ns, double* reaction_ms) {
  if (!reacts) return nullptr;
  for (std::size_t k = 0; k < count_; ++k) {
    const Pending& p = pending_[k];
    if (p.mapped_ns < 0) continue;
    const double ms = static_cast<double>(p.elapsed_ns + std::max<std::int64_t>(0, compute_ns)) * 1e-6;
    ++r_.events;
    r_.cycles_max = std::max<std::uint64_t>(r_.cycles_max, static_cast<std::uint64_t>(p.cycles));
    // Full history: the newest replaces the oldest (statistics of the last `history`).
    if (reaction_ms_.size() < reaction_ms_.capacity()) {
      reaction_ms_.push_back(ms);
      mapped_ms_.push_back(static_cast<double>(p.mapped_ns) * 1e-6);
    } else if (!reaction_ms_.empty()) {
      const std::size_t slot = static_cast<std::size_t>(r_.events % reaction_ms_.size());
      reaction_ms_[slot] = ms;
      mapped_ms_[slot] = static_cast<double>(p.mapped_ns) * 1e-6;
    }
    r_.max_ms = std::max(r_.max_ms, ms);
    done_ = p.a;
    if (reaction_ms) *reaction_ms = ms;
    remove(k);
    return &done_;
  }
  return nullptr;
}

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

ReactionReport ReactionMeter::report() const {
  ReactionReport r = r_;
  r.p50_ms = median(reaction_ms_);
  r.mapped_p50_ms = median(mapped_ms_);
  return r;
}

}  // namespace stereonav::app
