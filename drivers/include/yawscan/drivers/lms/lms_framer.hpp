// Byte-at-a-time LMS 2xx telegram framer. It hunts for STX, checks the address and LEN
// (1..812), collects LEN + 6 bytes and checks the checksum. On a bad address, LEN or checksum
// it drops ONE byte and rescans what it already holds (never skipping the claimed length, so a
// real header inside the bad bytes is found). Single ACK/NAK bytes between telegrams are
// reported. Fixed buffer, no allocation: safe on a hard-timed thread.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "yawscan/drivers/lms/lms_frame.hpp"

namespace yawscan::drivers::lms {

struct FramerCounters {
  std::uint64_t bytes = 0;      // bytes fed
  std::uint64_t telegrams = 0;  // frames delivered
  std::uint64_t acks = 0;
  std::uint64_t naks = 0;
  std::uint64_t dropped_bytes = 0;    // bytes discarded while hunting or resynchronising
  std::uint64_t checksum_errors = 0;  // complete candidates whose checksum failed
  std::uint64_t bad_headers = 0;      // STX followed by an impossible address or LEN
  std::uint64_t resyncs = 0;          // times a candidate was given up (bad header or checksum)
};

enum class FrameSource {
  kDevice,  // telegrams from an LMS: address >= 80h
  kHost,    // telegrams from a host: address < 80h
};

class Framer {
 public:
  enum class Event { kTelegram, kAckByte, kNakByte };

  explicit Framer(FrameSource source = FrameSource::kDevice) : source_(source) {}

  // Feeds bytes; calls sink(Event, const Frame&) for each telegram / ACK / NAK found (the frame
  // is empty for ACK and NAK and valid only during the call).
  template <class Sink>
  void feed(std::span<const std::uint8_t> bytes, Sink&& sink) {
    for (const std::uint8_t b : bytes) push(b, sink);
  }

  template <class Sink>
  void push(std::uint8_t byte, Sink&& sink) {
    ++counters_.bytes;
    if (size_ == 0) {
      if (byte == kStx) {
        buffer_[size_++] = byte;
      } else if (byte == kAck) {
        ++counters_.acks;
        sink(Event::kAckByte, Frame{});
      } else if (byte == kNak) {
        ++counters_.naks;
        sink(Event::kNakByte, Frame{});
      } else {
        ++counters_.dropped_bytes;
      }
      return;
    }
    buffer_[size_++] = byte;
    settle(sink);
  }

  void reset() { size_ = 0; }
  std::size_t pending() const { return size_; }
  const FramerCounters& counters() const { return counters_; }

 private:
  enum class Check { kNeedMore, kBad, kComplete, kBadChecksum };

  Check check() const;
  void drop_first();  // drops buffer_[0] and everything up to the next STX

  // Re-examines the buffer after a byte arrived or bytes were dropped.
  template <class Sink>
  void settle(Sink& sink) {
    while (size_ > 0) {
      switch (check()) {
        case Check::kNeedMore:
          return;
        case Check::kComplete: {
          const std::size_t len = buffer_[2] | (std::size_t{buffer_[3]} << 8);
          const std::span<const std::uint8_t> raw(buffer_.data(), len + kOverhead);
          Frame f{buffer_[1], buffer_[4], raw.subspan(5, len - 1), raw};
          ++counters_.telegrams;
          sink(Event::kTelegram, f);
          size_ = 0;
          return;
        }
        case Check::kBad:
          ++counters_.bad_headers;
          ++counters_.resyncs;
          drop_first();
          break;
        case Check::kBadChecksum:
          ++counters_.checksum_errors;
          ++counters_.resyncs;
          drop_first();
          break;
      }
    }
  }

  FrameSource source_;
  std::array<std::uint8_t, kMaxTelegram> buffer_{};
  std::size_t size_ = 0;
  FramerCounters counters_;
};

}  // namespace yawscan::drivers::lms
