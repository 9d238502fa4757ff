// Placeholder until the analyze verb lands; replaced by its implementation.
#include <iostream>

#include "commands.hpp"

namespace vvtctl {

int analyze_command(Args) {
  std::cerr << "vvtctl analyze: not implemented yet\n";
  return 2;
}

}  // namespace vvtctl
