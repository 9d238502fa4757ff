#include "udp_driver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "vvt/api/bench_udp.hpp"

namespace vvt::agent {

namespace udp = api::udp;
using Clock = std::chrono::steady_clock;

UdpDriver::UdpDriver(const std::string& host, int port, const sim::OperatingPoint& op,
                     std::chrono::microseconds reply_timeout)
    : op_(op), reply_timeout_(reply_timeout) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("udp driver: socket: ") + std::strerror(errno));
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &to.sin_addr) != 1) {
    ::close(fd_);
    throw std::runtime_error("udp driver: '" + host + "' is not an IPv4 address");
  }
  // A connected UDP socket: only the target's datagrams arrive, send() needs no address.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("udp driver: connect: " + why);
  }
}

UdpDriver::~UdpDriver() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpDriver::send(const std::vector<std::uint8_t>& frame) {
  // A failed send (target not up yet) is a tick without reply, not an error of the loop.
  (void)::send(fd_, frame.data(), frame.size(), MSG_DONTWAIT);
}

bool UdpDriver::await(std::uint64_t tick, std::chrono::microseconds timeout,
                      std::vector<sim::CamMeasurement>* measurements) {
  const auto deadline = Clock::now() + timeout;
  std::array<std::uint8_t, 512> buffer{};
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - Clock::now() + std::chrono::microseconds(999));
    pollfd p{fd_, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (n <= 0) continue;
    std::string why;
    const auto frame = udp::decode_measurement(
        std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), why);
    if (!frame) {
      ++invalid_;
      continue;
    }
    if (frame->tick != tick) continue;  // a late answer to an earlier tick
    time_s_ = frame->time_s;
    if (measurements) {
      for (const auto& [t, phase] : frame->events) measurements->push_back({t, phase});
    }
    return true;
  }
}

void UdpDriver::tick(double command_v, std::vector<sim::CamMeasurement>& measurements) {
  send(udp::encode(udp::CommandFrame{seq_++, tick_, command_v}));
  if (!await(tick_, reply_timeout_, &measurements)) ++missed_;
  ++tick_;
}

bool UdpDriver::restart(std::uint64_t seed) {
  send(udp::encode(udp::RestartFrame{seq_++, seed, op_.rpm, op_.oil_psi, op_.oil_temp_c}));
  // The target answers with tick 0 of its new run.
  if (!await(0, std::chrono::milliseconds(500), nullptr)) return false;
  tick_ = 0;
  return true;
}

}  // namespace vvt::agent
