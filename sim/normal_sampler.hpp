#pragma once
// Seeded standard-normal sampler: Marsaglia & Tsang's ziggurat (J. Stat. Softw. 5(8), 2000)
// on splitmix64. The LiDAR draws one value per hit ray (5,600 per VLP-16 scan), and
// std::normal_distribution on std::mt19937_64 cost about 13% of a forest scan
// (bench_lidar, forest vs forest_noiseless); the ziggurat needs one 64-bit draw, one
// table lookup and one multiply for 98.8% of its samples.
#include <cstdint>

namespace explore {

class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed) : state_(seed) {}
  // One N(0, 1) sample; the sequence is a pure function of the seed.
  double operator()();

 private:
  std::uint64_t next();  // splitmix64
  double uniform();      // (0, 1)
  double tail(bool positive);  // beyond the base layer
  std::uint64_t state_;
};

}  // namespace explore
