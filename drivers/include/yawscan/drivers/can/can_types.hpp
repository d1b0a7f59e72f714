// A received CAN frame with its host reception time, and the little-endian payload helpers every
// yawscan CAN codec uses. Frames are Linux's own `struct can_frame`, on either bus backend.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>

#include "yawscan/core/time.hpp"

namespace yawscan::drivers::can {

struct CanRx {
  can_frame frame{};
  core::MonoTime time{};  // reception, CLOCK_MONOTONIC (kernel or hub timestamp)
};

// The identifier without the EFF/RTR/ERR flag bits.
inline std::uint32_t frame_id(const can_frame& f) {
  return (f.can_id & CAN_EFF_FLAG) ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
}
// An identifier above 0x7FF is sent as an extended (29-bit) frame.
inline canid_t make_id(std::uint32_t id) {
  return id > CAN_SFF_MASK ? static_cast<canid_t>(id | CAN_EFF_FLAG) : static_cast<canid_t>(id);
}
inline bool is_data_frame(const can_frame& f) {
  return (f.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) == 0;
}

inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u24(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16);
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return get_u24(p) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u24(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  put_u24(p, v);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}

// A wrapping n-bit counter's signed change from `before` to `after` (n <= 32).
inline std::int64_t wrapped_delta(std::uint32_t before, std::uint32_t after, int bits) {
  const std::uint64_t modulus = std::uint64_t{1} << bits;
  const std::uint64_t d = (static_cast<std::uint64_t>(after) + modulus - before) % modulus;
  return d >= modulus / 2 ? static_cast<std::int64_t>(d) - static_cast<std::int64_t>(modulus)
                          : static_cast<std::int64_t>(d);
}

}  // namespace yawscan::drivers::can
