#include "server_rotation.hpp"

#include <algorithm>
#include <stdexcept>

namespace vvt::agent {

ServerRotation::ServerRotation(std::size_t servers) : servers_(servers) {
  if (servers_ == 0) throw std::invalid_argument("ServerRotation needs at least one server");
}

void ServerRotation::welcomed() {
  failed_in_pass_ = 0;
  backoff_ = kFirstBackoff;
  if (last_welcomed_ && *last_welcomed_ != current_) ++failovers_;
  last_welcomed_ = current_;
}

ServerRotation::Next ServerRotation::failed(bool link_was_up) {
  current_ = (current_ + 1) % servers_;
  std::chrono::milliseconds delay{0};
  if (++failed_in_pass_ >= servers_) {  // every replica failed: back off before the next pass
    failed_in_pass_ = 0;
    delay = backoff_;
    backoff_ = std::min(kMaxBackoff, backoff_ * 2);
  } else if (link_was_up) {
    delay = kFirstBackoff;
  }
  return {current_, delay};
}

}  // namespace vvt::agent
