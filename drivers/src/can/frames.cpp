// Encoders and decoders of the scanDrive and base frames (see scan_drive_frames.hpp and
// base_frames.hpp; byte layouts in docs/protocols.md "CAN").
#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"

namespace yawscan::drivers::can {

namespace {

can_frame make_frame(std::uint32_t id, std::uint8_t len) {
  can_frame f{};
  f.can_id = make_id(id);
  f.len = len;
  return f;
}

bool shaped(const can_frame& f, std::uint8_t len) { return is_data_frame(f) && f.len == len; }

std::int16_t as_i16(std::uint16_t v) { return static_cast<std::int16_t>(v); }
std::uint16_t as_u16(std::int16_t v) { return static_cast<std::uint16_t>(v); }

}  // namespace

can_frame encode(const EncoderFrame& e, std::uint32_t id) {
  can_frame f = make_frame(id, 8);
  put_u16(f.data, e.count);
  put_u32(f.data + 2, e.drive_us);
  f.data[6] = e.seq;
  f.data[7] = e.status;
  return f;
}

std::optional<EncoderFrame> decode_encoder(const can_frame& f) {
  if (!shaped(f, 8)) return std::nullopt;
  return EncoderFrame{get_u16(f.data), get_u32(f.data + 2), f.data[6], f.data[7]};
}

can_frame encode(const WheelsFrame& w, std::uint32_t id) {
  can_frame f = make_frame(id, 8);
  put_u24(f.data, w.left & 0xFFFFFF);
  put_u24(f.data + 3, w.right & 0xFFFFFF);
  f.data[6] = w.seq;
  f.data[7] = w.flags;
  return f;
}

std::optional<WheelsFrame> decode_wheels(const can_frame& f) {
  if (!shaped(f, 8)) return std::nullopt;
  return WheelsFrame{get_u24(f.data), get_u24(f.data + 3), f.data[6], f.data[7]};
}

can_frame encode(const GyroFrame& g, std::uint32_t id) {
  can_frame f = make_frame(id, 6);
  put_u32(f.data, static_cast<std::uint32_t>(g.yaw_rate_urad_s));
  f.data[4] = g.seq;
  f.data[5] = g.status;
  return f;
}

std::optional<GyroFrame> decode_gyro(const can_frame& f) {
  if (!shaped(f, 6)) return std::nullopt;
  return GyroFrame{static_cast<std::int32_t>(get_u32(f.data)), f.data[4], f.data[5]};
}

can_frame encode(const InclineFrame& i, std::uint32_t id) {
  can_frame f = make_frame(id, 6);
  put_u16(f.data, as_u16(i.pitch_1e4_rad));
  put_u16(f.data + 2, as_u16(i.roll_1e4_rad));
  f.data[4] = i.seq;
  f.data[5] = i.status;
  return f;
}

std::optional<InclineFrame> decode_incline(const can_frame& f) {
  if (!shaped(f, 6)) return std::nullopt;
  return InclineFrame{as_i16(get_u16(f.data)), as_i16(get_u16(f.data + 2)), f.data[4], f.data[5]};
}

can_frame encode(const SonarFrame& s, std::uint32_t id) {
  can_frame f = make_frame(id, 8);
  f.data[0] = s.first;
  for (std::size_t k = 0; k < SonarFrame::kPerFrame; ++k)
    put_u16(f.data + 1 + 2 * k, s.ranges_mm[k]);
  f.data[7] = s.seq;
  return f;
}

std::optional<SonarFrame> decode_sonar(const can_frame& f) {
  if (!shaped(f, 8)) return std::nullopt;
  SonarFrame s;
  s.first = f.data[0];
  for (std::size_t k = 0; k < SonarFrame::kPerFrame; ++k)
    s.ranges_mm[k] = get_u16(f.data + 1 + 2 * k);
  s.seq = f.data[7];
  return s;
}

can_frame encode(const VelocityCommand& c, std::uint32_t id) {
  can_frame f = make_frame(id, 6);
  put_u16(f.data, as_u16(c.v_mm_s));
  put_u16(f.data + 2, as_u16(c.omega_mrad_s));
  f.data[4] = c.seq;
  f.data[5] = c.flags;
  return f;
}

std::optional<VelocityCommand> decode_velocity(const can_frame& f) {
  if (!shaped(f, 6)) return std::nullopt;
  return VelocityCommand{as_i16(get_u16(f.data)), as_i16(get_u16(f.data + 2)), f.data[4],
                         f.data[5]};
}

can_frame encode(const EstopCommand& e, std::uint32_t id) {
  can_frame f = make_frame(id, 2);
  f.data[0] = e.engage ? EstopCommand::kEngage : EstopCommand::kRelease;
  f.data[1] = e.seq;
  return f;
}

std::optional<EstopCommand> decode_estop(const can_frame& f) {
  if (!shaped(f, 2)) return std::nullopt;
  if (f.data[0] != EstopCommand::kEngage && f.data[0] != EstopCommand::kRelease) {
    return std::nullopt;  // only the two magic bytes: a corrupted frame must not release a stop
  }
  return EstopCommand{f.data[0] == EstopCommand::kEngage, f.data[1]};
}

}  // namespace yawscan::drivers::can
