// LMS 2xx messages: request encoders for the commands the driver uses and typed decoders for
// the replies (A0, B0, B1, BA, BB, F4, F7, 90, 91, 92). Pure: bytes in, structs out.
// Layouts: shared/reference/lms2xx-protocol.md, summarised in docs/protocols.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/lms/lms_frame.hpp"

namespace yawscan::drivers::lms {

// Command codes (requests); a reply's code is the request's + 80h.
enum Command : std::uint8_t {
  kReset = 0x10,
  kOperatingMode = 0x20,
  kScanRequest = 0x30,
  kStatus = 0x31,
  kErrors = 0x32,
  kType = 0x3A,
  kVariant = 0x3B,
  kReadConfig = 0x74,
  kWriteConfig = 0x77,
};
enum Reply : std::uint8_t {
  kPowerOn = 0x90,
  kResetConfirm = 0x91,
  kNotAcknowledged = 0x92,
  kModeReply = 0xA0,
  kScanData = 0xB0,
  kStatusReply = 0xB1,
  kErrorsReply = 0xB2,
  kTypeReply = 0xBA,
  kVariantReply = 0xBB,
  kConfigReply = 0xF4,
  kWriteConfigReply = 0xF7,
};

// Operating modes (20h data byte).
enum class OperatingMode : std::uint8_t {
  kInstallation = 0x00,
  kDiagnostic = 0x10,
  kContinuous = 0x24,  // continuous output of all values (B0 stream)
  kOnRequest = 0x25,   // values on request; the power-on default
  kContinuousPartial = 0x2A,
};

enum class Baud : std::uint32_t { k9600 = 9600, k19200 = 19200, k38400 = 38400, k500000 = 500000 };
std::uint8_t baud_code(Baud baud);                              // 20h data byte: 42h, 41h, 40h, 48h
std::optional<Baud> baud_from_status_code(std::uint16_t code);  // B1 code 8000h | (1 MHz/baud - 1)
std::uint16_t status_code_for(Baud baud);

enum class Units : std::uint8_t { kCm = 0, kMm = 1, kDecimetre = 2 };
double unit_metres(Units units);

// Scanning variant: field of view and angular resolution.
struct Variant {
  std::uint16_t angle_deg = 180;        // 100 or 180
  std::uint16_t resolution_cdeg = 100;  // 1/100 degree: 100, 50, 25
  bool operator==(const Variant&) const = default;
  std::size_t values() const { return angle_deg * 100u / resolution_cdeg + 1; }
  double start_deg() const { return angle_deg == 100 ? 40.0 : 0.0; }
  bool valid() const;
};

// ---- requests (bytes ready for the wire) ----
using Bytes = std::vector<std::uint8_t>;
Bytes encode_request(std::uint8_t command, std::span<const std::uint8_t> data = {});
Bytes request_reset();
Bytes request_operating_mode(OperatingMode mode);
Bytes request_installation_mode(const std::string& password = "SICK_LMS");
Bytes request_baud(Baud baud);
Bytes request_scan();              // 30 01: one complete scan
Bytes request_status();            // 31
Bytes request_errors();            // 32
Bytes request_type();              // 3A
Bytes request_variant(Variant v);  // 3B angle res

// ---- the status byte that ends every reply ----
struct StatusByte {
  std::uint8_t raw = 0;
  int level() const { return raw & 0x07; }          // 0 ok, 1 info, 2 warning, 3 error, 4 fatal
  int family() const { return (raw >> 3) & 0x03; }  // 2: LMS xx6
  bool restart() const { return (raw & 0x20) != 0; }
  bool implausible() const { return (raw & 0x40) != 0; }
  bool pollution() const { return (raw & 0x80) != 0; }
  bool error() const { return level() >= 3; }
};

// ---- measured values ----
// The layout of each value word is chosen by the measuring mode (config byte 5).
enum class MeasuringMode : std::uint8_t {
  k8mFieldsDazzle = 0x00,
  k8mReflectivity8 = 0x01,
  k8mFieldsABC = 0x02,
  k16mReflectivity4 = 0x03,
  k16mFieldsAB = 0x04,
  k32mReflector = 0x05,
  k32mFieldA = 0x06,
  k32mImmediate = 0x0F,
  kReflectivityOnly = 0x3F,
};
bool known_measuring_mode(std::uint8_t mode);
int distance_bits(MeasuringMode mode);  // 13, 14, 15 or 16

enum class Invalid : std::uint8_t {
  kNone = 0,
  kNoReturn,      // max: no stop signal
  kDazzled,       // max-1, or the dazzle bit in mode 00
  kOverflow,      // max-2: operation overflow
  kLowSignal,     // max-4: signal-to-noise too small
  kChannelError,  // max-5
  kBeyondMax,     // max-8: measured value > maximum
  kReserved,      // other codes in the top 8
};

// Per-value flag bits, as far as the mode defines them.
enum ValueFlag : std::uint8_t {
  kFieldA = 1 << 0,
  kFieldB = 1 << 1,
  kFieldC = 1 << 2,
  kDazzle = 1 << 3,
};

struct Value {
  std::uint16_t distance = 0;  // in the telegram's units; meaningful only when valid()
  Invalid invalid = Invalid::kNone;
  std::uint8_t flags = 0;         // ValueFlag bits
  std::uint8_t reflectivity = 0;  // 0..7, 0..3 or 0..1 where the mode has it; raw value in 3Fh
  bool valid() const { return invalid == Invalid::kNone; }
};
Value decode_value(std::uint16_t word, MeasuringMode mode);
std::uint16_t encode_value(const Value& v, MeasuringMode mode);  // the simulator's side

inline constexpr std::size_t kMaxValues = 401;

struct CountWord {
  std::uint16_t values = 0;        // bits 0-9
  bool partial = false;            // bit 13
  std::uint8_t partial_index = 0;  // bits 11-12: start offset k x 0.25 deg
  std::optional<Units> units;      // bits 14-15; nullopt for the invalid code 11
};
CountWord decode_count(std::uint16_t word);
std::uint16_t encode_count(const CountWord& c);

// B0: one scan (or partial scan). Fixed capacity: decoding allocates nothing.
struct Scan {
  CountWord count;
  std::array<std::uint16_t, kMaxValues> raw{};  // value words as received
  std::uint8_t extra_bytes = 0;  // real-time index bytes before the status, if configured
  StatusByte status;
};
core::Expected<void> decode_scan(const Frame& frame, Scan& out);

// A0: reply to an operating-mode or baud change.
enum class ModeResult : std::uint8_t { kOk = 0, kBadPassword = 1, kFault = 2 };
struct ModeReply {
  ModeResult result = ModeResult::kOk;
  StatusByte status;
};
core::Expected<ModeReply> decode_mode_reply(const Frame& frame);

// F4 / 77h: the 34-byte configuration block; named fields are the ones the driver uses.
struct ConfigBlock {
  std::array<std::uint8_t, 34> bytes{};
  std::uint8_t availability() const { return bytes[4]; }
  std::uint8_t measuring_mode() const { return bytes[5]; }
  std::uint8_t units() const { return bytes[6]; }
  void set_measuring_mode(MeasuringMode m) { bytes[5] = static_cast<std::uint8_t>(m); }
  void set_units(Units u) { bytes[6] = static_cast<std::uint8_t>(u); }
  bool operator==(const ConfigBlock&) const = default;
};
core::Expected<ConfigBlock> decode_config_reply(const Frame& frame);  // F4
Bytes request_read_config();                                          // 74
Bytes request_write_config(const ConfigBlock& block);                 // 77
struct WriteConfigReply {
  bool accepted = false;
  ConfigBlock stored;
  StatusByte status;
};
core::Expected<WriteConfigReply> decode_write_config_reply(const Frame& frame);  // F7

// B1: the status block (152 data bytes); the fields hosts rely on.
inline constexpr std::size_t kStatusBlockSize = 152;
struct StatusBlock {
  std::string software_version;     // payload 1-7
  std::uint8_t operating_mode = 0;  // payload 8
  std::uint8_t device_status = 0;   // payload 9: 0 ok
  std::uint8_t measuring_mode = 0;  // payload 102
  Variant variant;                  // payload 107-110
  std::uint16_t baud_code = 0;      // payload 116-117
  std::optional<Baud> baud;
  bool permanent_baud = false;    // payload 119
  std::uint8_t address = 0;       // payload 120
  std::optional<Units> units;     // payload 122
  std::string boot_prom_version;  // payload 124-130
  StatusByte status;
};
core::Expected<StatusBlock> decode_status_reply(const Frame& frame);
// The simulator's side: a 152-byte block consistent with the given state.
std::array<std::uint8_t, kStatusBlockSize> encode_status_block(const StatusBlock& s);

// BA: device type text ("LMS291;S05 ...").
struct TypeReply {
  std::string text;
  StatusByte status;
};
core::Expected<TypeReply> decode_type_reply(const Frame& frame);

// BB: variant reply.
struct VariantReply {
  bool accepted = false;
  Variant variant;  // the variant now in force
  StatusByte status;
};
core::Expected<VariantReply> decode_variant_reply(const Frame& frame);

// 90h power-on text, 91h reset confirmation, 92h not acknowledged.
struct TextReply {
  std::string text;
  StatusByte status;
};
core::Expected<TextReply> decode_power_on(const Frame& frame);
bool is_reset_confirm(const Frame& frame);
bool is_not_acknowledged(const Frame& frame);

// Reply encoder for the simulated device: 02 80 LEN cmd data status crc.
Bytes encode_reply(std::uint8_t reply, std::span<const std::uint8_t> data, std::uint8_t status);

}  // namespace yawscan::drivers::lms
