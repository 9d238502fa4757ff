// Placeholder until the design verb lands; replaced by its implementation.
#include <iostream>

#include "commands.hpp"

namespace vvtctl {

int design_command(Args) {
  std::cerr << "vvtctl design: not implemented yet\n";
  return 2;
}

}  // namespace vvtctl
