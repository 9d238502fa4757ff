#pragma once
// The connected bench agents: one session per bench (a newer connection replaces the older), their
// live status as the agents report it, and delivery of server commands to them. Thread-safe;
// holds no socket itself (sessions register a handle) and runs no SQL.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "vvt/api/agent_protocol.hpp"

namespace vvt::server {

class AgentConnection {
 public:
  virtual ~AgentConnection() = default;
  // Queues a message for the agent (thread-safe; returns at once).
  virtual void deliver(const api::agent::ServerMessage& message) = 0;
  // Sends an error message, then closes with the code (thread-safe).
  virtual void close_with(api::agent::CloseCode code, const std::string& reason) = 0;
};

class AgentHub {
 public:
  // Makes `connection` the bench's session; returns the one it replaces (to be closed).
  std::shared_ptr<AgentConnection> attach(std::int64_t bench_id,
                                          std::shared_ptr<AgentConnection> connection,
                                          const api::agent::Hello& hello);
  // Forgets the bench's session if it is still `connection`.
  void detach(std::int64_t bench_id, const AgentConnection* connection);
  // False if the bench has no session.
  bool send(std::int64_t bench_id, const api::agent::ServerMessage& message);

  void update_status(std::int64_t bench_id, const api::agent::Status& status);
  void record_fault(std::int64_t bench_id, const api::agent::Fault& fault);
  bool connected(std::int64_t bench_id) const;
  std::optional<sim::OperatingPoint> operating_point(std::int64_t bench_id) const;
  // {"connected", "connected_at", "connects", "driver", "status": <status> | null,
  //  "last_fault": {...} | null}
  nlohmann::json live(std::int64_t bench_id) const;
  std::size_t connected_count() const;
  // Forgets every session (server shutdown: the sessions must not outlive their I/O context).
  void clear();

 private:
  struct Entry {
    std::shared_ptr<AgentConnection> connection;
    std::string connected_at;
    std::string driver;
    std::int64_t connects = 0;
    sim::OperatingPoint operating_point;
    std::optional<nlohmann::json> status;
    std::optional<nlohmann::json> last_fault;
  };
  mutable std::mutex mutex_;
  std::map<std::int64_t, Entry> benches_;
};

}  // namespace vvt::server
