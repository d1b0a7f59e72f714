// Framer's non-template parts (see header).
#include "yawscan/drivers/lms/lms_framer.hpp"

#include <algorithm>
#include <cstring>

namespace yawscan::drivers::lms {

Framer::Check Framer::check() const {
  // buffer_[0] is STX whenever size_ > 0.
  if (size_ >= 2) {
    const bool device = buffer_[1] >= 0x80;
    if (device != (source_ == FrameSource::kDevice)) return Check::kBad;
  }
  if (size_ < 4) return Check::kNeedMore;
  const std::size_t len = buffer_[2] | (std::size_t{buffer_[3]} << 8);
  const std::size_t min_len = source_ == FrameSource::kDevice ? 2 : 1;  // replies carry status
  if (len < min_len || len > kMaxLen) return Check::kBad;
  const std::size_t total = len + kOverhead;
  if (size_ < total) return Check::kNeedMore;
  if (source_ == FrameSource::kDevice) {
    const std::uint8_t status = buffer_[total - 3];
    if ((status & 0x07) > 4) return Check::kBadChecksum;  // reserved error levels 5-7
    if (!any_status_family_ && ((status >> 3) & 0x03) != 0x02) return Check::kBadChecksum;
  }
  const std::uint16_t got =
      static_cast<std::uint16_t>(buffer_[total - 2] | (buffer_[total - 1] << 8));
  return checksum(std::span<const std::uint8_t>(buffer_.data(), total - 2)) == got
             ? Check::kComplete
             : Check::kBadChecksum;
}

void Framer::drop_first() {
  // Rescan from the next STX among the bytes already held; the bytes before it are dropped.
  const auto* begin = buffer_.data() + 1;
  const auto* end = buffer_.data() + size_;
  const auto* next = std::find(begin, end, kStx);
  const auto skipped = static_cast<std::size_t>(next - buffer_.data());
  counters_.dropped_bytes += skipped;
  discard_front(skipped);
}

void Framer::discard_front(std::size_t n) {
  std::memmove(buffer_.data(), buffer_.data() + n, size_ - n);
  size_ -= n;
}

}  // namespace yawscan::drivers::lms
