// GpuPipeline: host-side orchestration of the stage kernels (launch.h) on one stream. Compiled by
// the C++ compiler against the CUDA runtime API; the kernels live in the .cu files.
#include "stereonav/cuda/gpu_pipeline.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "launch.h"

namespace stereonav::cuda {
namespace {

using detail::FrameCounters;
using detail::VoxelTable;

constexpr std::uint32_t kMaxSamples = 1024;    // RANSAC samples drawn and scored per frame
constexpr std::uint32_t kLocalSpan = 48;       // as RansacPlane's NAPSAC neighbourhood

std::uint32_t log2_ceil(std::uint64_t n) {
  std::uint32_t bits = 0;
  while ((std::uint64_t{1} << bits) < n) ++bits;
  return bits;
}

struct ScopedStage {
  ScopedStage(pipeline::StageTimer* t, pipeline::Stage s) : timer(t), stage(s) {
    if (timer != nullptr) timer->stage_begin(stage);
  }
  ~ScopedStage() {
    if (timer != nullptr) timer->stage_end(stage);
  }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;
  pipeline::StageTimer* timer;
  pipeline::Stage stage;
};

// Inlier statistics of one plane (launch_plane_sums).
struct PlaneStats {
  double n = 0, sx = 0, sy = 0, sz = 0;
  double cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
};

bool orient_and_check(cloud::Plane& p, const Eigen::Vector3f& up, float cos_max_tilt) {
  float c = p.n.dot(up);
  if (c < 0.0f) {
    p.n = -p.n;
    p.d = -p.d;
    c = -c;
  }
  return c >= cos_max_tilt;
}

// The least-squares plane of the inliers (RansacPlane::refine's last step, on the GPU's sums).
bool plane_from_stats(const PlaneStats& s, const Eigen::Vector3f& up, float cos_max_tilt, cloud::Plane& out) {
  if (s.n < 3) return false;
  Eigen::Matrix3d cov;
  cov << s.cxx, s.cxy, s.cxz, s.cxy, s.cyy, s.cyz, s.cxz, s.cyz, s.czz;
  cov /= s.n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
  cloud::Plane refined;
  refined.n = normal.cast<float>();
  refined.d = static_cast<float>(-normal.dot(Eigen::Vector3d(s.sx / s.n, s.sy / s.n, s.sz / s.n)));
  if (!orient_and_check(refined, up, cos_max_tilt)) return false;
  out = refined;
  return true;
}

}  // namespace

struct GpuPipeline::Impl {
  pipeline::CoreConfig cfg;
  std::size_t max_in = 0;
  std::string error;
  bool ready = false;
  float cos_max_tilt = 1.0f;
  pipeline::CoreFrame frame;
  GpuFrameStats gstats;

  cudaStream_t stream = nullptr;
  cudaEvent_t ev[4] = {nullptr, nullptr, nullptr, nullptr};
  // Device buffers.
  float *d_in_x = nullptr, *d_in_y = nullptr, *d_in_z = nullptr;
  VoxelTable table;
  FrameCounters* d_counters = nullptr;
  unsigned int *d_sort_keys = nullptr, *d_sort_keys_out = nullptr, *d_sort_slots = nullptr, *d_sort_slots_out = nullptr;
  void* d_sort_scratch = nullptr;
  std::size_t sort_scratch_bytes = 0;
  float *d_vox_x = nullptr, *d_vox_y = nullptr, *d_vox_z = nullptr;
  float* d_planes = nullptr;
  unsigned int* d_counts = nullptr;
  double* d_sums = nullptr;
  std::uint8_t* d_mask = nullptr;
  // Pinned host buffers.
  float *h_in_x = nullptr, *h_in_y = nullptr, *h_in_z = nullptr;
  FrameCounters* h_counters = nullptr;
  float *h_vox_x = nullptr, *h_vox_y = nullptr, *h_vox_z = nullptr;
  float* h_planes = nullptr;
  unsigned int* h_counts = nullptr;
  double* h_sums = nullptr;
  std::uint8_t* h_mask = nullptr;

  cudaError_t init();
  void release();
  // One frame's input: a cloud, or a disparity image (disparity != nullptr).
  struct Input {
    cloud::CloudView cloud;
    const float* disparity = nullptr;
    std::size_t stride = 0;
    std::uint32_t width = 0, height = 0;
    cloud::ReprojectConstants rk;
  };
  cudaError_t run(const Input& in, const cloud::RigidTransform& T, pipeline::StageTimer* timer, Status& status);
  Status process(const Input& in, const cloud::RigidTransform& T, pipeline::StageTimer* timer);
  cudaError_t plane_stats(std::uint32_t n, const cloud::Plane& p, PlaneStats& out);
  cudaError_t fit_floor(std::uint32_t n, Status& status);
};

template <typename T>
static cudaError_t device_alloc(T*& p, std::size_t count) {
  return cudaMalloc(reinterpret_cast<void**>(&p), std::max<std::size_t>(count, 1) * sizeof(T));
}
template <typename T>
static cudaError_t host_alloc(T*& p, std::size_t count) {
  return cudaMallocHost(reinterpret_cast<void**>(&p), std::max<std::size_t>(count, 1) * sizeof(T));
}

#define SN_TRY(expr)                          \
  do {                                        \
    const cudaError_t e_ = (expr);            \
    if (e_ != cudaSuccess) return e_;         \
  } while (0)

cudaError_t GpuPipeline::Impl::init() {
  int devices = 0;
  SN_TRY(cudaGetDeviceCount(&devices));
  if (devices == 0) return cudaErrorNoDevice;
  SN_TRY(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
  for (cudaEvent_t& e : ev) SN_TRY(cudaEventCreate(&e));
  const std::size_t n = max_in;
  SN_TRY(device_alloc(d_in_x, n));
  SN_TRY(device_alloc(d_in_y, n));
  SN_TRY(device_alloc(d_in_z, n));
  SN_TRY(host_alloc(h_in_x, n));
  SN_TRY(host_alloc(h_in_y, n));
  SN_TRY(host_alloc(h_in_z, n));
  // The CPU table's size: load factor <= 0.5 at max_voxels.
  const std::uint32_t bits = log2_ceil(std::uint64_t{cfg.voxel.max_voxels} * 2);
  table.slots = std::uint32_t{1} << bits;
  table.shift = 64 - bits;
  SN_TRY(device_alloc(table.keys, table.slots));
  SN_TRY(device_alloc(table.qx, table.slots));
  SN_TRY(device_alloc(table.qy, table.slots));
  SN_TRY(device_alloc(table.qz, table.slots));
  SN_TRY(device_alloc(table.count, table.slots));
  SN_TRY(device_alloc(table.first, table.slots));
  SN_TRY(device_alloc(d_counters, 1));
  SN_TRY(host_alloc(h_counters, 1));
  SN_TRY(device_alloc(d_sort_keys, table.slots));
  SN_TRY(device_alloc(d_sort_keys_out, table.slots));
  SN_TRY(device_alloc(d_sort_slots, table.slots));
  SN_TRY(device_alloc(d_sort_slots_out, table.slots));
  sort_scratch_bytes = detail::voxel_sort_scratch_bytes(table.slots);
  SN_TRY(device_alloc(reinterpret_cast<unsigned char*&>(d_sort_scratch), sort_scratch_bytes));
  const std::size_t v = cfg.voxel.max_voxels;
  SN_TRY(device_alloc(d_vox_x, v));
  SN_TRY(device_alloc(d_vox_y, v));
  SN_TRY(device_alloc(d_vox_z, v));
  SN_TRY(host_alloc(h_vox_x, v));
  SN_TRY(host_alloc(h_vox_y, v));
  SN_TRY(host_alloc(h_vox_z, v));
  SN_TRY(device_alloc(d_planes, 4 * kMaxSamples));
  SN_TRY(host_alloc(h_planes, 4 * kMaxSamples));
  SN_TRY(device_alloc(d_counts, kMaxSamples));
  SN_TRY(host_alloc(h_counts, kMaxSamples));
  SN_TRY(device_alloc(d_sums, 10));
  SN_TRY(host_alloc(h_sums, 10));
  SN_TRY(device_alloc(d_mask, v));
  SN_TRY(host_alloc(h_mask, v));
  return cudaSuccess;
}

void GpuPipeline::Impl::release() {
  // Teardown only; errors are ignored (nothing can be done about them here).
  for (void* p : {static_cast<void*>(d_in_x), static_cast<void*>(d_in_y), static_cast<void*>(d_in_z),
                  static_cast<void*>(table.keys), static_cast<void*>(table.qx), static_cast<void*>(table.qy),
                  static_cast<void*>(table.qz), static_cast<void*>(table.count), static_cast<void*>(table.first),
                  static_cast<void*>(d_counters), static_cast<void*>(d_sort_keys), static_cast<void*>(d_sort_keys_out),
                  static_cast<void*>(d_sort_slots), static_cast<void*>(d_sort_slots_out), d_sort_scratch,
                  static_cast<void*>(d_vox_x), static_cast<void*>(d_vox_y), static_cast<void*>(d_vox_z),
                  static_cast<void*>(d_planes), static_cast<void*>(d_counts), static_cast<void*>(d_sums),
                  static_cast<void*>(d_mask)}) {
    if (p != nullptr) cudaFree(p);
  }
  for (void* p : {static_cast<void*>(h_in_x), static_cast<void*>(h_in_y), static_cast<void*>(h_in_z),
                  static_cast<void*>(h_counters), static_cast<void*>(h_vox_x), static_cast<void*>(h_vox_y),
                  static_cast<void*>(h_vox_z), static_cast<void*>(h_planes), static_cast<void*>(h_counts),
                  static_cast<void*>(h_sums), static_cast<void*>(h_mask)}) {
    if (p != nullptr) cudaFreeHost(p);
  }
  for (cudaEvent_t e : ev) {
    if (e != nullptr) cudaEventDestroy(e);
  }
  if (stream != nullptr) cudaStreamDestroy(stream);
}

cudaError_t GpuPipeline::Impl::plane_stats(std::uint32_t n, const cloud::Plane& p, PlaneStats& out) {
  const float plane[4] = {p.n.x(), p.n.y(), p.n.z(), p.d};
  const float t = cfg.ransac.distance_threshold_m;
  SN_TRY(detail::launch_plane_sums(d_vox_x, d_vox_y, d_vox_z, n, plane, t, d_sums, stream));
  SN_TRY(cudaMemcpyAsync(h_sums, d_sums, 10 * sizeof(double), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaStreamSynchronize(stream));
  out = PlaneStats{h_sums[0], h_sums[1], h_sums[2], h_sums[3], h_sums[4],
                   h_sums[5], h_sums[6], h_sums[7], h_sums[8], h_sums[9]};
  return cudaSuccess;
}

// RansacPlane::fit's flow with the GPU doing the per-point work: all samples scored on all points,
// then the best finalists refined as on the CPU (first refinement taken, further ones while they
// keep every inlier).
cudaError_t GpuPipeline::Impl::fit_floor(std::uint32_t n, Status& status) {
  segment::FloorFit& out = frame.floor;
  out = segment::FloorFit{};
  status = Status::kNoFloor;
  std::memset(h_mask, 0, n);
  const segment::RansacConfig& rc = cfg.ransac;
  if (n < rc.min_inliers || n < 3) {
    out.rejected = segment::FloorRejection::kNoPlane;
    return cudaSuccess;
  }
  const std::uint32_t samples = std::min<std::uint32_t>(kMaxSamples, std::max<std::uint32_t>(2 * rc.max_iterations, 64));
  detail::HypothesisConfig hc{};
  hc.seed = rc.seed;
  hc.up[0] = rc.up.x();
  hc.up[1] = rc.up.y();
  hc.up[2] = rc.up.z();
  hc.cos_max_tilt = cos_max_tilt;
  hc.local_span = kLocalSpan;
  cudaEventRecord(ev[2], stream);
  SN_TRY(detail::launch_ransac_hypotheses(d_vox_x, d_vox_y, d_vox_z, n, hc, samples, d_planes, d_counters, stream));
  SN_TRY(detail::launch_ransac_score(d_vox_x, d_vox_y, d_vox_z, n, d_planes, samples, rc.distance_threshold_m,
                                     d_counts, stream));
  SN_TRY(cudaMemcpyAsync(h_counts, d_counts, samples * sizeof(unsigned int), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaMemcpyAsync(h_planes, d_planes, 4 * samples * sizeof(float), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaMemcpyAsync(h_counters, d_counters, sizeof(FrameCounters), cudaMemcpyDeviceToHost, stream));
  SN_TRY(cudaStreamSynchronize(stream));
  out.samples = samples;
  out.hypotheses = h_counters->hypotheses;
  gstats.hypotheses_scored = samples;

  // The finalists: the best `finalists` samples by inlier count (ties: the earlier sample).
  std::uint32_t pick[16];
  std::uint32_t npick = 0;
  for (std::uint32_t h = 0; h < samples; ++h) {
    const std::uint32_t c = h_counts[h];
    if (c == 0) continue;
    if (npick < rc.finalists || c > h_counts[pick[npick - 1]]) {
      std::uint32_t pos = npick < rc.finalists ? npick++ : npick - 1;
      while (pos > 0 && h_counts[pick[pos - 1]] < c) {
        pick[pos] = pick[pos - 1];
        --pos;
      }
      pick[pos] = h;
    }
  }
  cloud::Plane plane;
  PlaneStats st;
  std::uint32_t best_count = 0;
  bool have_plane = false, height_rejected = false;
  // The hypotheses are not height-filtered on the GPU (unlike RansacPlane's samples), so a larger
  // plane off the floor height can take every finalist: then no floor, the safe side.
  for (std::uint32_t r = 0; r < npick && !have_plane; ++r) {
    const float* p = h_planes + 4 * pick[r];
    cloud::Plane cand;
    cand.n = Eigen::Vector3f(p[0], p[1], p[2]);
    cand.d = p[3];
    SN_TRY(plane_stats(n, cand, st));
    have_plane = plane_from_stats(st, rc.up, cos_max_tilt, plane);
    if (have_plane && !segment::floor_height_plausible(plane, rc)) {
      have_plane = false;
      height_rejected = true;
    }
    if (have_plane) {
      SN_TRY(plane_stats(n, plane, st));
      best_count = static_cast<std::uint32_t>(st.n);
    }
  }
  if (!have_plane) {
    out.rejected = height_rejected ? segment::FloorRejection::kHeight : segment::FloorRejection::kNoPlane;
    cudaEventRecord(ev[3], stream);
    return cudaSuccess;
  }
  for (std::uint32_t it = 1; it < rc.refine_iterations; ++it) {
    cloud::Plane refined;
    if (!plane_from_stats(st, rc.up, cos_max_tilt, refined) || !segment::floor_height_plausible(refined, rc)) break;
    PlaneStats rs;
    SN_TRY(plane_stats(n, refined, rs));
    const auto c = static_cast<std::uint32_t>(rs.n);
    if (c < best_count) break;
    const bool converged = (refined.n - plane.n).norm() < 1e-6f && std::fabs(refined.d - plane.d) < 1e-6f;
    plane = refined;
    st = rs;
    best_count = c;
    if (converged) break;
  }
  out.candidate_inliers = best_count;
  out.rejected = segment::floor_count_rejection(best_count, n, rc);
  if (out.rejected != segment::FloorRejection::kNone) {
    cudaEventRecord(ev[3], stream);
    return cudaSuccess;
  }
  const float pl[4] = {plane.n.x(), plane.n.y(), plane.n.z(), plane.d};
  SN_TRY(detail::launch_inlier_mask(d_vox_x, d_vox_y, d_vox_z, n, pl, rc.distance_threshold_m, d_mask, stream));
  SN_TRY(cudaMemcpyAsync(h_mask, d_mask, n, cudaMemcpyDeviceToHost, stream));
  cudaEventRecord(ev[3], stream);
  SN_TRY(cudaStreamSynchronize(stream));
  out.found = true;
  out.plane = plane;
  out.inliers = best_count;
  status = Status::kOk;
  return cudaSuccess;
}

cudaError_t GpuPipeline::Impl::run(const Input& src, const cloud::RigidTransform& T, pipeline::StageTimer* timer, Status& status) {
  const cloud::CloudView& in = src.cloud;
  const auto n = static_cast<std::uint32_t>(src.disparity != nullptr ? std::size_t{src.width} * src.height : in.size);
  const filter::PointFilterKernel k = filter::PointFilterKernel::make(T, cfg.filter);
  const float inv_leaf = 1.0f / cfg.voxel.leaf_m;  // as VoxelGrid's
  std::uint32_t nvox = 0;
  {
    ScopedStage s(timer, pipeline::Stage::kVoxel);
    if (src.disparity != nullptr) {
      // The disparity image travels in the x buffers (max_input_points floats), rows packed.
      if (src.disparity != h_in_x || src.stride != src.width) {
        for (std::uint32_t r = 0; r < src.height; ++r) {
          std::memcpy(h_in_x + std::size_t{r} * src.width, src.disparity + r * src.stride, src.width * sizeof(float));
        }
      }
      SN_TRY(cudaEventRecord(ev[0], stream));
      SN_TRY(cudaMemcpyAsync(d_in_x, h_in_x, n * sizeof(float), cudaMemcpyHostToDevice, stream));
      SN_TRY(detail::launch_voxel_reset(table, d_counters, stream));
      SN_TRY(detail::launch_disparity_voxel(d_in_x, src.width, src.height, src.rk, k, inv_leaf, table, d_counters,
                                            stream));
    } else {
      if (in.x != h_in_x || in.y != h_in_y || in.z != h_in_z) {
        std::memcpy(h_in_x, in.x, n * sizeof(float));
        std::memcpy(h_in_y, in.y, n * sizeof(float));
        std::memcpy(h_in_z, in.z, n * sizeof(float));
      }
      SN_TRY(cudaEventRecord(ev[0], stream));
      SN_TRY(cudaMemcpyAsync(d_in_x, h_in_x, n * sizeof(float), cudaMemcpyHostToDevice, stream));
      SN_TRY(cudaMemcpyAsync(d_in_y, h_in_y, n * sizeof(float), cudaMemcpyHostToDevice, stream));
      SN_TRY(cudaMemcpyAsync(d_in_z, h_in_z, n * sizeof(float), cudaMemcpyHostToDevice, stream));
      SN_TRY(detail::launch_voxel_reset(table, d_counters, stream));
      SN_TRY(detail::launch_filter_voxel(d_in_x, d_in_y, d_in_z, n, k, inv_leaf, table, d_counters, stream));
    }
    SN_TRY(detail::launch_voxel_compact(table, d_sort_keys, d_sort_slots, d_counters, stream));
    SN_TRY(cudaMemcpyAsync(h_counters, d_counters, sizeof(FrameCounters), cudaMemcpyDeviceToHost, stream));
    SN_TRY(cudaStreamSynchronize(stream));
    const std::uint32_t occupied = h_counters->occupied;
    const int key_bits = static_cast<int>(std::max<std::uint32_t>(1, log2_ceil(std::uint64_t{n} + 1)));
    SN_TRY(detail::launch_voxel_sort(d_sort_scratch, sort_scratch_bytes, d_sort_keys, d_sort_keys_out, d_sort_slots,
                                     d_sort_slots_out, occupied, key_bits, stream));
    SN_TRY(detail::launch_voxel_centroids(table, d_sort_slots_out, occupied, cfg.voxel.max_voxels,
                                          static_cast<float>(1.0 / static_cast<double>(inv_leaf)), d_vox_x, d_vox_y,
                                          d_vox_z, d_counters, stream));
    nvox = std::min(occupied, cfg.voxel.max_voxels);
    SN_TRY(cudaMemcpyAsync(h_vox_x, d_vox_x, nvox * sizeof(float), cudaMemcpyDeviceToHost, stream));
    SN_TRY(cudaMemcpyAsync(h_vox_y, d_vox_y, nvox * sizeof(float), cudaMemcpyDeviceToHost, stream));
    SN_TRY(cudaMemcpyAsync(h_vox_z, d_vox_z, nvox * sizeof(float), cudaMemcpyDeviceToHost, stream));
    SN_TRY(cudaMemcpyAsync(h_counters, d_counters, sizeof(FrameCounters), cudaMemcpyDeviceToHost, stream));
    SN_TRY(cudaEventRecord(ev[1], stream));
    SN_TRY(cudaStreamSynchronize(stream));
    const FrameCounters& c = *h_counters;
    frame.filter.points_in = n;
    frame.filter.points_valid = c.points_valid;
    frame.filter.points_kept = c.points_kept;
    frame.voxel.voxels = nvox;
    frame.voxel.overflow_points = c.probe_overflow + c.capacity_overflow;
    frame.voxel.out_of_range_points = c.out_of_range;
    gstats.occupied_slots = occupied;
    gstats.probe_overflow_points = c.probe_overflow;
    frame.voxels.resize(nvox);  // capacity max_voxels: cannot fail
    std::memcpy(frame.voxels.x(), h_vox_x, nvox * sizeof(float));
    std::memcpy(frame.voxels.y(), h_vox_y, nvox * sizeof(float));
    std::memcpy(frame.voxels.z(), h_vox_z, nvox * sizeof(float));
    frame.degraded = frame.voxel.degraded();
  }
  Status floor_status = Status::kNoFloor;
  {
    ScopedStage s(timer, pipeline::Stage::kRansac);
    SN_TRY(fit_floor(nvox, floor_status));
  }
  {
    ScopedStage s(timer, pipeline::Stage::kSplit);
    // Refused only when the outputs hold fewer points than the voxels (sized so at init): degraded.
    if (segment::split_obstacles(frame.voxels.view(), frame.floor, h_mask, cfg.obstacle, frame.floor_points,
                        frame.obstacle_points, frame.split) != Status::kOk) {
      frame.degraded = true;
    }
  }
  float ms = 0.0f;
  if (cudaEventElapsedTime(&ms, ev[0], ev[1]) == cudaSuccess) gstats.device_ms_voxel = ms;
  if (nvox >= 3 && cudaEventElapsedTime(&ms, ev[2], ev[3]) == cudaSuccess) gstats.device_ms_ransac = ms;
  if (frame.degraded) {
    status = Status::kCapacityExceeded;
  } else {
    status = floor_status == Status::kOk ? Status::kOk : Status::kNoFloor;
  }
  return cudaSuccess;
}

GpuPipeline::GpuPipeline(const pipeline::CoreConfig& c, std::size_t max_input_points) : impl_(new Impl) {
  Impl& m = *impl_;
  m.cfg = c;
  m.max_in = max_input_points;
  m.cos_max_tilt = std::cos(c.ransac.max_tilt_rad);
  m.frame.voxels.reserve_at_init(c.voxel.max_voxels);
  m.frame.floor_points.reserve_at_init(c.voxel.max_voxels);
  m.frame.obstacle_points.reserve_at_init(c.voxel.max_voxels);
  if (validate(c)) {
    m.error = "invalid configuration";
    return;
  }
  if (max_input_points > filter::VoxelGrid::kMaxFramePoints) {
    m.error = "max_input_points over VoxelGrid::kMaxFramePoints";
    return;
  }
  const cudaError_t e = m.init();
  if (e != cudaSuccess) {
    m.error = std::string("CUDA: ") + cudaGetErrorString(e);
    return;
  }
  m.ready = true;
}

GpuPipeline::~GpuPipeline() { impl_->release(); }

bool GpuPipeline::ready() const { return impl_->ready; }
const std::string& GpuPipeline::error() const { return impl_->error; }
const pipeline::CoreConfig& GpuPipeline::config() const { return impl_->cfg; }
const pipeline::CoreFrame& GpuPipeline::frame() const { return impl_->frame; }
const GpuFrameStats& GpuPipeline::gpu_stats() const { return impl_->gstats; }

GpuPipeline::PinnedInput GpuPipeline::pinned_input() {
  return PinnedInput{impl_->h_in_x, impl_->h_in_y, impl_->h_in_z, impl_->ready ? impl_->max_in : 0};
}

Status GpuPipeline::process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, pipeline::StageTimer* timer) {
  Impl::Input src;
  src.cloud = in;
  return impl_->process(src, sensor_to_robot, timer);
}

bool GpuPipeline::reprojection_on_gpu() { return detail::reprojection_on_gpu(); }

Status GpuPipeline::process_disparity(const float* disparity, std::size_t stride, std::uint32_t width,
                                      std::uint32_t height, const cloud::ReprojectParams& params,
                                      const cloud::RigidTransform& sensor_to_robot, pipeline::StageTimer* timer) {
  Impl::Input src;
  src.disparity = disparity;
  src.stride = stride;
  src.width = width;
  src.height = height;
  src.rk = cloud::make_reproject_constants(params);
  const bool usable = disparity != nullptr && stride >= width && !validate(params) &&
                      detail::reprojection_on_gpu();
  if (!usable) src.cloud.size = impl_->max_in + 1;  // refused below, outputs cleared
  return impl_->process(src, sensor_to_robot, timer);
}

Status GpuPipeline::Impl::process(const Input& src, const cloud::RigidTransform& sensor_to_robot, pipeline::StageTimer* timer) {
  Impl& m = *this;
  m.frame.degraded = false;
  m.gstats = GpuFrameStats{};
  const std::size_t n_in = src.disparity != nullptr ? std::size_t{src.width} * src.height : src.cloud.size;
  if (!m.ready || n_in > m.max_in || src.cloud.size > m.max_in || validate(m.cfg.filter)) {
    m.frame.filter = filter::FilterStats{};
    m.frame.voxel = filter::VoxelStats{};
    m.frame.voxels.clear();
    m.frame.floor = segment::FloorFit{};
    m.frame.split = segment::SplitStats{};
    m.frame.floor_points.clear();
    m.frame.obstacle_points.clear();
    return Status::kInvalidArgument;
  }
  Status status = Status::kOk;
  const cudaError_t e = m.run(src, sensor_to_robot, timer, status);
  if (e != cudaSuccess) {
    // A device fault mid-frame: nothing of it can be trusted, and later frames will not run either.
    m.error = std::string("CUDA: ") + cudaGetErrorString(e);
    m.ready = false;
    m.frame.voxels.clear();
    m.frame.floor = segment::FloorFit{};
    m.frame.floor_points.clear();
    m.frame.obstacle_points.clear();
    return Status::kInvalidArgument;
  }
  return status;
}

}  // namespace stereonav::cuda
