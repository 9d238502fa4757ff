#include "agent_hub.hpp"

#include "clock.hpp"

namespace vvt::server {

using nlohmann::json;
namespace aa = api::agent;

std::shared_ptr<AgentConnection> AgentHub::attach(std::int64_t bench_id,
                                                  std::shared_ptr<AgentConnection> connection,
                                                  const aa::Hello& hello) {
  std::lock_guard lock(mutex_);
  Entry& e = benches_[bench_id];
  auto previous = std::move(e.connection);
  e.connection = std::move(connection);
  e.connected_at = now_iso8601();
  e.driver = hello.driver;
  e.operating_point = hello.operating_point;
  ++e.connects;
  return previous;
}

void AgentHub::detach(std::int64_t bench_id, const AgentConnection* connection) {
  std::lock_guard lock(mutex_);
  const auto it = benches_.find(bench_id);
  if (it != benches_.end() && it->second.connection.get() == connection) {
    it->second.connection.reset();
  }
}

bool AgentHub::send(std::int64_t bench_id, const aa::ServerMessage& message) {
  std::shared_ptr<AgentConnection> c;
  {
    std::lock_guard lock(mutex_);
    const auto it = benches_.find(bench_id);
    if (it == benches_.end() || !it->second.connection) return false;
    c = it->second.connection;
  }
  c->deliver(message);
  return true;
}

void AgentHub::update_status(std::int64_t bench_id, const aa::Status& status) {
  json j = json::parse(aa::encode(aa::AgentMessage{status}));
  j.erase("type");
  std::lock_guard lock(mutex_);
  Entry& e = benches_[bench_id];
  e.operating_point = status.operating_point;
  e.status = std::move(j);
}

void AgentHub::record_fault(std::int64_t bench_id, const aa::Fault& fault) {
  json j = json::parse(aa::encode(aa::AgentMessage{fault}));
  j.erase("type");
  j["received_at"] = now_iso8601();
  std::lock_guard lock(mutex_);
  benches_[bench_id].last_fault = std::move(j);
}

bool AgentHub::connected(std::int64_t bench_id) const {
  std::lock_guard lock(mutex_);
  const auto it = benches_.find(bench_id);
  return it != benches_.end() && it->second.connection != nullptr;
}

std::optional<sim::OperatingPoint> AgentHub::operating_point(std::int64_t bench_id) const {
  std::lock_guard lock(mutex_);
  const auto it = benches_.find(bench_id);
  if (it == benches_.end()) return std::nullopt;
  return it->second.operating_point;
}

json AgentHub::live(std::int64_t bench_id) const {
  std::lock_guard lock(mutex_);
  const auto it = benches_.find(bench_id);
  if (it == benches_.end()) {
    return {{"connected", false}, {"connects", 0}, {"status", nullptr}, {"last_fault", nullptr}};
  }
  const Entry& e = it->second;
  return {{"connected", e.connection != nullptr},
          {"connected_at", e.connected_at},
          {"connects", e.connects},
          {"driver", e.driver},
          {"status", e.status ? *e.status : json(nullptr)},
          {"last_fault", e.last_fault ? *e.last_fault : json(nullptr)}};
}

std::size_t AgentHub::connected_count() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, e] : benches_) n += e.connection != nullptr;
  return n;
}

}  // namespace vvt::server

namespace vvt::server {

void AgentHub::clear() {
  std::map<std::int64_t, Entry> gone;
  {
    std::lock_guard lock(mutex_);
    gone.swap(benches_);
  }
}

}  // namespace vvt::server
