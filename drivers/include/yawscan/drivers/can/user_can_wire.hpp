// The user-space CAN bus's wire format: one SOCK_SEQPACKET message per frame, the 16 bytes of
// Linux's `struct can_frame` followed by the hub's CLOCK_MONOTONIC timestamp (int64 ns, host
// byte order: the bus never leaves the machine). A node sends with time 0; the hub stamps each
// frame as it fans it out to every other node, as a wire delivers it to every controller.
#pragma once

#include <array>
#include <cstring>
#include <optional>
#include <span>
#include <string>

#include "yawscan/drivers/can/can_types.hpp"

namespace yawscan::drivers::can {

inline constexpr std::size_t kUserCanMessageSize = sizeof(can_frame) + sizeof(std::int64_t);
using UserCanMessage = std::array<std::uint8_t, kUserCanMessageSize>;

// The abstract socket name of a bus ("yawscan/can/<bus>").
inline std::string user_can_address(const std::string& bus) { return "yawscan/can/" + bus; }

inline UserCanMessage pack_user_can(const can_frame& frame, core::MonoTime time) {
  UserCanMessage m{};
  std::memcpy(m.data(), &frame, sizeof frame);
  const std::int64_t ns = core::to_ns(time);
  std::memcpy(m.data() + sizeof frame, &ns, sizeof ns);
  return m;
}

// A message of the wrong size or with a length beyond 8 is refused.
inline std::optional<CanRx> unpack_user_can(std::span<const std::uint8_t> m) {
  if (m.size() != kUserCanMessageSize) return std::nullopt;
  CanRx rx;
  std::memcpy(&rx.frame, m.data(), sizeof rx.frame);
  if (rx.frame.len > CAN_MAX_DLEN) return std::nullopt;
  std::int64_t ns = 0;
  std::memcpy(&ns, m.data() + sizeof rx.frame, sizeof ns);
  rx.time = core::mono_from_ns(ns);
  return rx;
}

}  // namespace yawscan::drivers::can
