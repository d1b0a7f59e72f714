// SimGpioChip (see header): a poll loop over the listener and the hosts, with per-host line
// requests that are released when the host hangs up.
#include "yawscan/sim/sim_gpio_chip.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <utility>

#include "yawscan/drivers/gpio/gpio_chip.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace yawscan::sim {

namespace gpio = drivers::gpio;

namespace {

bool send_message(int fd, const gpio::Message& m, int& err) {
  std::array<std::uint8_t, gpio::kMaxMessage> buf{};
  const std::size_t len = gpio::encode(m, buf);
  if (len == 0) {
    err = EINVAL;
    return false;
  }
  if (::send(fd, buf.data(), len, MSG_DONTWAIT | MSG_NOSIGNAL) == static_cast<ssize_t>(len)) {
    return true;
  }
  err = errno;
  return false;
}

bool wants(gpio::EdgeSelect select, bool rising) {
  return select == gpio::EdgeSelect::kBoth || (select == gpio::EdgeSelect::kRising) == rising;
}

}  // namespace

SimGpioChip::SimGpioChip(std::string name, std::vector<std::string> lines,
                         drivers::UniqueFd listener)
    : name_(std::move(name)), listener_(std::move(listener)) {
  for (auto& l : lines) lines_.push_back(Line{std::move(l), false, 0});
}

core::Expected<std::unique_ptr<SimGpioChip>> SimGpioChip::open(
    std::string chip_name, std::vector<std::string> line_names) {
  if (chip_name.empty() || chip_name.size() > gpio::kMaxNameLength) {
    return core::make_error(
        core::ErrorCode::kInvalidArgument,
        "simulated GPIO chip name '" + chip_name + "' must have 1 to 63 characters");
  }
  for (const auto& l : line_names) {
    if (l.empty() || l.size() > gpio::kMaxNameLength ||
        std::count(line_names.begin(), line_names.end(), l) != 1) {
      return core::make_error(core::ErrorCode::kInvalidArgument,
                              "simulated GPIO chip '" + chip_name + "': line name '" + l +
                                  "' is empty, longer than 63 characters or given twice");
    }
  }
  auto listener = drivers::listen_local(gpio::user_chip_address(chip_name));
  if (!listener) {
    return core::make_error(listener.error().code, "simulated GPIO chip '" + chip_name +
                                                       "': " + listener.error().message +
                                                       " (is another simulator running?)");
  }
  return std::unique_ptr<SimGpioChip>(
      new SimGpioChip(std::move(chip_name), std::move(line_names), std::move(*listener)));
}

SimGpioChip::~SimGpioChip() {
  stop();
  close_all();
}

void SimGpioChip::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "sim_gpio");
    run();
  });
}

void SimGpioChip::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  close_all();
}

void SimGpioChip::close_all() {
  std::lock_guard lock(mutex_);
  peers_.clear();
  listener_.reset();
}

std::string SimGpioChip::address() const { return gpio::user_chip_address(name_); }

const SimGpioChip::Line* SimGpioChip::find(const std::string& name) const {
  for (const auto& l : lines_) {
    if (l.name == name) return &l;
  }
  return nullptr;
}
SimGpioChip::Line* SimGpioChip::find(const std::string& name) {
  return const_cast<Line*>(std::as_const(*this).find(name));
}

void SimGpioChip::run() {
  using namespace std::chrono_literals;
  std::vector<pollfd> fds;
  std::array<std::uint8_t, gpio::kMaxMessage + 1> buf{};
  while (running_.load()) {
    fds.clear();
    {
      std::lock_guard lock(mutex_);
      if (!listener_.valid()) break;
      fds.push_back({listener_.get(), POLLIN, 0});
      for (const auto& p : peers_) fds.push_back({p->fd.get(), POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), 50) <= 0) continue;
    std::lock_guard lock(mutex_);
    // Only this thread adds or removes peers, so peers_[i] is still fds[i + 1].
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      Peer& peer = *peers_[i - 1];
      for (int budget = 0; budget < 64 && !peer.dead; ++budget) {
        const ssize_t n = ::recv(peer.fd.get(), buf.data(), buf.size(), MSG_DONTWAIT);
        if (n > 0) {
          handle(peer, {buf.data(), static_cast<std::size_t>(n)});
          continue;
        }
        if (n == 0 || (errno != EAGAIN && errno != EINTR)) peer.dead = true;
        break;
      }
    }
    // Hung-up hosts release their lines (outputs keep their values, as gpiolib's do).
    peers_.erase(std::remove_if(peers_.begin(), peers_.end(),
                                [](const std::unique_ptr<Peer>& p) { return p->dead; }),
                 peers_.end());
    if (fds[0].revents & POLLIN) {
      for (;;) {
        const int fd = ::accept4(listener_.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (fd < 0) break;
        auto p = std::make_unique<Peer>();
        p->fd = drivers::UniqueFd(fd);
        peers_.push_back(std::move(p));
      }
    }
    counters_.peers = peers_.size();
  }
}

void SimGpioChip::reply(Peer& peer, const gpio::Message& m) {
  int err = 0;
  if (!send_message(peer.fd.get(), m, err) && err != EAGAIN && err != ENOBUFS) peer.dead = true;
}

void SimGpioChip::refuse(Peer& peer, gpio::LineHandle h, gpio::RequestErrorCode code,
                         const std::string& text) {
  ++counters_.refused;
  const std::string t = text.substr(0, gpio::kMaxErrorText);
  reply(peer, gpio::RequestError{h, code, t});
}

void SimGpioChip::handle(Peer& peer, std::span<const std::uint8_t> bytes) {
  const auto m = gpio::decode(bytes);
  if (!m) {
    ++counters_.bad_messages;
    return;
  }
  if (const auto* hello = std::get_if<gpio::Hello>(&*m)) {
    if (hello->version != gpio::kProtocolVersion) {
      refuse(peer, 0, gpio::RequestErrorCode::kBadRequest,
             "protocol version " + std::to_string(hello->version) + " is not spoken; chip '" +
                 name_ + "' speaks " + std::to_string(gpio::kProtocolVersion));
      peer.dead = true;
      return;
    }
    ++counters_.sessions;
    peer.hello = true;
    peer.consumer = std::string(hello->consumer);
    peer.requests.clear();
    reply(peer,
          gpio::ChipInfo{gpio::kProtocolVersion, static_cast<std::uint16_t>(lines_.size()), name_});
    return;
  }
  if (const auto* set = std::get_if<gpio::SetOutput>(&*m)) {
    for (const auto& r : peer.requests) {
      if (r.handle == set->handle && r.output) {
        lines_[r.line].value = set->value;
        ++counters_.output_sets;
        return;
      }
    }
    ++counters_.bad_messages;  // not an output this host holds (no reply: outputs are unacked)
    return;
  }
  const auto* edges = std::get_if<gpio::RequestEdges>(&*m);
  const auto* output = std::get_if<gpio::RequestOutput>(&*m);
  if (edges == nullptr && output == nullptr) {
    ++counters_.bad_messages;  // chip-to-host messages have no business here
    return;
  }
  const gpio::LineHandle handle = edges ? edges->handle : output->handle;
  const std::string line_name(edges ? edges->line : output->line);
  if (!peer.hello) {
    refuse(peer, handle, gpio::RequestErrorCode::kBadRequest, "send Hello first");
    return;
  }
  const auto it = std::find_if(lines_.begin(), lines_.end(),
                               [&](const Line& l) { return l.name == line_name; });
  if (it == lines_.end()) {
    std::string names;
    for (const auto& l : lines_) names += (names.empty() ? "" : ", ") + l.name;
    refuse(peer, handle, gpio::RequestErrorCode::kUnknownLine,
           "no line of that name on simulated chip '" + name_ + "' (lines: " + names + ")");
    return;
  }
  const auto line = static_cast<std::size_t>(it - lines_.begin());
  for (const auto& r : peer.requests) {
    if (r.handle == handle) {
      refuse(peer, handle, gpio::RequestErrorCode::kBadRequest,
             "handle " + std::to_string(handle) + " is already in use in this session");
      return;
    }
  }
  for (const auto& p : peers_) {
    if (p->dead) continue;
    for (const auto& r : p->requests) {
      if (r.line != line) continue;
      // Several hosts may watch one input; an output has one holder and no watchers.
      if (output != nullptr || r.output || p.get() == &peer) {
        refuse(peer, handle, gpio::RequestErrorCode::kBusy,
               "busy on chip '" + name_ + "': held by '" + p->consumer + "' as " +
                   (r.output ? "an output" : "an input"));
        return;
      }
    }
  }
  Request r;
  r.handle = handle;
  r.line = line;
  r.output = output != nullptr;
  if (edges) r.edge = edges->edge;
  if (output) it->value = output->initial;
  peer.requests.push_back(r);
  ++counters_.requests;
  reply(peer, gpio::RequestOk{handle, static_cast<std::uint32_t>(line)});
}

void SimGpioChip::edge(const std::string& line_name, core::MonoTime at, bool rising) {
  std::lock_guard lock(mutex_);
  Line* line = find(line_name);
  if (line == nullptr || core::to_ns(at) < 0) return;
  const auto index = static_cast<std::size_t>(line - lines_.data());
  ++counters_.edges;
  const bool lose = line->lose_next > 0;
  if (lose) --line->lose_next;
  for (auto& p : peers_) {
    if (p->dead) continue;
    for (auto& r : p->requests) {
      if (r.line != index || r.output || !wants(r.edge, rising)) continue;
      ++r.seq;
      if (lose) {
        ++counters_.events_lost;
        continue;
      }
      int err = 0;
      if (send_message(p->fd.get(), gpio::EdgeEvent{r.handle, rising, r.seq, core::to_ns(at)},
                       err)) {
        ++counters_.events_sent;
      } else if (err == EAGAIN || err == ENOBUFS) {
        ++counters_.events_dropped;
      } else {
        p->dead = true;  // removed by the server thread
      }
    }
  }
}

void SimGpioChip::lose_next_edges(const std::string& line, unsigned count) {
  std::lock_guard lock(mutex_);
  if (Line* l = find(line)) l->lose_next += count;
}

bool SimGpioChip::output(const std::string& line) const {
  std::lock_guard lock(mutex_);
  const Line* l = find(line);
  return l != nullptr && l->value;
}

std::size_t SimGpioChip::holders(const std::string& line) const {
  std::lock_guard lock(mutex_);
  const Line* l = find(line);
  if (l == nullptr) return 0;
  const auto index = static_cast<std::size_t>(l - lines_.data());
  std::size_t n = 0;
  for (const auto& p : peers_) {
    if (p->dead) continue;
    n += static_cast<std::size_t>(std::count_if(p->requests.begin(), p->requests.end(),
                                                [&](const Request& r) { return r.line == index; }));
  }
  return n;
}

SimGpioChip::Counters SimGpioChip::counters() const {
  std::lock_guard lock(mutex_);
  Counters c = counters_;
  c.peers = static_cast<std::size_t>(
      std::count_if(peers_.begin(), peers_.end(), [](const auto& p) { return !p->dead; }));
  return c;
}

}  // namespace yawscan::sim
