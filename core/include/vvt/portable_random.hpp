#pragma once
// Small portable PRNG (splitmix64) with Box-Muller normals: the same stream on every platform and
// standard library (unlike std::normal_distribution), so seeded synthetic experiments and seeded
// test data are reproducible bit for bit.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace vvt {

class PortableRandom {
 public:
  // Where the 53-bit uniforms of normal() fall. midpoint: both in (0, 1), offset by half a step.
  // half_open: the first in (0, 1], the second in [0, 1): the simulated phaser's sensor-noise
  // stream, kept so that its seeded runs stay bit-identical.
  enum class NormalGrid { midpoint, half_open };

  explicit PortableRandom(std::uint64_t seed, NormalGrid grid = NormalGrid::midpoint)
      : state_(seed), grid_(grid) {}

  std::uint64_t next_u64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  // In (0, 1): 53 random bits, offset by half a step so the result is never 0 or 1.
  double uniform() {
    return (static_cast<double>(next_u64() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }

  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // Box-Muller: u1 must not be 0 (log), u2 spans one turn.
    double u1 = 0.0, u2 = 0.0;
    if (grid_ == NormalGrid::midpoint) {
      u1 = uniform();
      u2 = uniform();
    } else {
      u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
      u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
    }
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::uint64_t state_;
  NormalGrid grid_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace vvt
