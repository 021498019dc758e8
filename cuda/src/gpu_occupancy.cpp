// GpuOccupancy: host-side orchestration of occupancy.cu. The per-frame constants are computed here
// exactly as OccupancyGrid::integrate computes them (same expressions, same order), so the GPU walks
// the same rays.
#include "stereonav/cuda/gpu_occupancy.h"

#include <climits>
#include <cmath>
#include <cstring>

#include "launch.h"

namespace stereonav::cuda {
namespace {

using detail::OccupancyCounters;

std::int8_t clamp8(int v, int lo, int hi) { return static_cast<std::int8_t>(v < lo ? lo : (v > hi ? hi : v)); }
int cells_along(float extent_m, float resolution_m) {
  return static_cast<int>(std::lround(static_cast<double>(extent_m) / static_cast<double>(resolution_m)));
}

#define SN_TRY(expr)                  \
  do {                                \
    const cudaError_t e_ = (expr);    \
    if (e_ != cudaSuccess) return e_; \
  } while (0)

}  // namespace

struct GpuOccupancy::Impl {
  map::OccupancyConfig cfg;
  std::string error;
  bool ready = false;
  std::size_t max_points = 0;
  map::GridGeometry geometry;
  map::ChangeSummary change;
  double decay_clock_s = 0.0;
  cudaStream_t stream = nullptr;
  float *d_ox = nullptr, *d_oy = nullptr, *d_fx = nullptr, *d_fy = nullptr;
  float *h_ox = nullptr, *h_oy = nullptr, *h_fx = nullptr, *h_fy = nullptr;
  std::int8_t *d_evidence = nullptr, *d_prior = nullptr, *h_evidence = nullptr;
  std::uint8_t *d_hit = nullptr, *d_miss = nullptr;
  detail::OccupancyLuts* d_luts = nullptr;
  OccupancyCounters *d_counters = nullptr, *h_counters = nullptr;

  cudaError_t init();
  void release();
  cudaError_t run(CloudView obstacles, CloudView floor, const map::Pose2& pose, float sx, float sy, float dt_s,
                  map::UpdateStats& st);
};

cudaError_t GpuOccupancy::Impl::init() {
  SN_TRY(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
  const std::size_t n = max_points > 0 ? max_points : 1, cells = geometry.cell_count();
  for (float** d : {&d_ox, &d_oy, &d_fx, &d_fy}) SN_TRY(cudaMalloc(reinterpret_cast<void**>(d), n * sizeof(float)));
  for (float** h : {&h_ox, &h_oy, &h_fx, &h_fy}) SN_TRY(cudaMallocHost(reinterpret_cast<void**>(h), n * sizeof(float)));
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_evidence), cells));
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_prior), cells));
  SN_TRY(cudaMallocHost(reinterpret_cast<void**>(&h_evidence), cells));
  std::memset(h_evidence, 0, cells);
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_hit), cells));
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_miss), cells));
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_luts), sizeof(detail::OccupancyLuts)));
  SN_TRY(cudaMalloc(reinterpret_cast<void**>(&d_counters), sizeof(OccupancyCounters)));
  SN_TRY(cudaMallocHost(reinterpret_cast<void**>(&h_counters), sizeof(OccupancyCounters)));
  SN_TRY(cudaMemsetAsync(d_evidence, 0, cells, stream));
  SN_TRY(cudaMemsetAsync(d_prior, 0, cells, stream));
  SN_TRY(cudaMemsetAsync(d_hit, 0, cells, stream));
  SN_TRY(cudaMemsetAsync(d_miss, 0, cells, stream));
  // The CPU grid's tables (OccupancyGrid's constructor).
  detail::OccupancyLuts luts{};
  for (int v = -128; v < 128; ++v) {
    const auto u = static_cast<std::uint8_t>(v);
    luts.hit[u] = clamp8((v > 0 ? v : 0) + cfg.hit, cfg.evidence_min, cfg.evidence_max);
    luts.miss[u] = clamp8(v - cfg.miss, cfg.evidence_min, cfg.evidence_max);
    luts.state[u] = static_cast<std::uint8_t>(v > cfg.occupied_above ? map::CellState::kOccupied
                                              : (v < cfg.free_below ? map::CellState::kFree : map::CellState::kUnknown));
  }
  // Init time: a synchronous copy from pageable memory is fine here.
  SN_TRY(cudaMemcpy(d_luts, &luts, sizeof luts, cudaMemcpyHostToDevice));
  SN_TRY(cudaStreamSynchronize(stream));
  return cudaSuccess;
}

void GpuOccupancy::Impl::release() {
  for (void* p : {static_cast<void*>(d_ox), static_cast<void*>(d_oy), static_cast<void*>(d_fx),
                  static_cast<void*>(d_fy), static_cast<void*>(d_evidence), static_cast<void*>(d_prior),
                  static_cast<void*>(d_hit), static_cast<void*>(d_miss), static_cast<void*>(d_luts),
                  static_cast<void*>(d_counters)}) {
    if (p != nullptr) cudaFree(p);
  }
  for (void* p : {static_cast<void*>(h_ox), static_cast<void*>(h_oy), static_cast<void*>(h_fx),
                  static_cast<void*>(h_fy), static_cast<void*>(h_evidence), static_cast<void*>(h_counters)}) {
    if (p != nullptr) cudaFreeHost(p);
  }
  if (stream != nullptr) cudaStreamDestroy(stream);
}

cudaError_t GpuOccupancy::Impl::run(CloudView obstacles, CloudView floor, const map::Pose2& pose, float sx, float sy,
                                    float dt_s, map::UpdateStats& st) {
  const map::GridGeometry& g = geometry;
  const auto no = static_cast<std::uint32_t>(obstacles.size), nf = static_cast<std::uint32_t>(floor.size);
  const float fw = static_cast<float>(g.width), fh = static_cast<float>(g.height);
  detail::OccupancyFrame f;
  f.width = g.width;
  f.height = g.height;
  {
    const float inv = 1.0f / g.resolution_m;
    const float cs = std::cos(pose.yaw_rad), sn = std::sin(pose.yaw_rad);
    f.m.a = cs * inv;
    f.m.b = -sn * inv;
    f.m.c = (pose.x_m - g.origin_x_m) * inv;
    f.m.d = sn * inv;
    f.m.e = cs * inv;
    f.m.f = (pose.y_m - g.origin_y_m) * inv;
    f.r_cells = cfg.max_ray_m * inv;
    f.r2 = f.r_cells * f.r_cells;
    float sgx, sgy;
    f.m.to_grid(sx, sy, sgx, sgy);
    const float margin = f.r_cells + 2.0f;
    f.rays = std::isfinite(sgx) && std::isfinite(sgy) && sgx > -margin && sgy > -margin && sgx < fw + margin &&
             sgy < fh + margin;
    if (f.rays) {
      f.i0 = map::grid_cell::floor_int(sgx);
      f.j0 = map::grid_cell::floor_int(sgy);
      f.cx = static_cast<float>(f.i0) + 0.5f;
      f.cy = static_cast<float>(f.j0) + 0.5f;
    }
  }
  int decay_steps = 0;
  if (cfg.decay_interval_s > 0.0f) {
    decay_clock_s += static_cast<double>(dt_s);
    const double steps = std::floor(decay_clock_s / static_cast<double>(cfg.decay_interval_s));
    if (steps >= 1.0) {
      decay_clock_s -= steps * static_cast<double>(cfg.decay_interval_s);
      decay_steps = steps > 255.0 ? 255 : static_cast<int>(steps);
    }
  }
  std::memcpy(h_ox, obstacles.x, no * sizeof(float));
  std::memcpy(h_oy, obstacles.y, no * sizeof(float));
  std::memcpy(h_fx, floor.x, nf * sizeof(float));
  std::memcpy(h_fy, floor.y, nf * sizeof(float));
  *h_counters = OccupancyCounters{};
  h_counters->min_i = h_counters->min_j = INT_MAX;
  h_counters->max_i = h_counters->max_j = INT_MIN;
  SN_TRY(cudaMemcpyAsync(d_counters, h_counters, sizeof(OccupancyCounters), cudaMemcpyHostToDevice, stream));
  SN_TRY(cudaMemcpyAsync(d_ox, h_ox, no * sizeof(float), cudaMemcpyHostToDevice, stream));
  SN_TRY(cudaMemcpyAsync(d_oy, h_oy, no * sizeof(float), cudaMemcpyHostToDevice, stream));
  SN_TRY(cudaMemcpyAsync(d_fx, h_fx, nf * sizeof(float), cudaMemcpyHostToDevice, stream));
  SN_TRY(cudaMemcpyAsync(d_fy, h_fy, nf * sizeof(float), cudaMemcpyHostToDevice, stream));
  // Hits first (a hit wins), then the rays of obstacle and floor points, then one update per cell.
  SN_TRY(detail::launch_occupancy_hits(d_ox, d_oy, no, f, d_hit, d_counters, stream));
  SN_TRY(detail::launch_occupancy_rays(d_ox, d_oy, no, f, false, d_miss, d_counters, stream));
  SN_TRY(detail::launch_occupancy_rays(d_fx, d_fy, nf, f, true, d_miss, d_counters, stream));
  SN_TRY(detail::launch_occupancy_update(d_evidence, d_prior, d_hit, d_miss, static_cast<std::uint32_t>(g.cell_count()),
                                         g.width, d_luts, decay_steps, d_counters, stream));
  SN_TRY(cudaMemcpyAsync(h_counters, d_counters, sizeof(OccupancyCounters), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaMemcpyAsync(h_evidence, d_evidence, g.cell_count(), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaStreamSynchronize(stream));
  const OccupancyCounters& c = *h_counters;
  st.points_outside = c.points_outside;
  st.points_invalid = c.points_invalid;
  st.rays_cast = c.rays_cast;
  st.rays_clipped = c.rays_clipped;
  st.ray_cells = c.ray_cells;
  st.hit_cells = c.hit_cells;
  st.miss_cells = c.miss_cells;
  st.decay_steps = static_cast<std::uint32_t>(decay_steps);
  st.decayed_cells = c.decayed_cells;
  change = map::ChangeSummary{};
  change.changed_cells = c.changed_cells;
  change.newly_occupied = c.newly_occupied;
  change.newly_free = c.newly_free;
  if (c.changed_cells != 0) {
    change.min_i = c.min_i;
    change.min_j = c.min_j;
    change.max_i = c.max_i;
    change.max_j = c.max_j;
  }
  return cudaSuccess;
}

GpuOccupancy::GpuOccupancy(const map::OccupancyConfig& c, std::size_t max_points) : impl_(new Impl) {
  Impl& m = *impl_;
  m.cfg = c;
  m.max_points = max_points;
  if (const char* bad = map::validate(c)) {
    m.error = std::string("invalid occupancy config: ") + bad;
    return;
  }
  if (c.rolling) {
    m.error = "rolling windows are not supported on the GPU yet (use map::OccupancyGrid)";
    return;
  }
  m.geometry.width = cells_along(c.width_m, c.resolution_m);
  m.geometry.height = cells_along(c.height_m, c.resolution_m);
  m.geometry.resolution_m = c.resolution_m;
  m.geometry.origin_x_m = c.origin_x_m;
  m.geometry.origin_y_m = c.origin_y_m;
  int devices = 0;
  cudaError_t e = cudaGetDeviceCount(&devices);
  if (e == cudaSuccess && devices == 0) e = cudaErrorNoDevice;
  if (e == cudaSuccess) e = m.init();
  if (e != cudaSuccess) {
    m.error = std::string("CUDA: ") + cudaGetErrorString(e);
    return;
  }
  m.ready = true;
}

GpuOccupancy::~GpuOccupancy() { impl_->release(); }
bool GpuOccupancy::ready() const { return impl_->ready; }
const std::string& GpuOccupancy::error() const { return impl_->error; }
const map::GridGeometry& GpuOccupancy::geometry() const { return impl_->geometry; }
const map::ChangeSummary& GpuOccupancy::last_change() const { return impl_->change; }

Status GpuOccupancy::integrate(CloudView obstacles_robot, CloudView floor_robot, const map::Pose2& robot_in_map,
                               float sensor_x_m, float sensor_y_m, float dt_s, map::UpdateStats* stats) {
  Impl& m = *impl_;
  map::UpdateStats st;
  st.obstacle_points = static_cast<std::uint32_t>(obstacles_robot.size);
  st.floor_points = static_cast<std::uint32_t>(floor_robot.size);
  m.change = map::ChangeSummary{};
  const bool views_ok = (obstacles_robot.size == 0 || (obstacles_robot.x != nullptr && obstacles_robot.y != nullptr)) &&
                        (floor_robot.size == 0 || (floor_robot.x != nullptr && floor_robot.y != nullptr));
  if (!m.ready || !views_ok || !std::isfinite(robot_in_map.x_m) || !std::isfinite(robot_in_map.y_m) ||
      !std::isfinite(robot_in_map.yaw_rad) || !std::isfinite(sensor_x_m) || !std::isfinite(sensor_y_m) ||
      !(dt_s >= 0.0f) || !std::isfinite(dt_s)) {
    if (stats != nullptr) *stats = st;
    return Status::kInvalidArgument;
  }
  if (obstacles_robot.size > m.max_points || floor_robot.size > m.max_points) {
    if (stats != nullptr) *stats = st;
    return Status::kCapacityExceeded;
  }
  const cudaError_t e = m.run(obstacles_robot, floor_robot, robot_in_map, sensor_x_m, sensor_y_m, dt_s, st);
  if (stats != nullptr) *stats = st;
  if (e != cudaSuccess) {
    m.error = std::string("CUDA: ") + cudaGetErrorString(e);
    m.ready = false;
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Status GpuOccupancy::download(map::Grid<std::int8_t>* out) const {
  const Impl& m = *impl_;
  if (!m.ready || out == nullptr) return Status::kInvalidArgument;
  if (out->set_geometry(m.geometry) != Status::kOk) return Status::kCapacityExceeded;
  std::memcpy(out->data(), m.h_evidence, m.geometry.cell_count());
  return Status::kOk;
}

}  // namespace stereonav::cuda
