// LMS 2xx request encoders and reply decoders (see header).
#include "yawscan/drivers/lms/lms_messages.hpp"

#include <algorithm>

namespace yawscan::drivers::lms {

using core::ErrorCode;

namespace {

std::uint16_t le16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

tl::unexpected<core::Error> bad(const char* what, std::size_t got) {
  return core::make_error(ErrorCode::kParse,
                          std::string(what) + " (" + std::to_string(got) + " data bytes)");
}

core::Expected<void> expect_reply(const Frame& f, std::uint8_t code, const char* name) {
  if (f.command != code) {
    char msg[80];
    std::snprintf(msg, sizeof msg, "expected a %s reply (%02Xh), got %02Xh", name, code, f.command);
    return core::make_error(ErrorCode::kParse, msg);
  }
  if (f.body.empty())
    return core::make_error(ErrorCode::kParse, std::string(name) + " reply without status byte");
  return {};
}

std::string ascii(std::span<const std::uint8_t> b) {
  std::string s(b.begin(), b.end());
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::uint8_t baud_code(Baud baud) {
  switch (baud) {
    case Baud::k9600:
      return 0x42;
    case Baud::k19200:
      return 0x41;
    case Baud::k38400:
      return 0x40;
    case Baud::k500000:
      return 0x48;
  }
  return 0x42;
}

std::uint16_t status_code_for(Baud baud) {
  return static_cast<std::uint16_t>(0x8000U | (1'000'000U / static_cast<std::uint32_t>(baud) - 1U));
}

std::optional<Baud> baud_from_status_code(std::uint16_t code) {
  for (Baud b : {Baud::k9600, Baud::k19200, Baud::k38400, Baud::k500000}) {
    if (status_code_for(b) == code) return b;
  }
  return std::nullopt;
}

double unit_metres(Units units) {
  switch (units) {
    case Units::kCm:
      return 0.01;
    case Units::kMm:
      return 0.001;
    case Units::kDecimetre:
      return 0.1;
  }
  return 0.01;
}

bool Variant::valid() const {
  if (angle_deg == 180) return resolution_cdeg == 100 || resolution_cdeg == 50;
  if (angle_deg == 100)
    return resolution_cdeg == 100 || resolution_cdeg == 50 || resolution_cdeg == 25;
  return false;
}

Bytes encode_request(std::uint8_t command, std::span<const std::uint8_t> data) {
  Bytes out(data.size() + kOverhead + 1);
  out.resize(encode_frame(kHostAddress, command, data, nullptr, out));
  return out;
}

Bytes request_reset() { return encode_request(kReset); }

Bytes request_operating_mode(OperatingMode mode) {
  const std::uint8_t d[] = {static_cast<std::uint8_t>(mode)};
  return encode_request(kOperatingMode, d);
}

Bytes request_installation_mode(const std::string& password) {
  std::array<std::uint8_t, 9> d{};
  d[0] = static_cast<std::uint8_t>(OperatingMode::kInstallation);
  for (std::size_t i = 0; i < 8; ++i)
    d[i + 1] = i < password.size() ? static_cast<std::uint8_t>(password[i]) : ' ';
  return encode_request(kOperatingMode, d);
}

Bytes request_baud(Baud baud) {
  const std::uint8_t d[] = {baud_code(baud)};
  return encode_request(kOperatingMode, d);
}

Bytes request_scan() {
  const std::uint8_t d[] = {0x01};
  return encode_request(kScanRequest, d);
}
Bytes request_status() { return encode_request(kStatus); }
Bytes request_errors() { return encode_request(kErrors); }
Bytes request_type() { return encode_request(kType); }
Bytes request_read_config() { return encode_request(kReadConfig); }

Bytes request_variant(Variant v) {
  std::uint8_t d[4];
  put16(d, v.angle_deg);
  put16(d + 2, v.resolution_cdeg);
  return encode_request(kVariant, d);
}

Bytes request_write_config(const ConfigBlock& block) {
  return encode_request(kWriteConfig, block.bytes);
}

Bytes encode_reply(std::uint8_t reply, std::span<const std::uint8_t> data, std::uint8_t status) {
  Bytes out(data.size() + kOverhead + 2);
  out.resize(encode_frame(kReplyAddress, reply, data, &status, out));
  return out;
}

// ---- values ----

bool known_measuring_mode(std::uint8_t m) { return m <= 0x06 || m == 0x0F || m == 0x3F; }

int distance_bits(MeasuringMode mode) {
  switch (mode) {
    case MeasuringMode::k8mFieldsDazzle:
    case MeasuringMode::k8mReflectivity8:
    case MeasuringMode::k8mFieldsABC:
      return 13;
    case MeasuringMode::k16mReflectivity4:
    case MeasuringMode::k16mFieldsAB:
      return 14;
    case MeasuringMode::k32mReflector:
    case MeasuringMode::k32mFieldA:
      return 15;
    case MeasuringMode::k32mImmediate:
    case MeasuringMode::kReflectivityOnly:
      return 16;
  }
  return 13;
}

namespace {

Invalid reserved_code(std::uint32_t distance, std::uint32_t max) {
  if (distance + 8 < max) return Invalid::kNone;
  switch (max - distance) {
    case 0:
      return Invalid::kNoReturn;
    case 1:
      return Invalid::kDazzled;
    case 2:
      return Invalid::kOverflow;
    case 4:
      return Invalid::kLowSignal;
    case 5:
      return Invalid::kChannelError;
    case 8:
      return Invalid::kBeyondMax;
    default:
      return Invalid::kReserved;
  }
}

}  // namespace

Value decode_value(std::uint16_t word, MeasuringMode mode) {
  Value v;
  if (mode == MeasuringMode::kReflectivityOnly) {
    v.reflectivity = static_cast<std::uint8_t>(std::min<std::uint16_t>(word, 255));
    v.distance = word;
    v.invalid = Invalid::kNone;
    return v;
  }
  const int bits = distance_bits(mode);
  const std::uint32_t max = (1U << bits) - 1U;
  const std::uint32_t distance = word & max;
  const std::uint32_t upper = static_cast<std::uint32_t>(word) >> bits;
  switch (mode) {
    case MeasuringMode::k8mFieldsDazzle:
      v.flags = static_cast<std::uint8_t>((upper & 1 ? kFieldA : 0) | (upper & 2 ? kFieldB : 0) |
                                          (upper & 4 ? kDazzle : 0));
      break;
    case MeasuringMode::k8mReflectivity8:
    case MeasuringMode::k16mReflectivity4:
    case MeasuringMode::k32mReflector:
      v.reflectivity = static_cast<std::uint8_t>(upper);
      break;
    case MeasuringMode::k8mFieldsABC:
      v.flags = static_cast<std::uint8_t>((upper & 1 ? kFieldA : 0) | (upper & 2 ? kFieldB : 0) |
                                          (upper & 4 ? kFieldC : 0));
      break;
    case MeasuringMode::k16mFieldsAB:
      v.flags = static_cast<std::uint8_t>((upper & 1 ? kFieldA : 0) | (upper & 2 ? kFieldB : 0));
      break;
    case MeasuringMode::k32mFieldA:
      v.flags = static_cast<std::uint8_t>(upper & 1 ? kFieldA : 0);
      break;
    case MeasuringMode::k32mImmediate:
    case MeasuringMode::kReflectivityOnly:
      break;
  }
  v.distance = static_cast<std::uint16_t>(distance);
  v.invalid = reserved_code(distance, max);
  if (v.invalid == Invalid::kNone && (v.flags & kDazzle)) v.invalid = Invalid::kDazzled;
  return v;
}

std::uint16_t encode_value(const Value& v, MeasuringMode mode) {
  if (mode == MeasuringMode::kReflectivityOnly) return v.distance;
  const int bits = distance_bits(mode);
  const std::uint32_t max = (1U << bits) - 1U;
  std::uint32_t distance =
      std::min<std::uint32_t>(v.distance, max - 9);  // below the reserved codes
  switch (v.invalid) {
    case Invalid::kNone:
      break;
    case Invalid::kNoReturn:
      distance = max;
      break;
    case Invalid::kDazzled:
      distance = max - 1;
      break;
    case Invalid::kOverflow:
      distance = max - 2;
      break;
    case Invalid::kLowSignal:
      distance = max - 4;
      break;
    case Invalid::kChannelError:
      distance = max - 5;
      break;
    case Invalid::kBeyondMax:
      distance = max - 8;
      break;
    case Invalid::kReserved:
      distance = max - 3;
      break;
  }
  std::uint32_t upper = 0;
  switch (mode) {
    case MeasuringMode::k8mFieldsDazzle:
      upper = (v.flags & kFieldA ? 1U : 0U) | (v.flags & kFieldB ? 2U : 0U) |
              (v.flags & kDazzle ? 4U : 0U);
      break;
    case MeasuringMode::k8mReflectivity8:
      upper = v.reflectivity & 7U;
      break;
    case MeasuringMode::k16mReflectivity4:
      upper = v.reflectivity & 3U;
      break;
    case MeasuringMode::k32mReflector:
      upper = v.reflectivity & 1U;
      break;
    case MeasuringMode::k8mFieldsABC:
      upper = (v.flags & kFieldA ? 1U : 0U) | (v.flags & kFieldB ? 2U : 0U) |
              (v.flags & kFieldC ? 4U : 0U);
      break;
    case MeasuringMode::k16mFieldsAB:
      upper = (v.flags & kFieldA ? 1U : 0U) | (v.flags & kFieldB ? 2U : 0U);
      break;
    case MeasuringMode::k32mFieldA:
      upper = v.flags & kFieldA ? 1U : 0U;
      break;
    case MeasuringMode::k32mImmediate:
    case MeasuringMode::kReflectivityOnly:
      break;
  }
  return static_cast<std::uint16_t>((upper << bits) | distance);
}

CountWord decode_count(std::uint16_t word) {
  CountWord c;
  c.values = word & 0x03FF;
  c.partial_index = static_cast<std::uint8_t>((word >> 11) & 0x03);
  c.partial = (word & 0x2000) != 0;
  const unsigned u = word >> 14;
  if (u <= 2) c.units = static_cast<Units>(u);
  return c;
}

std::uint16_t encode_count(const CountWord& c) {
  const unsigned u = c.units ? static_cast<unsigned>(*c.units) : 3U;
  return static_cast<std::uint16_t>((c.values & 0x03FF) | ((c.partial_index & 3U) << 11) |
                                    (c.partial ? 0x2000U : 0U) | (u << 14));
}

core::Expected<void> decode_scan(const Frame& f, Scan& out) {
  if (auto ok = expect_reply(f, kScanData, "B0"); !ok) return ok;
  const auto data = f.reply_data();
  if (data.size() < 2) return bad("B0 too short for its count word", data.size());
  out.count = decode_count(le16(data, 0));
  if (!out.count.units)
    return core::make_error(ErrorCode::kParse, "B0 count word has the invalid unit code 11");
  const std::size_t n = out.count.values;
  if (n == 0 || n > kMaxValues) {
    return core::make_error(ErrorCode::kParse,
                            "B0 claims " + std::to_string(n) + " values (1..401)");
  }
  if (data.size() < 2 + 2 * n) {
    return core::make_error(ErrorCode::kParse, "B0 claims " + std::to_string(n) +
                                                   " values but holds " +
                                                   std::to_string((data.size() - 2) / 2));
  }
  const std::size_t extra = data.size() - 2 - 2 * n;
  if (extra > 2)
    return bad("B0 has more trailing bytes than the two real-time indices", data.size());
  for (std::size_t i = 0; i < n; ++i) out.raw[i] = le16(data, 2 + 2 * i);
  out.extra_bytes = static_cast<std::uint8_t>(extra);
  out.status.raw = f.reply_status();
  return {};
}

core::Expected<ModeReply> decode_mode_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kModeReply, "A0"); !ok) return tl::unexpected(ok.error());
  const auto data = f.reply_data();
  if (data.size() != 1) return bad("A0 must carry one data byte", data.size());
  if (data[0] > 2)
    return core::make_error(ErrorCode::kParse,
                            "A0 result code " + std::to_string(data[0]) + " unknown");
  return ModeReply{static_cast<ModeResult>(data[0]), StatusByte{f.reply_status()}};
}

core::Expected<ConfigBlock> decode_config_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kConfigReply, "F4"); !ok) return tl::unexpected(ok.error());
  const auto data = f.reply_data();
  if (data.size() != 34) return bad("F4 must carry 34 configuration bytes", data.size());
  ConfigBlock c;
  std::copy(data.begin(), data.end(), c.bytes.begin());
  return c;
}

core::Expected<WriteConfigReply> decode_write_config_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kWriteConfigReply, "F7"); !ok) return tl::unexpected(ok.error());
  const auto data = f.reply_data();
  if (data.size() != 35)
    return bad("F7 must carry a result byte and 34 configuration bytes", data.size());
  WriteConfigReply r;
  r.accepted = data[0] == 1;
  std::copy(data.begin() + 1, data.end(), r.stored.bytes.begin());
  r.status.raw = f.reply_status();
  return r;
}

core::Expected<StatusBlock> decode_status_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kStatusReply, "B1"); !ok) return tl::unexpected(ok.error());
  const auto d = f.reply_data();
  if (d.size() != kStatusBlockSize) return bad("B1 must carry 152 data bytes", d.size());
  // The reference gives payload offsets (payload[0] = B1): data offset = payload offset - 1.
  auto at = [&](std::size_t payload) { return d[payload - 1]; };
  auto word = [&](std::size_t payload) { return le16(d, payload - 1); };
  StatusBlock s;
  s.software_version = ascii(d.subspan(0, 7));
  s.operating_mode = at(8);
  s.device_status = at(9);
  s.measuring_mode = at(102);
  s.variant = Variant{word(107), word(109)};
  s.baud_code = word(116);
  s.baud = baud_from_status_code(s.baud_code);
  s.permanent_baud = at(119) != 0;
  s.address = at(120);
  if (at(122) <= 2) s.units = static_cast<Units>(at(122));
  s.boot_prom_version = ascii(d.subspan(123, 7));
  s.status.raw = f.reply_status();
  return s;
}

std::array<std::uint8_t, kStatusBlockSize> encode_status_block(const StatusBlock& s) {
  std::array<std::uint8_t, kStatusBlockSize> d{};
  auto set = [&](std::size_t payload, std::uint8_t v) { d[payload - 1] = v; };
  auto set16 = [&](std::size_t payload, std::uint16_t v) { put16(&d[payload - 1], v); };
  for (std::size_t i = 0; i < 7; ++i)
    d[i] = i < s.software_version.size() ? static_cast<std::uint8_t>(s.software_version[i]) : ' ';
  set(8, s.operating_mode);
  set(9, s.device_status);
  set(102, s.measuring_mode);
  set16(107, s.variant.angle_deg);
  set16(109, s.variant.resolution_cdeg);
  set16(116, s.baud_code);
  set(119, s.permanent_baud ? 1 : 0);
  set(120, s.address);
  set(122, s.units ? static_cast<std::uint8_t>(*s.units) : 0xFF);
  set(123, 1);  // laser on
  for (std::size_t i = 0; i < 7; ++i)
    d[123 + i] =
        i < s.boot_prom_version.size() ? static_cast<std::uint8_t>(s.boot_prom_version[i]) : ' ';
  return d;
}

core::Expected<TypeReply> decode_type_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kTypeReply, "BA"); !ok) return tl::unexpected(ok.error());
  return TypeReply{ascii(f.reply_data()), StatusByte{f.reply_status()}};
}

core::Expected<VariantReply> decode_variant_reply(const Frame& f) {
  if (auto ok = expect_reply(f, kVariantReply, "BB"); !ok) return tl::unexpected(ok.error());
  const auto d = f.reply_data();
  if (d.size() != 5) return bad("BB must carry 5 data bytes", d.size());
  return VariantReply{d[0] == 1, Variant{le16(d, 1), le16(d, 3)}, StatusByte{f.reply_status()}};
}

core::Expected<TextReply> decode_power_on(const Frame& f) {
  if (auto ok = expect_reply(f, kPowerOn, "90"); !ok) return tl::unexpected(ok.error());
  return TextReply{ascii(f.reply_data()), StatusByte{f.reply_status()}};
}

bool is_reset_confirm(const Frame& f) { return f.command == kResetConfirm; }
bool is_not_acknowledged(const Frame& f) { return f.command == kNotAcknowledged; }

}  // namespace yawscan::drivers::lms
