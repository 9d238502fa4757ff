// Placeholder until the simulate verb lands; replaced by its implementation.
#include <iostream>

#include "commands.hpp"

namespace vvtctl {

int simulate_command(Args) {
  std::cerr << "vvtctl simulate: not implemented yet\n";
  return 2;
}

}  // namespace vvtctl
