// Placeholder until the identify verb lands; replaced by its implementation.
#include <iostream>

#include "commands.hpp"

namespace vvtctl {

int identify_command(Args) {
  std::cerr << "vvtctl identify: not implemented yet\n";
  return 2;
}

}  // namespace vvtctl
