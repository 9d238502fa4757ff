#pragma once
// The double-precision constants the numerics share (one definition, not one per file).

#include <limits>

namespace vvt {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace vvt
