// A GPIO chip as the daemon uses it: request lines by name (an input with edge events, outputs),
// read the edges with their timestamps without blocking or allocating, drive the outputs. Two
// backends: libgpiod v1.6 on a kernel chip (/dev/gpiochipN), and a client of the simulator's
// user-space chip over a local socket (gpio_messages.hpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "yawscan/core/error.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/gpio/gpio_messages.hpp"

namespace yawscan::drivers::gpio {

struct GpioEdge {
  // When the edge happened, on CLOCK_MONOTONIC: the kernel's event stamp (uAPI v1 stamps with
  // ktime_get_ns(), i.e. CLOCK_MONOTONIC, since Linux 5.7; before, CLOCK_REALTIME, which the
  // gpiod backend refuses) or the simulator's.
  core::MonoTime time{};
  LineHandle line = 0;  // as returned by request_edges()
  bool rising = true;
  // Per requested line, from 1. The user backend carries the chip's count, so a gap means events
  // were lost on the way. uAPI v1 has no sequence number (the kernel's 16-event FIFO drops
  // silently): the gpiod backend counts the events it reads, which never shows a gap.
  std::uint64_t seq = 0;
};

// Request lines (and read lost()) from one thread before sharing the chip; afterwards
// read_edges() may run on one thread while set_output() runs on another.
class GpioChip {
 public:
  virtual ~GpioChip() = default;

  virtual const std::string& name() const = 0;
  // The line called `line` as an input that reports `edge` edges.
  virtual core::Expected<LineHandle> request_edges(const std::string& line, EdgeSelect edge) = 0;
  // The line called `line` as an output, driven to `initial` at once.
  virtual core::Expected<LineHandle> request_output(const std::string& line, bool initial) = 0;

  // Readable (poll/epoll) when edges are pending.
  virtual int fd() const = 0;
  // Moves pending edges, oldest first, into `out`; never blocks or allocates. Returns how many.
  virtual std::size_t read_edges(std::span<GpioEdge> out) = 0;
  virtual core::Expected<void> set_output(LineHandle line, bool value) = 0;
  // True once the chip has gone (hang-up, ENODEV): the owner closes it and opens it again.
  virtual bool lost() const = 0;
};

enum class GpioBackendKind { kGpiod, kUser };

inline constexpr const char* kDefaultConsumer = "yawscand";

// libgpiod: `chip` is anything gpiod_chip_open_lookup() takes (gpiochip0, /dev/gpiochip0, the
// chip's label, or its number). A missing chip names the chip, the chips present and the fix.
core::Expected<std::unique_ptr<GpioChip>> open_gpiod_chip(
    const std::string& chip, const std::string& consumer = kDefaultConsumer);
// The user-space chip served at user_chip_address(chip); `reply_timeout` bounds each request.
core::Expected<std::unique_ptr<GpioChip>> open_user_gpio_chip(
    const std::string& chip, const std::string& consumer = kDefaultConsumer,
    std::chrono::milliseconds reply_timeout = std::chrono::milliseconds(1000));
core::Expected<std::unique_ptr<GpioChip>> open_gpio_chip(
    GpioBackendKind backend, const std::string& chip,
    const std::string& consumer = kDefaultConsumer);

// The abstract socket name of a user-space chip: "yawscan/gpio/<chip>".
std::string user_chip_address(const std::string& chip);

// Whether a kernel of this `uname -r` release stamps uAPI v1 line events with CLOCK_MONOTONIC
// (5.7 and later). An unparsable release counts as new.
bool kernel_stamps_events_monotonic(std::string_view release);

}  // namespace yawscan::drivers::gpio
