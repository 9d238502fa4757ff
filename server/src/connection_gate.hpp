#pragma once
// Counts open connections, in all and per client address, so that the listener can refuse a
// connection past either cap (503 with Retry-After) instead of running out of file descriptors.
// Thread-safe; a Ticket gives its place back when the connection ends (an upgraded WebSocket's
// session holds it for the socket's whole life).

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace vvt::server {

class ConnectionGate : public std::enable_shared_from_this<ConnectionGate> {
 public:
  ConnectionGate(int max_total, int max_per_client)
      : max_total_(max_total), max_per_client_(max_per_client) {}

  class Ticket {
   public:
    Ticket(std::shared_ptr<ConnectionGate> gate, std::string client)
        : gate_(std::move(gate)), client_(std::move(client)) {}
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    ~Ticket() { gate_->leave(client_); }
    const std::string& client() const { return client_; }  // the peer's address

   private:
    std::shared_ptr<ConnectionGate> gate_;
    std::string client_;
  };

  // A ticket if both caps allow one more connection from `client`, else null.
  std::unique_ptr<Ticket> enter(const std::string& client);

  int open() const;

 private:
  void leave(const std::string& client);

  const int max_total_, max_per_client_;
  mutable std::mutex mutex_;
  int total_ = 0;
  std::map<std::string, int> per_client_;
};

}  // namespace vvt::server
