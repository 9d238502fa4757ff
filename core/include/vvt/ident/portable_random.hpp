#pragma once
// Small portable PRNG (splitmix64) with Box-Muller normals: the same stream on every platform and
// standard library, so seeded synthetic experiments are reproducible bit for bit.

#include <cstdint>

namespace vvt::ident {

class PortableRandom {
 public:
  explicit PortableRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next_u64();
  double uniform();  // in (0, 1)
  double normal();   // standard normal

 private:
  std::uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace vvt::ident
