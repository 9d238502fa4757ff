#include "connection_gate.hpp"

namespace vvt::server {

std::unique_ptr<ConnectionGate::Ticket> ConnectionGate::enter(const std::string& client) {
  std::lock_guard lock(mutex_);
  int& mine = per_client_[client];
  if (total_ >= max_total_ || mine >= max_per_client_) {
    if (mine == 0) per_client_.erase(client);
    return nullptr;
  }
  ++total_;
  ++mine;
  return std::make_unique<Ticket>(shared_from_this(), client);
}

void ConnectionGate::leave(const std::string& client) {
  std::lock_guard lock(mutex_);
  --total_;
  if (auto it = per_client_.find(client); it != per_client_.end() && --it->second == 0) {
    per_client_.erase(it);
  }
}

int ConnectionGate::open() const {
  std::lock_guard lock(mutex_);
  return total_;
}

}  // namespace vvt::server
