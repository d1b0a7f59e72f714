// LMS 2xx checksum and telegram encoding (see header).
#include "yawscan/drivers/lms/lms_frame.hpp"

namespace yawscan::drivers::lms {

std::uint16_t checksum(std::span<const std::uint8_t> bytes) {
  std::uint16_t r = 0;
  std::uint8_t previous = 0;
  for (const std::uint8_t b : bytes) {
    const bool carry = (r & 0x8000U) != 0;
    r = static_cast<std::uint16_t>(r << 1);
    if (carry) r ^= 0x8005U;
    r ^= static_cast<std::uint16_t>((previous << 8) | b);
    previous = b;
  }
  return r;
}

std::size_t encode_frame(std::uint8_t address, std::uint8_t command,
                         std::span<const std::uint8_t> data, const std::uint8_t* status,
                         std::span<std::uint8_t> out) {
  const std::size_t len = 1 + data.size() + (status != nullptr ? 1 : 0);
  const std::size_t total = len + kOverhead;
  if (len > kMaxLen || out.size() < total) return 0;
  std::size_t i = 0;
  out[i++] = kStx;
  out[i++] = address;
  out[i++] = static_cast<std::uint8_t>(len & 0xFF);
  out[i++] = static_cast<std::uint8_t>(len >> 8);
  out[i++] = command;
  for (const std::uint8_t b : data) out[i++] = b;
  if (status != nullptr) out[i++] = *status;
  const std::uint16_t crc = checksum(out.first(i));
  out[i++] = static_cast<std::uint8_t>(crc & 0xFF);
  out[i++] = static_cast<std::uint8_t>(crc >> 8);
  return i;
}

}  // namespace yawscan::drivers::lms
