#pragma once
// Embree-raycast spinning LiDAR. Defaults: Velodyne VLP-16 as in the CMU environment.
#include "detector/types.hpp"
#include "sim/normal_sampler.hpp"
#include "sim/world.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace explore {

struct LidarParams {
  int channels = 16;                    // VLP-16
  double vertical_min_deg = -15.0;      // VLP-16
  double vertical_max_deg = 15.0;       // VLP-16 (2 deg apart)
  std::vector<double> vertical_angles_deg;  // explicit list overrides min/max/channels
  int azimuth_samples = 350;            // CMU environment: 350 per revolution
  double rate_hz = 5.0;                 // CMU environment
  double min_range = 0.1;               // m
  double max_range = 130.0;             // m
  double noise_sigma = 0.008;           // m, Gaussian range noise (CMU environment)
  // The widest SIMD kernels Embree may use: "auto" (the CPU's widest, Embree's own
  // choice) or sse2, sse4.2, avx, avx2, avx512. Embree's kernels of different widths
  // can return different last bits of a distance, and a run follows them: runs agree
  // byte for byte across machines only at one ISA that all of them have. avx2: the
  // widest of nearly every x86-64 machine since 2015 (and of the machines the README's
  // earlier figures were measured on); AVX-512 machines then trace as AVX2 ones do.
  std::string embree_isa = "avx2";

  template <class V>
  void visit(V& v) {
    v("channels", channels);
    v("vertical_min_deg", vertical_min_deg);
    v("vertical_max_deg", vertical_max_deg);
    v("vertical_angles_deg", vertical_angles_deg);
    v("azimuth_samples", azimuth_samples);
    v("rate_hz", rate_hz);
    v("min_range", min_range);
    v("max_range", max_range);
    v("noise_sigma", noise_sigma);
    v("embree_isa", embree_isa);
  }
};

// The kernel sets lidar.embree_isa names besides "auto", narrowest first (Embree's
// SSE2, SSE4.2, AVX, AVX2 and AVX-512 kernels).
const std::vector<std::string>& embreeIsas();
// The same as one line for messages: "auto, sse2, sse4.2, avx, avx2 or avx512".
std::string embreeIsaList();

// What rays see: an Embree scene of triangles, plus (when built from a World) its upright
// cylinders as exact prisms (sim/prism_field.hpp) instead of their triangles. Both give the
// same distances (tests/sim/test_prism_field.cpp). Not thread-safe: fans reuse scratch.
class RayScene {
 public:
  // isa: LidarParams::embree_isa (a run passes its own; "auto" here, for the analytic
  // tests, which hold at every ISA); one this CPU lacks is an error (std::runtime_error).
  explicit RayScene(const TriangleMesh& mesh, const std::string& isa = "auto");
  explicit RayScene(const World& world, const std::string& isa = "auto");
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Distance to the first hit along unit `dir` within [tnear, tfar], or +inf.
  float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar) const;
  // Many rays at once (coherent stream/packets); out[i] = distance or +inf.
  // Traced in packets of 16 consecutive rays: order them so that neighbours are close.
  void castMany(const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, int n, float tnear,
                float tfar, float* out) const;
  // Same, all rays from one origin (a LiDAR fan): the fast path for prisms.
  void castMany(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n, float tnear,
                float tfar, float* out) const;
  // The widest kernels Embree may use here: the isa asked for, or for "auto" the CPU's.
  const std::string& isa() const;

 private:
  void build(const TriangleMesh& mesh, const std::string& isa);  // the Embree part
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Spinning LiDAR. scan() returns channels x azimuth_samples rays, ordered
// rays[a * channels + c]: azimuth a at 360 deg * a / azimuth_samples (counter-clockwise
// from the sensor's +x), channel c at verticalAnglesDeg()[c] (elevation above the
// sensor's x-y plane). Sensor frame: x forward, y left, z up. A hit has a noisy
// range clamped to [min_range, max_range]; a miss has hit = false and range = max_range.
class Lidar {
 public:
  Lidar(const RayScene& scene, const LidarParams& params, std::uint64_t seed);
  const LidarParams& params() const { return params_; }
  std::vector<double> verticalAnglesDeg() const;
  // One full revolution from sensor_pose (taken as instantaneous).
  Scan scan(const Pose& sensor_pose, double time_s);
  // Same, into `out`, reusing its storage (the episode's per-scan path: no allocation).
  void scan(const Pose& sensor_pose, double time_s, Scan& out);

 private:
  const RayScene& scene_;
  LidarParams params_;
  NormalSampler noise_;                 // range noise, seeded
  int channels_ = 0;
  std::vector<Eigen::Vector3f> dirs_;   // unit directions in the sensor frame, rays[] order
  std::vector<int> order_;              // trace order -> ray index (coherent 16-ray tiles)
  std::vector<Eigen::Vector3f> trace_dirs_;  // world-frame directions in trace order (scratch)
  std::vector<float> trace_dist_;            // hit distances in trace order (scratch)
  std::vector<Eigen::Vector3f> ray_dirs_;    // the same two in rays[] order (scratch)
  std::vector<float> ray_dist_;
};

}  // namespace explore
