// Fuzz target: the bench UDP frame decoders (api/bench_udp.hpp). For any datagram each decoder
// returns a frame or nullopt with a reason, never reads past the bytes it got, and a frame it
// accepts encodes back to exactly the bytes it came from (every byte is a field or the CRC).
// The same bytes also serve as field values: encode -> decode gives the fields back bit for bit.
#include <cstring>
#include <span>
#include <string>

#include "fuzz_check.hpp"
#include "vvt/api/bench_udp.hpp"

namespace udp = vvt::api::udp;

namespace {

template <class Frame, class Decode>
void accepted_frames_are_canonical(std::span<const std::uint8_t> bytes, Decode decode) {
  std::string why;
  const std::optional<Frame> f = decode(bytes, why);
  if (!f) {
    VVT_FUZZ_CHECK(!why.empty());
    return;
  }
  const auto back = udp::encode(*f);
  VVT_FUZZ_CHECK(back.size() == bytes.size());
  VVT_FUZZ_CHECK(std::memcmp(back.data(), bytes.data(), bytes.size()) == 0);
}

// Little field reader over the fuzz bytes (zeros past the end).
struct Fields {
  std::span<const std::uint8_t> bytes;
  std::size_t at = 0;
  template <class T>
  T next() {
    T v{};
    const std::size_t n = std::min(sizeof(T), bytes.size() - std::min(at, bytes.size()));
    if (n > 0) std::memcpy(&v, bytes.data() + at, n);
    at += sizeof(T);
    return v;
  }
};

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void fields_round_trip(std::span<const std::uint8_t> bytes) {
  Fields in{bytes};
  std::string why;
  udp::CommandFrame c{in.next<std::uint32_t>(), in.next<std::uint64_t>(), in.next<double>()};
  const auto c2 = udp::decode_command(udp::encode(c), why);
  VVT_FUZZ_CHECK(c2 && c2->seq == c.seq && c2->tick == c.tick && same_bits(c2->volts, c.volts));

  udp::MeasurementFrame m;
  m.seq = in.next<std::uint32_t>();
  m.tick = in.next<std::uint64_t>();
  m.status = in.next<std::uint16_t>();
  m.time_s = in.next<double>();
  const std::size_t events = in.next<std::uint8_t>() % (udp::kMaxEvents + 1);
  for (std::size_t i = 0; i < events; ++i)
    m.events.emplace_back(in.next<double>(), in.next<double>());
  const auto m2 = udp::decode_measurement(udp::encode(m), why);
  VVT_FUZZ_CHECK(m2 && m2->seq == m.seq && m2->tick == m.tick && m2->status == m.status);
  VVT_FUZZ_CHECK(same_bits(m2->time_s, m.time_s) && m2->events.size() == m.events.size());
  for (std::size_t i = 0; i < events; ++i) {
    VVT_FUZZ_CHECK(same_bits(m2->events[i].first, m.events[i].first));
    VVT_FUZZ_CHECK(same_bits(m2->events[i].second, m.events[i].second));
  }

  udp::RestartFrame r{in.next<std::uint32_t>(), in.next<std::uint64_t>(), in.next<double>(),
                      in.next<double>(), in.next<double>()};
  const auto r2 = udp::decode_restart(udp::encode(r), why);
  VVT_FUZZ_CHECK(r2 && r2->seq == r.seq && r2->seed == r.seed && same_bits(r2->rpm, r.rpm) &&
                 same_bits(r2->oil_psi, r.oil_psi) && same_bits(r2->oil_temp_c, r.oil_temp_c));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A copy of exactly `size` bytes: ASan then catches any read past the datagram.
  const std::vector<std::uint8_t> copy(data, data + size);
  const std::span<const std::uint8_t> bytes(copy.data(), copy.size());
  accepted_frames_are_canonical<udp::CommandFrame>(bytes, udp::decode_command);
  accepted_frames_are_canonical<udp::MeasurementFrame>(bytes, udp::decode_measurement);
  accepted_frames_are_canonical<udp::RestartFrame>(bytes, udp::decode_restart);
  fields_round_trip(bytes);
  return 0;
}
