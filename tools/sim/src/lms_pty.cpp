// LmsPty (see header).
#include "yawscan/sim/lms_pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/file_io.hpp"
#include "yawscan/drivers/serial_port.hpp"

namespace yawscan::sim {

using core::ErrorCode;

namespace {

double now_s() { return core::to_seconds(drivers::mono_now().time_since_epoch()); }

double byte_seconds(lms::Baud b) {
  return 10.0 / static_cast<double>(static_cast<std::uint32_t>(b));
}

}  // namespace

LmsPty::LmsPty(LmsDeviceConfig config, const LmsScene& scene, LmsFaults faults)
    : device_(std::move(config), scene), faults_(faults), rng_(faults.seed) {
  device_.set_faults(faults);
}

core::Expected<std::unique_ptr<LmsPty>> LmsPty::open(LmsDeviceConfig config, const LmsScene& scene,
                                                     std::string link_path, LmsFaults faults) {
  std::unique_ptr<LmsPty> p(new LmsPty(std::move(config), scene, faults));
  p->link_path_ = std::move(link_path);
  if (auto ok = p->create_pty(); !ok) return tl::unexpected(ok.error());
  return p;
}

core::Expected<void> LmsPty::create_pty() {
  drivers::UniqueFd master(::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!master.valid() || ::grantpt(master.get()) != 0 || ::unlockpt(master.get()) != 0) {
    return core::make_error(ErrorCode::kIo,
                            std::string("cannot create a pty: ") + std::strerror(errno));
  }
  char name[128];
  if (::ptsname_r(master.get(), name, sizeof name) != 0)
    return core::make_error(ErrorCode::kIo, "ptsname failed");
  drivers::UniqueFd keepalive(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  // Raw from the start (the pair shares one termios), at the power-on speed.
  termios t{};
  ::tcgetattr(master.get(), &t);
  ::cfmakeraw(&t);
  ::cfsetspeed(&t, B9600);
  ::tcsetattr(master.get(), TCSANOW, &t);
  if (!link_path_.empty()) {
    const std::string tmp = link_path_ + ".new";
    ::unlink(tmp.c_str());
    if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_path_.c_str()) != 0) {
      return core::make_error(ErrorCode::kIo,
                              drivers::errno_message("cannot link", link_path_, errno));
    }
  }
  std::lock_guard lock(mutex_);
  master_ = std::move(master);
  slave_keepalive_ = std::move(keepalive);
  slave_path_ = name;
  return {};
}

void LmsPty::unplug() {
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
  std::lock_guard lock(mutex_);
  master_.reset();  // the host's next read fails with EIO, as after a real unplug
  slave_keepalive_.reset();
  ++counters_.unplugs;
}

LmsPty::~LmsPty() {
  stop();
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
}

void LmsPty::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void LmsPty::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

LmsPty::Counters LmsPty::counters() const {
  std::lock_guard lock(mutex_);
  Counters c = counters_;
  c.scans_sent = device_.scans_sent();
  c.scans_dropped = device_.scans_dropped();
  c.scans_stalled = device_.scans_stalled();
  return c;
}

std::vector<ScanRecord> LmsPty::recent_scans() const {
  std::lock_guard lock(mutex_);
  return {device_.recent_scans().begin(), device_.recent_scans().end()};
}

lms::Baud LmsPty::baud() const {
  std::lock_guard lock(mutex_);
  return device_.baud();
}

void LmsPty::run() {
  struct Pending {
    lms::Bytes bytes;
    std::size_t sent = 0;
    std::optional<lms::Baud> switch_after;
  };
  std::deque<Pending> queue;
  std::vector<LmsDevice::Output> out;
  lms::Baud wire = lms::Baud::k9600;  // the speed bytes are on the wire at (lags a baud change)
  double next_byte_s = now_s();       // when the line is free for the next byte
  double next_garbage_s = now_s() + faults_.garbage_every_s;
  double next_unplug_s = now_s() + faults_.unplug_every_s;
  {
    std::lock_guard lock(mutex_);
    device_.power_on(out);
    wire = device_.baud();
  }
  auto enqueue = [&] {
    for (auto& o : out) queue.push_back(Pending{std::move(o.bytes), 0, o.switch_baud_after});
    out.clear();
  };
  enqueue();
  std::uint8_t buf[1024];
  while (running_.load(std::memory_order_acquire)) {
    const double now = now_s();
    // Put on the wire every byte whose time has come.
    while (!queue.empty() && next_byte_s <= now) {
      Pending& p = queue.front();
      if (p.sent == p.bytes.size()) {
        if (p.switch_after) wire = *p.switch_after;
        queue.pop_front();
        continue;
      }
      // A telegram on an idle line starts now; then every byte whose start time has come goes in
      // one write. (Mid-telegram the line is never idle: a late wake-up sends the bytes it owes.)
      if (p.sent == 0 && next_byte_s < now - byte_seconds(wire)) next_byte_s = now;
      const auto due = static_cast<std::size_t>((now - next_byte_s) / byte_seconds(wire)) + 1;
      const std::size_t n = std::min(due, p.bytes.size() - p.sent);
      ssize_t w = 0;
      if (faults_.any_wire_fault()) {
        // The line damages bytes in flight: flips and losses.
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::uint8_t damaged[4096];
        std::size_t m = 0;
        const std::size_t take = std::min(n, sizeof damaged);
        std::lock_guard lock(mutex_);
        for (std::size_t i = 0; i < take; ++i) {
          std::uint8_t b = p.bytes[p.sent + i];
          if (faults_.drop_probability > 0 && u(rng_) < faults_.drop_probability) {
            ++counters_.bytes_dropped;
            continue;
          }
          if (faults_.flip_probability > 0 && u(rng_) < faults_.flip_probability) {
            b = static_cast<std::uint8_t>(b ^ (1u << (rng_() % 8)));
            ++counters_.bytes_flipped;
          }
          damaged[m++] = b;
        }
        const ssize_t wrote = m == 0 ? 0 : ::write(master_.get(), damaged, m);
        w = wrote < 0 ? -1 : static_cast<ssize_t>(take);  // lost bytes took their time too
      } else {
        w = ::write(master_.get(), p.bytes.data() + p.sent, n);
      }
      if (w <= 0) break;  // the pty buffer is full: the host is not reading
      p.sent += static_cast<std::size_t>(w);
      next_byte_s += static_cast<double>(w) * byte_seconds(wire);
      std::lock_guard lock(mutex_);
      counters_.bytes_out += static_cast<std::uint64_t>(w);
    }
    if (!queue.empty() && queue.front().sent == queue.front().bytes.size()) {
      if (queue.front().switch_after) wire = *queue.front().switch_after;
      queue.pop_front();
    }
    // Garbage bursts, between telegrams.
    if (faults_.garbage_every_s > 0 && now >= next_garbage_s) {
      if (queue.empty() || queue.front().sent == 0) {
        std::lock_guard lock(mutex_);
        lms::Bytes junk(1 + rng_() % 32);
        for (auto& b : junk) b = static_cast<std::uint8_t>(rng_());
        queue.push_front(Pending{std::move(junk), 0, std::nullopt});
        ++counters_.garbage_bursts;
        next_garbage_s = now + faults_.garbage_every_s;
      }
    }
    // Unplug: the pty vanishes; after a while a new one appears and the unit powers up again.
    if (faults_.unplug_every_s > 0 && now >= next_unplug_s) {
      unplug();
      const double back = now + faults_.unplug_for_s;
      while (running_.load(std::memory_order_acquire) && now_s() < back) ::usleep(10'000);
      if (!create_pty()) return;
      queue.clear();
      {
        std::lock_guard lock(mutex_);
        device_.power_on(out);
        wire = device_.baud();
      }
      enqueue();
      next_byte_s = now_s();
      next_unplug_s = now_s() + faults_.unplug_every_s;
      continue;
    }
    // A scan that is due goes behind whatever is queued; the device drops it if the line was
    // still busy when the scan completed (a real LMS does not queue scans).
    {
      double line_free = next_byte_s;
      for (const auto& p : queue) {
        line_free = std::max(line_free, now) +
                    static_cast<double>(p.bytes.size() - p.sent) * byte_seconds(wire);
      }
      std::lock_guard lock(mutex_);
      if (auto scan = device_.scan_due(now, line_free))
        queue.push_back(Pending{std::move(*scan), 0, std::nullopt});
    }
    // Sleep until the next byte, the next scan, or host input.
    double wake = now + 0.05;
    if (!queue.empty()) wake = std::min(wake, std::max(next_byte_s, now + 0.0002));
    {
      std::lock_guard lock(mutex_);
      if (auto t = device_.next_scan_time()) wake = std::min(wake, *t);
    }
    const double wait = std::max(0.0, wake - now_s());
    pollfd p{master_.get(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(wait),
                      static_cast<long>((wait - std::floor(wait)) * 1e9)};
    if (::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(master_.get(), buf, sizeof buf);
      if (n > 0) {
        const auto host_baud = drivers::termios2_io::get_baud(master_.get());
        std::lock_guard lock(mutex_);
        counters_.bytes_in += static_cast<std::uint64_t>(n);
        const bool same_speed = host_baud &&
                                *host_baud == static_cast<std::uint32_t>(device_.baud()) &&
                                device_.baud() == wire;
        if (same_speed) {
          device_.receive(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)), now_s(),
                          out);
        } else {
          counters_.bytes_lost_baud += static_cast<std::uint64_t>(n);
        }
      }
      enqueue();
    }
  }
}

}  // namespace yawscan::sim
