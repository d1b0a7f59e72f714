// The scanDrive's encoder frame on CAN (docs/protocols.md "CAN"): the absolute encoder count,
// the drive's own free-running microsecond clock, a sequence counter and status bits, ~1 kHz.
// Pure codec: no I/O; decoding refuses frames of the wrong length or kind.
#pragma once

#include <optional>

#include "yawscan/drivers/can/can_types.hpp"

namespace yawscan::drivers::can {

struct EncoderFrame {
  std::uint16_t count = 0;     // absolute position, 0 .. ticks_per_rev - 1
  std::uint32_t drive_us = 0;  // the drive's clock (wraps every 71.6 min)
  std::uint8_t seq = 0;
  std::uint8_t status = 0;  // kEncoder* bits

  static constexpr std::uint8_t kEnabled = 0x01;    // the amplifier is enabled
  static constexpr std::uint8_t kEncoderOk = 0x02;  // the encoder reads plausibly
  static constexpr std::uint8_t kFault = 0x04;      // the amplifier reports a fault
  static constexpr std::uint8_t kBooted = 0x08;     // set in the first second after power-up

  friend bool operator==(const EncoderFrame&, const EncoderFrame&) = default;
};

can_frame encode(const EncoderFrame& f, std::uint32_t id);
std::optional<EncoderFrame> decode_encoder(const can_frame& frame);

}  // namespace yawscan::drivers::can
