#pragma once
// The datagram protocol between vvt-agent's udp driver and a bench's real-time I/O target
// (api/bench-udp.md). Little-endian, versioned, each frame ending in a CRC-32 (IEEE 802.3) of the
// bytes before it. Decoding checks the size, magic, version, type and CRC and refuses the frame
// (nullopt with a reason) otherwise.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vvt::api::udp {

inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::uint32_t kCommandMagic = 0x43545656;      // "VVTC"
inline constexpr std::uint32_t kMeasurementMagic = 0x4d545656;  // "VVTM"
inline constexpr std::uint32_t kRestartMagic = 0x52545656;      // "VVTR"
inline constexpr std::size_t kMaxEvents = 16;                   // cam events per frame

// Agent -> target: hold `volts` for control tick `tick`.
struct CommandFrame {
  std::uint32_t seq = 0;
  std::uint64_t tick = 0;
  double volts = 0.0;
};

// Target -> agent: the cam events measured during tick `tick` (times on the target's clock, s).
struct MeasurementFrame {
  enum Status : std::uint16_t {
    ok = 0,
    sensor_fault = 1 << 0,     // the target's own sensor diagnosis
    command_late = 1 << 1,     // the command for this tick arrived after the tick began
    command_missing = 1 << 2,  // no command for this tick: the target held the last one
  };
  std::uint32_t seq = 0;
  std::uint64_t tick = 0;
  std::uint16_t status = ok;
  double time_s = 0.0;                            // the target's clock at the end of the tick
  std::vector<std::pair<double, double>> events;  // (event time s, phase deg)
};

// Agent -> simulated target: start again from rest with this seed and operating point (the
// reproducible start of a seeded experiment). Real targets ignore it.
struct RestartFrame {
  std::uint32_t seq = 0;
  std::uint64_t seed = 1;
  double rpm = 1500.0, oil_psi = 60.0, oil_temp_c = 90.0;
};

std::uint32_t crc32(std::span<const std::uint8_t> bytes);

std::vector<std::uint8_t> encode(const CommandFrame& f);
std::vector<std::uint8_t> encode(const MeasurementFrame& f);
std::vector<std::uint8_t> encode(const RestartFrame& f);

// Each returns nullopt and sets `why` for a frame that is not valid.
std::optional<CommandFrame> decode_command(std::span<const std::uint8_t> bytes, std::string& why);
std::optional<MeasurementFrame> decode_measurement(std::span<const std::uint8_t> bytes,
                                                   std::string& why);
std::optional<RestartFrame> decode_restart(std::span<const std::uint8_t> bytes, std::string& why);

}  // namespace vvt::api::udp
