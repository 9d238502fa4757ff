#pragma once
// A bench's real-time I/O target over UDP (api/bench-udp.md): each tick sends the command frame
// and waits, at most reply_timeout, for the target's measurement frame of that tick. A missing
// or late frame is a tick without cam events (the staleness guard takes it from there); an
// invalid one is dropped and counted.

#include <chrono>
#include <cstdint>
#include <string>

#include "driver.hpp"

namespace vvt::agent {

class UdpDriver final : public Driver {
 public:
  UdpDriver(const std::string& host, int port, const sim::OperatingPoint& op,
            std::chrono::microseconds reply_timeout);
  ~UdpDriver() override;
  UdpDriver(const UdpDriver&) = delete;
  UdpDriver& operator=(const UdpDriver&) = delete;

  std::string_view name() const override { return "udp"; }
  void tick(double command_v, std::vector<sim::CamMeasurement>& measurements) override;
  double time_s() const override { return time_s_; }
  sim::OperatingPoint operating_point() const override { return op_; }
  bool restart(std::uint64_t seed) override;
  double measurement_min_deg() const override { return -5.0; }
  double measurement_max_deg() const override { return 35.0; }

  std::int64_t invalid_frames() const { return invalid_; }
  std::int64_t missed_frames() const { return missed_; }

 private:
  void send(const std::vector<std::uint8_t>& frame);
  // Waits for the measurement frame of `tick`; false on timeout.
  bool await(std::uint64_t tick, std::chrono::microseconds timeout,
             std::vector<sim::CamMeasurement>* measurements);

  int fd_ = -1;
  sim::OperatingPoint op_;
  std::chrono::microseconds reply_timeout_;
  std::uint32_t seq_ = 0;
  std::uint64_t tick_ = 0;
  double time_s_ = 0.0;
  std::int64_t invalid_ = 0, missed_ = 0;
};

}  // namespace vvt::agent
