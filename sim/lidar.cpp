// Embree-raycast spinning LiDAR (see lidar.hpp).
#include "sim/lidar.hpp"

#include "sim/prism_field.hpp"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace explore {
namespace {

// Embree's docs: without flush-to-zero / denormals-are-zero in the MXCSR of each
// tracing thread, traversal can slow down severely. Set once per thread.
void enableFlushToZero() {
  thread_local bool done = false;
  if (done) return;
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  done = true;
}

// Embree's kernel sets, narrowest first. Embree runs the widest this CPU has unless its
// max_isa caps it; a machine without the capped set would silently use a narrower one
// (and trace other last bits), so that is an error instead.
int cpuWidestIsa() {  // index into embreeIsas()
  __builtin_cpu_init();
  // Embree's AVX-512 kernels (SKX) need F, DQ, CD, BW and VL; its AVX2 ones also FMA and BMI.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl"))
    return 4;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
      __builtin_cpu_supports("bmi2"))
    return 3;
  if (__builtin_cpu_supports("avx")) return 2;
  if (__builtin_cpu_supports("sse4.2")) return 1;
  return 0;
}

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kPacket = 16;

}  // namespace

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  mutable PrismField prisms;  // mutable: a fan's binning scratch
  std::string isa;            // the widest kernels Embree may use
  // Released here, so that a constructor that throws leaks nothing.
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

// The upright cylinders of a world, and its mesh without their triangles.
TriangleMesh withoutPrisms(const World& world, std::vector<UprightPrism>& prisms) {
  TriangleMesh rest;
  rest.vertices = world.mesh.vertices;
  std::size_t next = 0;  // first triangle not yet copied
  for (const WorldItem& item : world.items) {
    if (!item.upright_prism) continue;
    rest.triangles.insert(rest.triangles.end(), world.mesh.triangles.begin() + next,
                          world.mesh.triangles.begin() + item.first_triangle);
    next = item.first_triangle + item.triangle_count;
    prisms.push_back(item.prism);
  }
  rest.triangles.insert(rest.triangles.end(), world.mesh.triangles.begin() + next, world.mesh.triangles.end());
  return rest;
}

}  // namespace

RayScene::RayScene(const World& world, const std::string& isa) {
  std::vector<UprightPrism> prisms;
  const TriangleMesh rest = withoutPrisms(world, prisms);
  build(rest, isa);
  impl_->prisms = PrismField(prisms);
}

RayScene::RayScene(const TriangleMesh& mesh, const std::string& isa) { build(mesh, isa); }

const std::string& RayScene::isa() const { return impl_->isa; }

const std::vector<std::string>& embreeIsas() {
  static const std::vector<std::string> isas = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
  return isas;
}

std::string embreeIsaList() {
  std::string s = "auto";
  const std::vector<std::string>& isas = embreeIsas();
  for (std::size_t i = 0; i < isas.size(); ++i) s += (i + 1 == isas.size() ? " or " : ", ") + isas[i];
  return s;
}

void RayScene::build(const TriangleMesh& mesh, const std::string& isa) {
  impl_ = std::make_unique<Impl>();
  enableFlushToZero();
  const int widest = cpuWidestIsa();
  std::string config;  // empty: Embree's own choice, the widest
  const std::vector<std::string>& isas = embreeIsas();
  if (isa == "auto") {
    impl_->isa = isas[widest];
  } else {
    const auto it = std::find(isas.begin(), isas.end(), isa);
    if (it == isas.end())
      throw std::runtime_error("lidar.embree_isa: unknown ISA '" + isa + "' (" + embreeIsaList() + ")");
    if (it - isas.begin() > widest)
      throw std::runtime_error("lidar.embree_isa: this CPU has no " + isa + " (its widest is " + isas[widest] +
                               "); set lidar.embree_isa to " + isas[widest] +
                               " or auto (its runs then differ from those of " + isa + " machines)");
    impl_->isa = isa;
    config = "max_isa=" + isa;  // also caps the BVH builder's kernels: the same tree
  }
  // The scene is built once and traced millions of times: high-quality BVH.
  impl_->device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!impl_->device)
    throw std::runtime_error("RayScene: cannot create Embree device (error " +
                             std::to_string(rtcGetDeviceError(nullptr)) + ")");
  impl_->scene = rtcNewScene(impl_->device);
  // Robust: watertight traversal, so rays aimed at shared edges of a quad never leak through.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  const int nv = static_cast<int>(mesh.vertices.size());
  if (!mesh.triangles.empty()) {
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || t[k] >= nv)
          throw std::invalid_argument("RayScene: triangle index " + std::to_string(t[k]) +
                                      " out of range (" + std::to_string(nv) + " vertices)");
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      v[3 * i + 0] = mesh.vertices[i].x();
      v[3 * i + 1] = mesh.vertices[i].y();
      v[3 * i + 2] = mesh.vertices[i].z();
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(impl_->device);
  if (err != RTC_ERROR_NONE) {
    throw std::runtime_error("RayScene: Embree scene build failed (error " + std::to_string(err) + ")");
  }
}

RayScene::~RayScene() = default;

float RayScene::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear,
                     float tfar) const {
  enableFlushToZero();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = dir.x();
  rh.ray.dir_y = dir.y();
  rh.ray.dir_z = dir.z();
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  const float t = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kInf : rh.ray.tfar;
  return impl_->prisms.empty() ? t : std::min(t, impl_->prisms.cast(origin, dir, tnear, std::min(t, tfar)));
}

namespace {

// Traces rays [0, n) in packets of 16 (SoA); origin(i) and dir(i) give ray i. out[i]
// (+inf: nothing yet) is lowered to the hit within [tnear, min(out[i], tfar)].
template <class OriginFn>
void tracePackets(RTCScene scene, OriginFn origin, const Eigen::Vector3f* dirs, int n, float tnear,
                  float tfar, float* out) {
  enableFlushToZero();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // LiDAR rays of a packet are neighbours
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacket];
  // Embree writes only tfar and the hit: the other ray fields are set once.
  for (int k = 0; k < kPacket; ++k) {
    rh.ray.tnear[k] = tnear;
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
  }
  for (int base = 0; base < n; base += kPacket) {
    const int m = std::min(kPacket, n - base);
    for (int k = 0; k < kPacket; ++k) {
      const int i = base + (k < m ? k : 0);  // pad with a copy of the first ray (masked off)
      const Eigen::Vector3f& o = origin(i);
      const Eigen::Vector3f& d = dirs[i];
      valid[k] = k < m ? -1 : 0;
      rh.ray.org_x[k] = o.x();
      rh.ray.org_y[k] = o.y();
      rh.ray.org_z[k] = o.z();
      rh.ray.dir_x[k] = d.x();
      rh.ray.dir_y[k] = d.y();
      rh.ray.dir_z[k] = d.z();
      rh.ray.tfar[k] = std::min(tfar, out[i]);
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (int k = 0; k < m; ++k)
      if (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) out[base + k] = rh.ray.tfar[k];
  }
}

}  // namespace

void RayScene::castMany(const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, int n,
                        float tnear, float tfar, float* out) const {
  std::fill(out, out + n, kInf);
  tracePackets(impl_->scene, [origins](int i) -> const Eigen::Vector3f& { return origins[i]; }, dirs,
               n, tnear, tfar, out);
  if (impl_->prisms.empty()) return;
  for (int i = 0; i < n; ++i)
    out[i] = std::min(out[i], impl_->prisms.cast(origins[i], dirs[i], tnear, std::min(out[i], tfar)));
}

void RayScene::castMany(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n, float tnear,
                        float tfar, float* out) const {
  // Prisms first: a ray that hits a trunk then traces the rest of the scene only up to it.
  std::fill(out, out + n, kInf);
  impl_->prisms.castFan(origin, dirs, n, tnear, tfar, out);
  tracePackets(impl_->scene, [&origin](int) -> const Eigen::Vector3f& { return origin; }, dirs, n,
               tnear, tfar, out);
}

// ---------------------------------------------------------------------------

namespace {
std::vector<double> lidarVerticalAnglesDeg(const LidarParams& p) {
  if (!p.vertical_angles_deg.empty()) return p.vertical_angles_deg;
  std::vector<double> a(static_cast<std::size_t>(std::max(p.channels, 0)));
  for (int i = 0; i < p.channels; ++i)
    a[i] = p.channels == 1 ? p.vertical_min_deg
                           : p.vertical_min_deg + (p.vertical_max_deg - p.vertical_min_deg) * i /
                                                      (p.channels - 1);
  return a;
}
}  // namespace

Lidar::Lidar(const RayScene& scene, const LidarParams& params, std::uint64_t seed)
    : scene_(scene), params_(params), noise_(seed) {
  if (params_.vertical_angles_deg.empty() && params_.channels < 1)
    throw std::invalid_argument("lidar.channels must be >= 1 (got " + std::to_string(params_.channels) + ")");
  if (params_.azimuth_samples < 1)
    throw std::invalid_argument("lidar.azimuth_samples must be >= 1 (got " +
                                std::to_string(params_.azimuth_samples) + ")");
  if (!(params_.min_range >= 0.0 && params_.max_range > params_.min_range))
    throw std::invalid_argument("lidar: need 0 <= min_range < max_range");
  if (!(params_.noise_sigma >= 0.0)) throw std::invalid_argument("lidar.noise_sigma must be >= 0");
  const std::vector<double> vert = lidarVerticalAnglesDeg(params_);
  for (double a : vert)
    if (!(a > -90.0 && a < 90.0))
      throw std::invalid_argument("lidar: vertical angle " + std::to_string(a) + " deg not in (-90, 90)");
  channels_ = static_cast<int>(vert.size());
  const int na = params_.azimuth_samples;
  // In 64 bits: the int product overflows long before memory runs out (the run's own
  // limit is limits.max_rays_per_scan, checked with the config).
  if (std::int64_t(channels_) * na > std::int64_t(1) << 30)
    throw std::invalid_argument("lidar: " + std::to_string(channels_) + " channels x " + std::to_string(na) +
                                " azimuth samples is more than 2^30 rays per scan");
  const int n = channels_ * na;
  dirs_.resize(n);
  for (int a = 0; a < na; ++a) {
    const double az = 2.0 * M_PI * a / na;
    for (int c = 0; c < channels_; ++c) {
      const double el = vert[c] * M_PI / 180.0;
      dirs_[a * channels_ + c] = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                                 std::sin(el))
                                     .cast<float>();
    }
  }
  // Trace order: tiles of (up to) 2 channels x 8 azimuths, so that the 16 rays of a
  // packet are angular neighbours (coherent traversal). Rays of one channel meet the ground
  // at similar distances: against 4 x 4 tiles, 2 x 8 traced the garage 12% and the forest's
  // ground 19% faster, the corridor 2.5% slower.
  const int tc = std::min(channels_, 2);
  const int ta = std::max(1, kPacket / tc);
  order_.reserve(n);
  for (int a0 = 0; a0 < na; a0 += ta)
    for (int c0 = 0; c0 < channels_; c0 += tc)
      for (int a = a0; a < std::min(na, a0 + ta); ++a)
        for (int c = c0; c < std::min(channels_, c0 + tc); ++c) order_.push_back(a * channels_ + c);
  trace_dirs_.resize(n);
  trace_dist_.resize(n);
  ray_dirs_.resize(n);
  ray_dist_.resize(n);
}

std::vector<double> Lidar::verticalAnglesDeg() const { return lidarVerticalAnglesDeg(params_); }

Scan Lidar::scan(const Pose& sensor_pose, double time_s) {
  Scan s;
  scan(sensor_pose, time_s, s);
  return s;
}

void Lidar::scan(const Pose& sensor_pose, double time_s, Scan& s) {
  s.time_s = time_s;
  s.sensor_pose = sensor_pose;
  const int n = static_cast<int>(dirs_.size());
  const Eigen::Matrix3f R = sensor_pose.rotation().cast<float>();
  const Eigen::Vector3f o = sensor_pose.position.cast<float>();
  for (int k = 0; k < n; ++k) trace_dirs_[k] = R * dirs_[order_[k]];
  const float tmin = static_cast<float>(params_.min_range);
  const float tmax = static_cast<float>(params_.max_range);
  scene_.castMany(o, trace_dirs_.data(), n, tmin, tmax, trace_dist_.data());

  s.rays.resize(n);
  const float sigma = static_cast<float>(params_.noise_sigma);
  const bool noisy = params_.noise_sigma > 0.0;
  // Back to ray order first, so that the noise is drawn in ray order: results then do not
  // depend on the trace order, which is a speed detail.
  for (int k = 0; k < n; ++k) {
    ray_dist_[order_[k]] = trace_dist_[k];
    ray_dirs_[order_[k]] = trace_dirs_[k];
  }
  for (int i = 0; i < n; ++i) {
    ScanRay& r = s.rays[i];
    const float d = ray_dist_[i];
    r.hit = d < kInf;
    if (r.hit) {
      const float range = noisy ? d + sigma * static_cast<float>(noise_()) : d;
      r.range = std::clamp(range, tmin, tmax);
    } else {
      r.range = tmax;
    }
    r.p_sensor = dirs_[i] * r.range;
    r.p_world = o + ray_dirs_[i] * r.range;
  }
}

}  // namespace explore
