// A raw 8N1 serial port (termios): standard bauds through termios, others (500 kbaud for the
// LMS 291 over RS-422) through termios2 BOTHER with the TIOCSSERIAL custom divisor as fallback;
// low-latency mode where the driver offers it; poll-based reads and writes with timeouts.
// A hang-up or EIO is reported as kUnavailable so the owner reopens the device.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers {

class SerialPort {
 public:
  // Opens `path` raw 8N1 at `baud`, without becoming its controlling terminal.
  static core::Expected<SerialPort> open(const std::string& path, std::uint32_t baud);

  core::Expected<void> set_baud(std::uint32_t baud);
  std::uint32_t baud() const { return baud_; }

  // Reads what is available, waiting up to `timeout` for the first byte; 0 bytes means the
  // timeout passed. kUnavailable: the device hung up or vanished (reopen it).
  core::Expected<std::size_t> read_some(std::span<std::uint8_t> buffer,
                                        std::chrono::milliseconds timeout);
  core::Expected<void> write_all(std::span<const std::uint8_t> bytes,
                                 std::chrono::milliseconds timeout);
  void discard_input();  // tcflush(TCIFLUSH)
  void drain_output();   // tcdrain: returns once the bytes are on the wire

  int fd() const { return fd_.get(); }
  const std::string& path() const { return path_; }
  bool low_latency() const { return low_latency_; }

  // Time one byte takes on the wire at `baud`: 10 bit times (8N1).
  static std::chrono::nanoseconds byte_time(std::uint32_t baud) {
    return std::chrono::nanoseconds(10'000'000'000LL / baud);
  }

 private:
  SerialPort(UniqueFd fd, std::string path) : fd_(std::move(fd)), path_(std::move(path)) {}
  UniqueFd fd_;
  std::string path_;
  std::uint32_t baud_ = 0;
  bool low_latency_ = false;
};

namespace termios2_io {
// In their own translation unit: <asm/termbits.h> clashes with <termios.h>.
core::Expected<void> set_any_baud(int fd, std::uint32_t baud);  // TCSETS2 with BOTHER
core::Expected<std::uint32_t> get_baud(int fd);                 // TCGETS2 (works on a pty master)
}  // namespace termios2_io

}  // namespace yawscan::drivers
