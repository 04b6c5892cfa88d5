// Upright prisms for the LiDAR (see prism_field.hpp).
#include "sim/prism_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace explore {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Azimuth bins of a fan: ~0.35 deg each, about the VLP-16's azimuth step. Not critical:
// forest scans traced as fast with 512 or 2048 (ratios 1.00 to 1.01, 7 pairs each).
constexpr int kBins = 1024;
// Margins that keep the binning and culling conservative under float rounding.
constexpr float kRelMargin = 1e-5f;
constexpr float kAbsMargin = 1e-4f;  // m
// Rays with less horizontal component than this test every prism.
constexpr float kVertical = 1e-6f;

// Monotonic stand-in for atan2(y, x) in [0, 4): cheaper, and enough to bin directions.
// (0, 0) gives 1.
inline float pseudoAngle(float x, float y) {
  const float p = x / std::max(std::abs(x) + std::abs(y), 1e-30f);
  return y < 0 ? 3.0f + p : 1.0f - p;
}

inline int binOf(float pseudo_angle) {
  return std::clamp(static_cast<int>(pseudo_angle * (kBins / 4.0f)), 0, kBins - 1);
}

}  // namespace

PrismField::PrismField(const std::vector<UprightPrism>& prisms) {
  std::map<std::pair<int, double>, int> normals;  // (faces, yaw) -> offset in nx_/ny_
  prisms_.reserve(prisms.size());
  for (const UprightPrism& u : prisms) {
    if (!(u.segments >= 3 && u.radius > 0 && u.height > 0 && u.base.allFinite()))
      throw std::invalid_argument("PrismField: a prism needs >= 3 segments, a positive radius and height");
    const auto key = std::make_pair(u.segments, u.yaw);
    auto it = normals.find(key);
    if (it == normals.end()) {
      it = normals.emplace(key, static_cast<int>(nx_.size())).first;
      // Face k joins corners k and k + 1 (at yaw + 2 pi k / n): its normal is halfway between.
      for (int k = 0; k < u.segments; ++k) {
        const double a = u.yaw + 2.0 * M_PI * (k + 0.5) / u.segments;
        nx_.push_back(static_cast<float>(std::cos(a)));
        ny_.push_back(static_cast<float>(std::sin(a)));
      }
    }
    Prism p;
    p.cx = static_cast<float>(u.base.x());
    p.cy = static_cast<float>(u.base.y());
    p.z0 = static_cast<float>(u.base.z());
    p.z1 = static_cast<float>(u.base.z() + u.height);
    p.radius = static_cast<float>(u.radius);
    p.apothem = static_cast<float>(u.radius * std::cos(M_PI / u.segments));
    p.faces = u.segments;
    p.normals = it->second;
    prisms_.push_back(p);
  }
}

// The circumscribed circle first (a line meets the polygon only inside it), then
// Cyrus-Beck over the z slab and all faces: every front face bounds the entry from below,
// every back face bounds the exit from above. (Only the faces at the circle's entry and
// exit and their neighbours would do, but that measured 13% slower for 16 faces, and a
// branch-free loop over all faces 12% slower.) A ray from inside reports where it leaves,
// like a ray from inside a closed triangle mesh.
float PrismField::hitPrism(const Prism& p, float ox, float oy, float oz, float dx, float dy, float dz,
                           float tnear, float tfar) const {
  ox -= p.cx;
  oy -= p.cy;
  // Cheap rejection by the circumscribed circle: outside it and moving away, or passing by.
  const float a = dx * dx + dy * dy, b = ox * dx + oy * dy, c = ox * ox + oy * oy - p.radius * p.radius;
  if (c > 0 && (b >= 0 || b * b < a * c)) return kInf;
  float t_in = -kInf, t_out = kInf;
  if (dz != 0) {
    float ta = (p.z0 - oz) / dz, tb = (p.z1 - oz) / dz;
    if (ta > tb) std::swap(ta, tb);
    t_in = ta;
    t_out = tb;
  } else if (oz < p.z0 || oz > p.z1) {
    return kInf;
  }
  const float* nx = &nx_[p.normals];
  const float* ny = &ny_[p.normals];
  for (int k = 0; k < p.faces; ++k) {
    const float nd = nx[k] * dx + ny[k] * dy;
    const float no = nx[k] * ox + ny[k] * oy - p.apothem;  // > 0: origin outside this face
    if (nd < 0) {
      t_in = std::max(t_in, -no / nd);
    } else if (nd > 0) {
      t_out = std::min(t_out, -no / nd);
    } else if (no > 0) {
      return kInf;  // parallel to the face, outside it
    }
  }
  if (t_in > t_out) return kInf;
  const float t = t_in >= tnear ? t_in : t_out;
  return t >= tnear && t <= tfar ? t : kInf;
}

float PrismField::hit(std::size_t i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear,
                      float tfar) const {
  return hitPrism(prisms_.at(i), o.x(), o.y(), o.z(), d.x(), d.y(), d.z(), tnear, tfar);
}

float PrismField::cast(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar) const {
  float best = kInf;
  for (const Prism& p : prisms_) {
    const float t = hitPrism(p, o.x(), o.y(), o.z(), d.x(), d.y(), d.z(), tnear, std::min(best, tfar));
    if (t < best) best = t;
  }
  return best;
}

// Bins the prisms by the azimuths their footprints cover from `o`, each bin's list nearest
// first. A prism whose circumscribed circle holds the origin's vertical goes to always_.
void PrismField::bin(const Eigen::Vector3f& o, float tfar) {
  const int n = static_cast<int>(prisms_.size());
  key_.resize(n);
  first_bin_.resize(n);
  last_bin_.resize(n);
  // Distances and tangent bins of all prisms in one loop (vectorised), then the exceptions.
  for (int i = 0; i < n; ++i) {
    const Prism& p = prisms_[i];
    const float dx = p.cx - o.x(), dy = p.cy - o.y();
    const float d = std::sqrt(dx * dx + dy * dy);
    const float r = p.radius * (1 + kRelMargin) + kAbsMargin;
    key_[i] = d - r;
    // Directions of the two tangents from the origin to the circle: the centre direction
    // turned by -/+ asin(r / d). (Meaningless when d <= 2 r: those are handled below.)
    const float inv = 1.0f / std::max(d, 2 * r), s = r * inv, co = std::sqrt(std::max(0.0f, 1 - s * s));
    const float ux = dx * inv, uy = dy * inv;
    const float lx = ux * co + uy * s, ly = uy * co - ux * s, hx = ux * co - uy * s, hy = uy * co + ux * s;
    // A hundredth of a bin of slack against rounding at bin edges, wrapping through 0 = 4.
    constexpr float kSlack = 0.01f * 4.0f / kBins;
    const float lo = pseudoAngle(lx, ly) - kSlack, hi = pseudoAngle(hx, hy) + kSlack;
    first_bin_[i] = binOf(lo < 0 ? lo + 4 : lo);
    last_bin_[i] = binOf(hi >= 4 ? hi - 4 : hi);
  }
  always_.clear();
  for (int i = 0; i < n; ++i) {
    const Prism& p = prisms_[i];
    const float r = p.radius * (1 + kRelMargin) + kAbsMargin;
    if (key_[i] + r <= 2 * r) {  // near enough that the tangent construction loses precision
      always_.push_back(i);
      first_bin_[i] = -1;
    } else if (key_[i] > tfar) {
      first_bin_[i] = -1;  // out of reach
    }
  }
  // Nearest first, ties by index: a unique order, whatever order_ held before. Consecutive
  // fans of a moving sensor are nearly in the same order, so insertion sort from the last
  // one is linear; a jump (many moves) falls back to std::sort.
  if (static_cast<int>(order_.size()) != n) {
    order_.resize(n);
    for (int i = 0; i < n; ++i) order_[i] = i;
  }
  const auto before = [this](int a, int b) { return key_[a] < key_[b] || (key_[a] == key_[b] && a < b); };
  long moves = 0;
  const long budget = 8L * n;
  for (int i = 1; i < n && moves <= budget; ++i) {
    const int v = order_[i];
    int j = i;
    for (; j > 0 && before(v, order_[j - 1]); --j) order_[j] = order_[j - 1];
    order_[j] = v;
    moves += i - j;
  }
  if (moves > budget) std::sort(order_.begin(), order_.end(), before);

  auto forBins = [](int b0, int b1, auto&& f) {
    if (b0 <= b1) {
      for (int b = b0; b <= b1; ++b) f(b);
    } else {  // wraps through pseudo-angle 0
      for (int b = b0; b < kBins; ++b) f(b);
      for (int b = 0; b <= b1; ++b) f(b);
    }
  };
  bin_start_.assign(kBins + 1, 0);
  for (int i : order_)
    if (first_bin_[i] >= 0) forBins(first_bin_[i], last_bin_[i], [this](int b) { ++bin_start_[b + 1]; });
  for (int b = 0; b < kBins; ++b) bin_start_[b + 1] += bin_start_[b];
  candidates_.resize(bin_start_[kBins]);
  bin_fill_.assign(bin_start_.begin(), bin_start_.end() - 1);
  for (int i : order_) {
    if (first_bin_[i] < 0) continue;
    const Prism& p = prisms_[i];
    const float r = p.radius * (1 + kRelMargin) + kAbsMargin;
    const Candidate c{key_[i], key_[i] + 2 * r, p.z0 - o.z(), p.z1 - o.z(), i};
    forBins(first_bin_[i], last_bin_[i], [&](int b) { candidates_[bin_fill_[b]++] = c; });
  }
}

void PrismField::castFan(const Eigen::Vector3f& o, const Eigen::Vector3f* dirs, int n, float tnear, float tfar,
                         float* dist) {
  if (prisms_.empty() || n <= 0) return;
  bin(o, tfar);
  // Per ray: horizontal length, slope and azimuth bin, in a loop of its own over plain
  // arrays (vectorised).
  ray_dx_.resize(n);
  ray_dy_.resize(n);
  ray_dz_.resize(n);
  ray_h_.resize(n);
  ray_slope_.resize(n);
  ray_bin_.resize(n);
  for (int i = 0; i < n; ++i) {
    ray_dx_[i] = dirs[i].x();
    ray_dy_[i] = dirs[i].y();
    ray_dz_[i] = dirs[i].z();
  }
  const float* rdx = ray_dx_.data();
  const float* rdy = ray_dy_.data();
  const float* rdz = ray_dz_.data();
  float* rh = ray_h_.data();
  float* rs = ray_slope_.data();
  int* rb = ray_bin_.data();
  for (int i = 0; i < n; ++i) {
    const float dx = rdx[i], dy = rdy[i];
    const float h = std::sqrt(dx * dx + dy * dy);
    rh[i] = h;
    rs[i] = rdz[i] / std::max(h, kVertical);
    rb[i] = binOf(pseudoAngle(dx, dy));
  }
  const float ox = o.x(), oy = o.y(), oz = o.z();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& d = dirs[i];
    float best = std::min(dist[i], tfar);
    bool found = false;
    for (int id : always_) {
      const float t = hitPrism(prisms_[id], ox, oy, oz, d.x(), d.y(), d.z(), tnear, best);
      if (t < best) {
        best = t;
        found = true;
      }
    }
    const int b = ray_bin_[i];
    if (ray_h_[i] < kVertical) {  // no azimuth to bin by
      const float t = cast(o, d, tnear, best);
      if (t < best) {
        best = t;
        found = true;
      }
    } else {
      // A hit at distance t lies t * h from the origin horizontally, at height t * dz.
      const float h = ray_h_[i], slope = ray_slope_[i];
      float reach = best * h + kAbsMargin;  // horizontal distance of the current hit
      for (int k = bin_start_[b], end = bin_start_[b + 1]; k < end; ++k) {
        const Candidate& c = candidates_[k];
        if (c.near > reach) break;  // this and all later ones start beyond the current hit
        // Height of the ray over the prism's distance band vs the prism's z range.
        const float za = c.near * slope, zb = c.far * slope;
        const float margin = kAbsMargin + kRelMargin * c.far;
        if (std::min(za, zb) > c.z1 + margin || std::max(za, zb) < c.z0 - margin) continue;
        const float t = hitPrism(prisms_[c.id], ox, oy, oz, d.x(), d.y(), d.z(), tnear, best);
        if (t < best) {
          best = t;
          found = true;
          reach = best * h + kAbsMargin;
        }
      }
    }
    if (found) dist[i] = best;
  }
}

}  // namespace explore
