// Ziggurat sampler: moments, the CDF against erf (Kolmogorov-Smirnov), the tails, determinism.
#include "sim/normal_sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace explore {
namespace {

std::vector<double> draw(std::uint64_t seed, int n) {
  NormalSampler g(seed);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = g();
  return v;
}

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(NormalSampler, Moments) {
  const auto v = draw(7, 1000000);
  double m = 0, m2 = 0, m3 = 0, m4 = 0;
  for (double x : v) {
    m += x;
    m2 += x * x;
    m3 += x * x * x;
    m4 += x * x * x * x;
  }
  const double n = static_cast<double>(v.size());
  // Standard errors for n = 1e6: mean 0.001, variance 0.0014, skewness 0.0024, kurtosis 0.005.
  EXPECT_NEAR(m / n, 0.0, 0.005);
  EXPECT_NEAR(m2 / n, 1.0, 0.007);
  EXPECT_NEAR(m3 / n, 0.0, 0.012);
  EXPECT_NEAR(m4 / n, 3.0, 0.04);
}

TEST(NormalSampler, MatchesTheNormalCdf) {
  auto v = draw(11, 200000);
  std::sort(v.begin(), v.end());
  double d = 0;
  const double n = static_cast<double>(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double F = phi(v[i]);
    d = std::max({d, std::abs(F - i / n), std::abs((i + 1) / n - F)});
  }
  // Kolmogorov-Smirnov at alpha = 0.001: D < 1.95 / sqrt(n) = 0.0044.
  EXPECT_LT(d, 1.95 / std::sqrt(n));
}

TEST(NormalSampler, TailsBeyondTheZigguratBase) {
  // P(|x| > 3.4426) = 5.76e-4 (the ziggurat's tail branch) and P(|x| > 4) = 6.33e-5.
  const auto v = draw(3, 4000000);
  const double n = static_cast<double>(v.size());
  const auto beyond = [&](double a) {
    return std::count_if(v.begin(), v.end(), [a](double x) { return std::abs(x) > a; }) / n;
  };
  EXPECT_NEAR(beyond(3.442619855899), 2 * (1 - phi(3.442619855899)), 5 * std::sqrt(5.76e-4 / n));
  EXPECT_NEAR(beyond(4.0), 2 * (1 - phi(4.0)), 5 * std::sqrt(6.33e-5 / n));
  EXPECT_NEAR(beyond(1.0), 2 * (1 - phi(1.0)), 5 * std::sqrt(0.32 / n));
  // Symmetric: as many draws beyond +2 as below -2.
  const auto hi = std::count_if(v.begin(), v.end(), [](double x) { return x > 2; });
  const auto lo = std::count_if(v.begin(), v.end(), [](double x) { return x < -2; });
  EXPECT_NEAR(static_cast<double>(hi - lo), 0.0, 5 * std::sqrt(static_cast<double>(hi + lo)));
}

TEST(NormalSampler, DeterministicPerSeed) {
  EXPECT_EQ(draw(5, 1000), draw(5, 1000));
  EXPECT_NE(draw(5, 1000), draw(6, 1000));
}

}  // namespace
}  // namespace explore
