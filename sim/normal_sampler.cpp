// Ziggurat normal sampler (see normal_sampler.hpp).
#include "sim/normal_sampler.hpp"

#include <array>
#include <cmath>
#include <cstdlib>

namespace explore {
namespace {

constexpr int kLayers = 128;
constexpr double kR = 3.442619855899;           // start of the tail (128 layers)
constexpr double kV = 9.91256303526217e-3;      // area of each layer
constexpr double kScale = 2147483648.0;         // 2^31: hz is a signed 32-bit value

struct Tables {
  std::array<std::int64_t, kLayers> k{};  // |hz| < k[i]: inside layer i's rectangle
  std::array<double, kLayers> w{};        // hz * w[i] = x
  std::array<double, kLayers> f{};        // density exp(-x^2/2) at layer i's edge
  Tables() {
    double dn = kR, tn = kR;
    const double q = kV / std::exp(-0.5 * dn * dn);
    k[0] = static_cast<std::int64_t>((dn / q) * kScale);
    k[1] = 0;
    w[0] = q / kScale;
    w[kLayers - 1] = dn / kScale;
    f[0] = 1.0;
    f[kLayers - 1] = std::exp(-0.5 * dn * dn);
    for (int i = kLayers - 2; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(kV / dn + std::exp(-0.5 * dn * dn)));
      k[i + 1] = static_cast<std::int64_t>((dn / tn) * kScale);
      tn = dn;
      f[i] = std::exp(-0.5 * dn * dn);
      w[i] = dn / kScale;
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

std::uint64_t NormalSampler::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double NormalSampler::uniform() { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

double NormalSampler::operator()() {
  const Tables& t = tables();
  for (;;) {
    const std::int64_t hz = static_cast<std::int32_t>(next() >> 32);
    const auto i = static_cast<std::size_t>(hz & (kLayers - 1));
    const double x = static_cast<double>(hz) * t.w[i];
    if (std::llabs(hz) < t.k[i]) return x;  // inside layer i's rectangle: 98.8% of draws
    // The rare cases: the tail beyond kR (Marsaglia's exponential rejection), or a
    // wedge between the layer's rectangle and the density; rejected: draw again.
    if (i == 0) return tail(hz > 0);
    if (t.f[i] + uniform() * (t.f[i - 1] - t.f[i]) < std::exp(-0.5 * x * x)) return x;
  }
}

double NormalSampler::tail(bool positive) {
  double xt, y;
  do {
    xt = -std::log(uniform()) / kR;
    y = -std::log(uniform());
  } while (y + y < xt * xt);
  return positive ? kR + xt : -kR - xt;
}

}  // namespace explore
