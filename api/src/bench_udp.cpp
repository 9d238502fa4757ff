#include "vvt/api/bench_udp.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace vvt::api::udp {

namespace {

constexpr std::uint16_t kCommandType = 1;
constexpr std::uint16_t kMeasurementType = 2;
constexpr std::uint16_t kRestartType = 3;

class Writer {
 public:
  template <class T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
    out.insert(out.end(), raw, raw + sizeof(T));
  }
  std::vector<std::uint8_t> finish() {
    put(crc32(out));
    return std::move(out);
  }
  std::vector<std::uint8_t> out;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : bytes(b) {}
  template <class T>
  T get() {
    T value{};
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, bytes.data() + pos, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
    std::memcpy(&value, raw, sizeof(T));
    pos += sizeof(T);
    return value;
  }
  std::span<const std::uint8_t> bytes;
  std::size_t pos = 0;
};

// Size, CRC, magic, version and type: the common checks of every frame.
bool check_header(std::span<const std::uint8_t> bytes, std::size_t min_size, std::uint32_t magic,
                  std::uint16_t type, std::string& why, Reader& r) {
  if (bytes.size() < min_size) {
    why = "frame of " + std::to_string(bytes.size()) + " bytes is too short";
    return false;
  }
  Reader tail(bytes.subspan(bytes.size() - 4));
  if (tail.get<std::uint32_t>() != crc32(bytes.first(bytes.size() - 4))) {
    why = "CRC mismatch";
    return false;
  }
  if (r.get<std::uint32_t>() != magic) {
    why = "wrong magic";
    return false;
  }
  if (const auto v = r.get<std::uint16_t>(); v != kVersion) {
    why = "unsupported version " + std::to_string(v);
    return false;
  }
  if (r.get<std::uint16_t>() != type) {
    why = "wrong frame type";
    return false;
  }
  return true;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::vector<std::uint8_t> encode(const CommandFrame& f) {
  Writer w;
  w.put(kCommandMagic);
  w.put(kVersion);
  w.put(kCommandType);
  w.put(f.seq);
  w.put(f.tick);
  w.put(f.volts);
  return w.finish();
}

std::vector<std::uint8_t> encode(const MeasurementFrame& f) {
  Writer w;
  w.put(kMeasurementMagic);
  w.put(kVersion);
  w.put(kMeasurementType);
  w.put(f.seq);
  w.put(f.tick);
  w.put(f.status);
  w.put(static_cast<std::uint16_t>(f.events.size()));
  w.put(f.time_s);
  for (const auto& [t, phase] : f.events) {
    w.put(t);
    w.put(phase);
  }
  return w.finish();
}

std::vector<std::uint8_t> encode(const RestartFrame& f) {
  Writer w;
  w.put(kRestartMagic);
  w.put(kVersion);
  w.put(kRestartType);
  w.put(f.seq);
  w.put(f.seed);
  w.put(f.rpm);
  w.put(f.oil_psi);
  w.put(f.oil_temp_c);
  return w.finish();
}

std::optional<CommandFrame> decode_command(std::span<const std::uint8_t> bytes, std::string& why) {
  Reader r(bytes);
  if (!check_header(bytes, 32, kCommandMagic, kCommandType, why, r)) return std::nullopt;
  if (bytes.size() != 32) {
    why = "a command frame has 32 bytes";
    return std::nullopt;
  }
  CommandFrame f;
  f.seq = r.get<std::uint32_t>();
  f.tick = r.get<std::uint64_t>();
  f.volts = r.get<double>();
  return f;
}

std::optional<MeasurementFrame> decode_measurement(std::span<const std::uint8_t> bytes,
                                                   std::string& why) {
  Reader r(bytes);
  if (!check_header(bytes, 36, kMeasurementMagic, kMeasurementType, why, r)) return std::nullopt;
  MeasurementFrame f;
  f.seq = r.get<std::uint32_t>();
  f.tick = r.get<std::uint64_t>();
  f.status = r.get<std::uint16_t>();
  const auto count = r.get<std::uint16_t>();
  if (count > kMaxEvents || bytes.size() != 36 + 16u * count) {
    why = "event count " + std::to_string(count) + " does not match the frame size";
    return std::nullopt;
  }
  f.time_s = r.get<double>();
  for (std::uint16_t i = 0; i < count; ++i) {
    const double t = r.get<double>();
    const double phase = r.get<double>();
    f.events.emplace_back(t, phase);
  }
  return f;
}

std::optional<RestartFrame> decode_restart(std::span<const std::uint8_t> bytes, std::string& why) {
  Reader r(bytes);
  if (!check_header(bytes, 48, kRestartMagic, kRestartType, why, r)) return std::nullopt;
  if (bytes.size() != 48) {
    why = "a restart frame has 48 bytes";
    return std::nullopt;
  }
  RestartFrame f;
  f.seq = r.get<std::uint32_t>();
  f.seed = r.get<std::uint64_t>();
  f.rpm = r.get<double>();
  f.oil_psi = r.get<double>();
  f.oil_temp_c = r.get<double>();
  return f;
}

}  // namespace vvt::api::udp
