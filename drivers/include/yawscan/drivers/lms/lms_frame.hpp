// LMS 2xx telegram framing (docs/protocols.md "LMS 2xx"): STX, address, LEN (LE), CMD, data,
// [status], checksum (LE). The checksum is SICK's own 16-bit scheme, not a textbook CRC.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace yawscan::drivers::lms {

inline constexpr std::uint8_t kStx = 0x02;
inline constexpr std::uint8_t kAck = 0x06;
inline constexpr std::uint8_t kNak = 0x15;
inline constexpr std::uint8_t kHostAddress = 0x00;   // host -> LMS: the LMS's address
inline constexpr std::uint8_t kReplyAddress = 0x80;  // LMS -> host: 80h + its address
inline constexpr std::size_t kMaxLen = 812;          // LEN cap (a 401-value B0 has 806)
inline constexpr std::size_t kOverhead = 6;          // STX, ADDR, LEN x2, CRC x2
inline constexpr std::size_t kMaxTelegram = kMaxLen + kOverhead;

// The checksum over `bytes` (STX through the last byte before the checksum).
std::uint16_t checksum(std::span<const std::uint8_t> bytes);

// A complete telegram that passed framing and checksum; a view into the framer's buffer,
// valid until the framer is fed again.
struct Frame {
  std::uint8_t address = 0;
  std::uint8_t command = 0;
  std::span<const std::uint8_t> body;  // everything between CMD and the checksum
  std::span<const std::uint8_t> raw;   // the whole telegram

  // Replies end with the status byte; requests have none.
  std::span<const std::uint8_t> reply_data() const {
    return body.empty() ? body : body.first(body.size() - 1);
  }
  std::uint8_t reply_status() const { return body.empty() ? 0 : body.back(); }
};

// Writes a telegram (STX, address, LEN, CMD, data, [status], checksum) into `out`, which must
// hold data.size() + 7 (+1 with status) bytes; returns the bytes used, 0 if it does not fit
// or LEN would exceed kMaxLen. Pure and allocation-free.
std::size_t encode_frame(std::uint8_t address, std::uint8_t command,
                         std::span<const std::uint8_t> data, const std::uint8_t* status,
                         std::span<std::uint8_t> out);

}  // namespace yawscan::drivers::lms
