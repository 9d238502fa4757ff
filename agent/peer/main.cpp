// vvt-bench-peer: the simulated phaser as a bench's real-time I/O target over UDP
// (api/bench-udp.md), for testing the agent's udp driver end to end on one machine.
//   vvt-bench-peer [--port 0] [--rpm 1500] [--oil-psi 60] [--oil-temp 90] [--seed 1]
// Prints "vvt-bench-peer listening on 127.0.0.1:PORT" and serves until killed. Each command frame
// advances the phaser one 5 ms tick and is answered with the cam events of that tick.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

#include "vvt/api/bench_udp.hpp"
#include "vvt/sim/phaser_model.hpp"

namespace udp = vvt::api::udp;

int main(int argc, char** argv) {
  std::map<std::string, double> o = {
      {"port", 0}, {"rpm", 1500}, {"oil-psi", 60}, {"oil-temp", 90}, {"seed", 1}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || !o.count(a.substr(2)) || i + 1 >= argc) {
      std::cerr << "usage: vvt-bench-peer [--port 0] [--rpm R] [--oil-psi P] [--oil-temp T] "
                   "[--seed S]\n";
      return 2;
    }
    o[a.substr(2)] = std::strtod(argv[++i], nullptr);
  }
  vvt::sim::OperatingPoint op{o["rpm"], o["oil-psi"], o["oil-temp"]};
  constexpr double kPeriod = 0.005;
  try {
    vvt::sim::PhaserModel phaser({}, op, static_cast<std::uint64_t>(o["seed"]));
    const long substeps = phaser.steps_for(kPeriod);
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(o["port"]));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      std::cerr << "vvt-bench-peer: cannot bind\n";
      return 1;
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    std::cout << "vvt-bench-peer listening on 127.0.0.1:" << ntohs(addr.sin_port) << std::endl;
    std::array<std::uint8_t, 512> buffer{};
    std::uint32_t seq = 0;
    std::uint64_t tick = 0;
    long invalid = 0;
    while (true) {
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd, buffer.data(), buffer.size(), 0,
                                   reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n <= 0) continue;
      const std::span<const std::uint8_t> bytes(buffer.data(), static_cast<std::size_t>(n));
      std::string why;
      udp::MeasurementFrame reply;
      if (auto restart = udp::decode_restart(bytes, why)) {
        op = {restart->rpm, restart->oil_psi, restart->oil_temp_c};
        phaser = vvt::sim::PhaserModel({}, op, restart->seed);
        tick = 0;
        reply.tick = 0;
      } else if (auto command = udp::decode_command(bytes, why)) {
        if (command->tick != tick) reply.status |= udp::MeasurementFrame::command_late;
        tick = command->tick;
        phaser.set_command(command->volts);
        for (long i = 0; i < substeps; ++i) {
          if (auto m = phaser.step()) {
            if (reply.events.size() < udp::kMaxEvents)
              reply.events.emplace_back(m->time_s, m->phase_deg);
          }
        }
        reply.tick = tick++;
      } else {
        if (++invalid % 100 == 1) std::cerr << "vvt-bench-peer: dropped a frame: " << why << "\n";
        continue;
      }
      reply.seq = seq++;
      reply.time_s = phaser.time_s();
      const auto out = udp::encode(reply);
      ::sendto(fd, out.data(), out.size(), 0, reinterpret_cast<sockaddr*>(&from), from_len);
    }
  } catch (const std::exception& e) {
    std::cerr << "vvt-bench-peer: " << e.what() << "\n";
    return 1;
  }
}
