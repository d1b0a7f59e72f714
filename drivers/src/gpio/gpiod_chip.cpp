// The libgpiod (v1.6 C API, GPIO uAPI v1) backend of GpioChip, and the backend factory.
#include <fcntl.h>
#include <gpiod.h>
#include <sys/epoll.h>
#include <sys/utsname.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <vector>

#include "yawscan/drivers/gpio/gpio_chip.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers::gpio {

using core::ErrorCode;

namespace {

std::string errno_text(int err) { return std::strerror(err); }

// "gpiochip0 [pinctrl-bcm2711] (58 lines), gpiochip1 [...]", or "none".
std::string chips_present() {
  gpiod_chip_iter* iter = ::gpiod_chip_iter_new();
  if (iter == nullptr) return "none";
  std::string list;
  gpiod_chip* c = nullptr;
  gpiod_foreach_chip(iter, c) {
    if (!list.empty()) list += ", ";
    list += std::string(::gpiod_chip_name(c)) + " [" + ::gpiod_chip_label(c) + "] (" +
            std::to_string(::gpiod_chip_num_lines(c)) + " lines)";
  }
  ::gpiod_chip_iter_free(iter);
  return list.empty() ? "none" : list;
}

class GpiodChip final : public GpioChip {
 public:
  GpiodChip(gpiod_chip* chip, std::string consumer, UniqueFd epoll)
      : chip_(chip),
        name_(::gpiod_chip_name(chip)),
        consumer_(std::move(consumer)),
        epoll_(std::move(epoll)) {}
  ~GpiodChip() override { ::gpiod_chip_close(chip_); }  // releases every requested line

  const std::string& name() const override { return name_; }

  core::Expected<LineHandle> request_edges(const std::string& line, EdgeSelect edge) override {
    auto l = find(line);
    if (!l) return tl::unexpected(l.error());
    int rc = -1;
    switch (edge) {
      case EdgeSelect::kRising:
        rc = ::gpiod_line_request_rising_edge_events(*l, consumer_.c_str());
        break;
      case EdgeSelect::kFalling:
        rc = ::gpiod_line_request_falling_edge_events(*l, consumer_.c_str());
        break;
      case EdgeSelect::kBoth:
        rc = ::gpiod_line_request_both_edges_events(*l, consumer_.c_str());
        break;
    }
    if (rc != 0) return request_failed(line, *l, std::string(to_string(edge)) + " edge events");
    const int fd = ::gpiod_line_event_get_fd(*l);
    const int flags = fd < 0 ? -1 : ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
      return core::make_error(ErrorCode::kIo,
                              "GPIO line '" + line + "' on chip '" + name_ +
                                  "': cannot make its event fd non-blocking: " + errno_text(errno));
    }
    const auto handle = static_cast<LineHandle>(lines_.size());
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u32 = handle;
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) != 0) {
      return core::make_error(ErrorCode::kIo,
                              "epoll_ctl for GPIO line '" + line + "': " + errno_text(errno));
    }
    lines_.push_back(Line{*l, line, false, fd, 0});
    edge_lines_.push_back(handle);
    return handle;
  }

  core::Expected<LineHandle> request_output(const std::string& line, bool initial) override {
    auto l = find(line);
    if (!l) return tl::unexpected(l.error());
    if (::gpiod_line_request_output(*l, consumer_.c_str(), initial ? 1 : 0) != 0) {
      return request_failed(line, *l, "an output");
    }
    const auto handle = static_cast<LineHandle>(lines_.size());
    lines_.push_back(Line{*l, line, true, -1, 0});
    return handle;
  }

  int fd() const override { return epoll_.get(); }

  std::size_t read_edges(std::span<GpioEdge> out) override {
    std::size_t n = 0;
    for (const LineHandle h : edge_lines_) {
      Line& line = lines_[h];
      while (n < out.size()) {
        const auto want = static_cast<unsigned>(std::min(out.size() - n, events_.size()));
        const int got = ::gpiod_line_event_read_fd_multiple(line.event_fd, events_.data(), want);
        if (got < 0) {
          if (errno != EAGAIN && errno != EINTR) lost_.store(true);  // ENODEV: chip removed
          break;
        }
        for (int i = 0; i < got; ++i) {
          const gpiod_line_event& e = events_[static_cast<std::size_t>(i)];
          GpioEdge& g = out[n++];
          g.time = core::mono_from_ns(static_cast<std::int64_t>(e.ts.tv_sec) * 1'000'000'000 +
                                      e.ts.tv_nsec);
          g.line = h;
          g.rising = e.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
          g.seq = ++line.seq;
        }
        if (static_cast<unsigned>(got) < want) break;
      }
    }
    return n;
  }

  core::Expected<void> set_output(LineHandle handle, bool value) override {
    if (handle >= lines_.size() || !lines_[handle].output) {
      return core::make_error(ErrorCode::kInvalidArgument, "GPIO handle " + std::to_string(handle) +
                                                               " on chip '" + name_ +
                                                               "' is not a requested output");
    }
    if (::gpiod_line_set_value(lines_[handle].line, value ? 1 : 0) != 0) {
      const int err = errno;
      if (err == ENODEV) lost_.store(true);
      return core::make_error(ErrorCode::kIo, "setting GPIO line '" + lines_[handle].name +
                                                  "' on chip '" + name_ + "' to " +
                                                  (value ? "1" : "0") + ": " + errno_text(err));
    }
    return {};
  }

  bool lost() const override { return lost_.load(); }

 private:
  struct Line {
    gpiod_line* line;
    std::string name;
    bool output;
    int event_fd;       // owned by libgpiod; -1 for outputs
    std::uint64_t seq;  // events read so far
  };

  core::Expected<gpiod_line*> find(const std::string& line) {
    errno = 0;
    if (gpiod_line* l = ::gpiod_chip_find_line(chip_, line.c_str())) return l;
    const int err = errno;
    if (err != ENOENT && err != 0) {
      return core::make_error(ErrorCode::kIo, "looking up GPIO line '" + line + "' on chip '" +
                                                  name_ + "': " + errno_text(err));
    }
    // Not on this chip: say where it is, if anywhere.
    if (gpiod_line* other = ::gpiod_line_find(line.c_str())) {
      const std::string where = ::gpiod_chip_name(::gpiod_line_get_chip(other));
      ::gpiod_line_close_chip(other);
      return core::make_error(ErrorCode::kNotFound, "GPIO line '" + line + "' is not on chip '" +
                                                        name_ + "' but on '" + where +
                                                        "': set gpio.chip to " + where);
    }
    return core::make_error(
        ErrorCode::kNotFound,
        "no GPIO line named '" + line + "' on chip '" + name_ + "' (`gpioinfo " + name_ +
            "` lists its lines): fix the line name in the gpio section, or name the line "
            "(device-tree gpio-line-names, gpio-sim line name)");
  }

  tl::unexpected<core::Error> request_failed(const std::string& line, gpiod_line* l,
                                             const std::string& as) {
    const int err = errno;
    if (err == EBUSY) {
      (void)::gpiod_line_update(l);
      const char* holder = ::gpiod_line_consumer(l);
      return core::make_error(ErrorCode::kUnavailable,
                              "GPIO line '" + line + "' on chip '" + name_ +
                                  "' is busy, held by '" + (holder ? holder : "?") +
                                  "': stop the other user (`gpioinfo " + name_ + "` shows it)");
    }
    return core::make_error(err == EACCES || err == EPERM ? ErrorCode::kPermission : ErrorCode::kIo,
                            "requesting GPIO line '" + line + "' on chip '" + name_ + "' as " + as +
                                ": " + errno_text(err));
  }

  gpiod_chip* chip_;
  std::string name_;
  std::string consumer_;
  UniqueFd epoll_;
  std::vector<Line> lines_;                    // indexed by handle
  std::vector<LineHandle> edge_lines_;         // the inputs, read in order
  std::array<gpiod_line_event, 16> events_{};  // the kernel's FIFO holds 16
  std::atomic<bool> lost_{false};
};

}  // namespace

bool kernel_stamps_events_monotonic(std::string_view release) {
  int major = 0;
  int minor = 0;
  const char* p = release.data();
  const char* end = release.data() + release.size();
  auto r = std::from_chars(p, end, major);
  if (r.ec != std::errc{} || r.ptr == end || *r.ptr != '.') return true;
  auto r2 = std::from_chars(r.ptr + 1, end, minor);
  if (r2.ec != std::errc{}) return true;
  return major > 5 || (major == 5 && minor >= 7);
}

core::Expected<std::unique_ptr<GpioChip>> open_gpiod_chip(const std::string& chip,
                                                          const std::string& consumer) {
  utsname u{};
  if (::uname(&u) == 0 && !kernel_stamps_events_monotonic(u.release)) {
    return core::make_error(ErrorCode::kUnavailable,
                            std::string("kernel ") + u.release +
                                " stamps GPIO events with CLOCK_REALTIME (uAPI v1 before Linux "
                                "5.7); the index pulse needs CLOCK_MONOTONIC: run Linux 5.7 or "
                                "later");
  }
  gpiod_chip* c = ::gpiod_chip_open_lookup(chip.c_str());
  if (c == nullptr) {
    const int err = errno;
    if (err == EACCES || err == EPERM) {
      return core::make_error(ErrorCode::kPermission,
                              "GPIO chip '" + chip + "': " + errno_text(err) +
                                  ": run yawscand in the group that owns /dev/gpiochip* (a udev "
                                  "rule can set it)");
    }
    return core::make_error(ErrorCode::kNotFound,
                            "GPIO chip '" + chip + "' not found (" + errno_text(err) +
                                "); chips present: " + chips_present() +
                                ". Fix gpio.chip (`gpiodetect` lists the chips), or set "
                                "gpio.backend to user for the simulator's chip");
  }
  UniqueFd ep(::epoll_create1(EPOLL_CLOEXEC));
  if (!ep.valid()) {
    const int err = errno;
    ::gpiod_chip_close(c);
    return core::make_error(ErrorCode::kIo, "epoll_create1: " + errno_text(err));
  }
  return std::unique_ptr<GpioChip>(new GpiodChip(c, consumer, std::move(ep)));
}

core::Expected<std::unique_ptr<GpioChip>> open_gpio_chip(GpioBackendKind backend,
                                                         const std::string& chip,
                                                         const std::string& consumer) {
  return backend == GpioBackendKind::kGpiod ? open_gpiod_chip(chip, consumer)
                                            : open_user_gpio_chip(chip, consumer);
}

}  // namespace yawscan::drivers::gpio
