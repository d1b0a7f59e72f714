// Byte-at-a-time LMS 2xx telegram framer. It hunts for STX, checks the address and LEN
// (1..812), collects LEN + 6 bytes and checks the checksum. On a bad address, LEN or checksum
// it drops ONE byte and rescans what it already holds (never skipping the claimed length, so a
// real header inside the bad bytes is found). Single ACK/NAK bytes between telegrams are
// reported. A device telegram must also end in a plausible status byte (no reserved error
// level; the device family an LMS 291 reports, unless told otherwise), which turns most
// checksum collisions into rejections. Fixed buffer, no allocation: safe on a hard-timed thread.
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

  // `any_status_family`: accept every device family in the status byte (bits 3-4), not just
  // "LMS xx6" (10b), which every LMS 291 reply carries.
  explicit Framer(FrameSource source = FrameSource::kDevice, bool any_status_family = false)
      : source_(source), any_status_family_(any_status_family) {}

  // Feeds bytes; calls sink(Event, const Frame&) for each telegram / ACK / NAK found (the frame
  // is empty for ACK and NAK and valid only during the call).
  template <class Sink>
  void feed(std::span<const std::uint8_t> bytes, Sink&& sink) {
    for (const std::uint8_t b : bytes) push(b, sink);
  }

  template <class Sink>
  void push(std::uint8_t byte, Sink&& sink) {
    ++counters_.bytes;
    if (size_ == 0 && byte != kStx) {
      note_between(byte, sink);
      return;
    }
    buffer_[size_++] = byte;
    settle(sink);
  }

  void reset() {
    size_ = 0;
    borrowed_ = false;
  }
  std::size_t pending() const { return size_; }
  const FramerCounters& counters() const { return counters_; }

 private:
  enum class Check { kNeedMore, kBad, kComplete, kBadChecksum };

  Check check() const;
  void drop_first();                  // drops buffer_[0] and everything up to the next STX
  void discard_front(std::size_t n);  // removes the first n bytes

  // A byte between telegrams: ACK and NAK are reported, anything else is dropped.
  template <class Sink>
  void note_between(std::uint8_t byte, Sink& sink) {
    if (byte == kAck) {
      ++counters_.acks;
      sink(Event::kAckByte, Frame{});
    } else if (byte == kNak) {
      ++counters_.naks;
      sink(Event::kNakByte, Frame{});
    } else {
      ++counters_.dropped_bytes;
    }
  }

  // Re-examines the buffer after a byte arrived or bytes were dropped.
  template <class Sink>
  void settle(Sink& sink) {
    while (size_ > 0) {
      const Check c = check();
      switch (c) {
        case Check::kNeedMore:
          return;
        case Check::kComplete: {
          const std::size_t total = (buffer_[2] | (std::size_t{buffer_[3]} << 8)) + kOverhead;
          const std::span<const std::uint8_t> raw(buffer_.data(), total);
          Frame f{buffer_[1], buffer_[4], raw.subspan(5, total - kOverhead - 1), raw};
          ++counters_.telegrams;
          sink(Event::kTelegram, f);
          if (size_ < total) return;  // the sink called reset()
          // A last checksum byte of 02h may also be the STX of a telegram whose own first byte
          // was lost: keep it as a tentative start ("borrowed"), given up silently if nothing
          // valid follows. Other bytes held after the frame (left by a rescan) arrived after
          // it: hunt through them.
          borrowed_ = buffer_[total - 1] == kStx;
          std::size_t next = borrowed_ ? total - 1 : total;
          if (!borrowed_) {
            for (; next < size_ && buffer_[next] != kStx; ++next) note_between(buffer_[next], sink);
          }
          discard_front(next);
          break;
        }
        case Check::kBad:
        case Check::kBadChecksum:
          if (borrowed_) {
            // The tentative start led nowhere: it was just the frame's checksum byte. What
            // follows it is genuine stream after that frame.
            borrowed_ = false;
            std::size_t next = 1;
            for (; next < size_ && buffer_[next] != kStx; ++next) note_between(buffer_[next], sink);
            discard_front(next);
            break;
          }
          ++(c == Check::kBad ? counters_.bad_headers : counters_.checksum_errors);
          ++counters_.resyncs;
          drop_first();
          break;
      }
    }
  }

  FrameSource source_;
  bool any_status_family_;
  std::array<std::uint8_t, kMaxTelegram> buffer_{};
  std::size_t size_ = 0;
  bool borrowed_ = false;  // buffer_[0] is the last byte of the frame just delivered
  FramerCounters counters_;
};

}  // namespace yawscan::drivers::lms
