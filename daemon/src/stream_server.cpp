// StreamServer (see header): the thread's loop, the clients' queues and the encoding of blocks.
#include "yawscan/daemon/stream_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <cerrno>
#include <cstring>
#include <thread>
#include <unordered_map>
#include <vector>

#include "stream_fanout.hpp"
#include "yawscan/core/latency_histogram.hpp"
#include "yawscan/daemon/daemon.hpp"
#include "yawscan/daemon/rt/thread_setup.hpp"
#include "yawscan/daemon/scanner_setup.hpp"
#include "yawscan/drivers/clock.hpp"

namespace yawscan::daemon {

namespace ws = drivers::stream;
using core::ErrorCode;
using drivers::UniqueFd;

nlohmann::json stream_description(const config::YawscanConfig& c) {
  const std::string variant(config::name_of(config::kLmsVariantNames, c.lms.variant));
  const std::size_t x = variant.find('x');
  const config::ScannerConfig& s = c.scanner;
  return {
      {"daemon", version()},
      {"sensor",
       {{"model", "LMS291"},
        {"variant", variant},
        {"fov_deg", std::stod(variant.substr(0, x))},
        {"resolution_deg", std::stod(variant.substr(x + 1))},
        {"line_rate_hz", lms_line_rate_hz(c.lms.variant)},
        {"max_range_m", s.max_range_m}}},
      {"pattern",
       {{"name", config::name_of(config::kScanPatternNames, s.pattern)},
        {"drive_step_deg", s.drive_step_deg},
        {"drive_speed_deg_s", scanning_speed_deg_s(c)}}},
      {"mount",
       {{"drive_x_m", s.drive_x_m},
        {"drive_y_m", s.drive_y_m},
        {"drive_z_m", s.drive_z_m},
        {"drive_yaw_deg", s.drive_yaw_deg},
        {"axis_roll_deg", s.axis_roll_deg},
        {"axis_pitch_deg", s.axis_pitch_deg},
        {"lms_x_m", s.lms_x_m},
        {"lms_y_m", s.lms_y_m},
        {"lms_z_m", s.lms_z_m},
        {"range_bias_m", s.range_bias_m},
        {"zero_offset_deg", c.scan_drive.zero_offset_deg}}},
      {"frames", {"sensor", "world"}},
      {"clock", "CLOCK_MONOTONIC"},
  };
}

namespace {

using stream_detail::Client;
using stream_detail::control_message;
using stream_detail::MessageRef;
using stream_detail::View;

constexpr std::uint64_t kListenId = 1, kWakeId = 2, kBellId = 3;  // epoll ids below clients'
constexpr std::size_t kRingBatch = 8192;  // items per turn: the clients are served in between

tl::unexpected<core::Error> sys_error(const std::string& what) {
  return core::make_error(errno == EACCES ? ErrorCode::kPermission : ErrorCode::kIo,
                          what + ": " + std::strerror(errno));
}

std::string peer_name(const sockaddr_storage& a) {
  char host[INET6_ADDRSTRLEN] = "?";
  std::uint16_t port = 0;
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, host, sizeof host);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof host);
    port = ntohs(v6->sin6_port);
  }
  return ws::Endpoint{host, port}.to_string();
}

}  // namespace

// The server thread's state and steps.
struct StreamServer::Impl {
  explicit Impl(StreamServer& server) : s(server), cfg(server.config_), n(server.counters_) {}

  void accept_clients(core::MonoTime now);
  bool read_client(Client& c, core::MonoTime now);  // false: the peer is gone
  void take_ring(core::MonoTime now);
  void send_block(const StreamMarker* line_end, core::MonoTime now);
  void send_marker(StreamItem::Kind kind, const StreamMarker& m, core::MonoTime now);
  void serve(core::MonoTime now);  // status messages, sends, timeouts, closes
  void flush(Client& c, core::MonoTime now, bool& alive);
  void close(std::uint64_t id, const char* why);
  void snapshot(core::MonoTime now);
  void queue(Client& c, const MessageRef& m, core::MonoTime now) {
    if (stream_detail::queue_data(c, m, static_cast<std::size_t>(cfg.client_queue_blocks), now, iov,
                                  sent_bytes)) {
      n.dropped_blocks.fetch_add(1, std::memory_order_relaxed);
    }
  }

  StreamServer& s;
  const config::StreamConfig& cfg;
  Counters& n;
  drivers::UniqueFd epoll;
  std::unordered_map<std::uint64_t, std::unique_ptr<Client>> clients;
  std::uint64_t next_id = 16;
  stream_detail::BlockCutter block;
  std::uint64_t seq = 0;  // of data messages, shared by all clients
  std::vector<iovec> iov;
  std::uint64_t sent_bytes = 0;
  core::MonoTime next_snapshot{};
  // Telegram's last byte -> the block handed to every client's socket (or queue): the daemon's
  // part of the latency a client sees.
  std::vector<std::int64_t> cut_received;                       // blocks cut this turn
  core::LatencyHistogram latency{core::Nanos{10'000}, 10'000};  // 10 us bins up to 100 ms
};

core::Expected<std::unique_ptr<StreamServer>> StreamServer::open(const config::StreamConfig& config,
                                                                 nlohmann::json description) {
  sockaddr_storage addr{};
  socklen_t len = 0;
  const bool v6 = config.bind.find(':') != std::string::npos;
  if (v6) {
    auto* a = reinterpret_cast<sockaddr_in6*>(&addr);
    a->sin6_family = AF_INET6;
    a->sin6_port = htons(static_cast<std::uint16_t>(config.port));
    if (::inet_pton(AF_INET6, config.bind.c_str(), &a->sin6_addr) != 1)
      return core::make_error(ErrorCode::kInvalidArgument, "stream.bind: bad address");
    len = sizeof(sockaddr_in6);
  } else {
    auto* a = reinterpret_cast<sockaddr_in*>(&addr);
    a->sin_family = AF_INET;
    a->sin_port = htons(static_cast<std::uint16_t>(config.port));
    if (::inet_pton(AF_INET, config.bind.c_str(), &a->sin_addr) != 1)
      return core::make_error(ErrorCode::kInvalidArgument, "stream.bind: bad address");
    len = sizeof(sockaddr_in);
  }
  UniqueFd fd(::socket(addr.ss_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) return sys_error("socket");
  const int one = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const std::string where =
      ws::Endpoint{config.bind, static_cast<std::uint16_t>(config.port)}.to_string();
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
    const bool busy = errno == EADDRINUSE;
    auto e = sys_error("cannot listen on " + where);
    if (busy) e.value().message += " (another yawscand, or change stream.port)";
    return e;
  }
  if (::listen(fd.get(), 64) != 0) return sys_error("listen on " + where);
  sockaddr_storage bound{};
  socklen_t bound_len = sizeof bound;
  ::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&bound), &bound_len);
  ws::Endpoint endpoint{config.bind, 0};
  endpoint.port =
      ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<const sockaddr_in6*>(&bound)->sin6_port
                                        : reinterpret_cast<const sockaddr_in*>(&bound)->sin_port);
  auto server = std::unique_ptr<StreamServer>(
      new StreamServer(config, std::move(fd), endpoint, std::move(description)));
  if (!server->wake_fd_.valid() || server->bell_.fd() < 0) return sys_error("eventfd");
  if (!server->impl_->epoll.valid()) return sys_error("epoll_create1");
  return server;
}

StreamServer::StreamServer(const config::StreamConfig& config, UniqueFd listen_fd,
                           drivers::stream::Endpoint endpoint, nlohmann::json description)
    : config_(config),
      listen_fd_(std::move(listen_fd)),
      endpoint_(std::move(endpoint)),
      ring_(static_cast<std::size_t>(config.ring_capacity)),
      wake_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)),
      impl_(std::make_unique<Impl>(*this)),
      description_(description.dump()) {
  impl_->epoll = UniqueFd(::epoll_create1(EPOLL_CLOEXEC));
  for (const auto& [fd, id] :
       {std::pair{listen_fd_.get(), kListenId}, std::pair{wake_fd_.get(), kWakeId},
        std::pair{bell_.fd(), kBellId}}) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = id;
    ::epoll_ctl(impl_->epoll.get(), EPOLL_CTL_ADD, fd, &ev);
  }
}

StreamServer::~StreamServer() { stop(); }

core::Expected<std::unique_ptr<StreamServer>> serve_offline(
    const config::StreamConfig& base, const std::string& serve, nlohmann::json description,
    int wait_clients, std::chrono::seconds wait_timeout,
    const std::function<void(const std::string&)>& on_listening) {
  const std::size_t colon = serve.rfind(':');
  config::StreamConfig sc = base;
  sc.priority = 0;  // an offline tool: normal scheduling
  std::string host = colon == std::string::npos ? "" : serve.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
  sc.bind = host.empty() ? "127.0.0.1" : host;
  try {
    sc.port = std::stoi(serve.substr(colon == std::string::npos ? 0 : colon + 1));
  } catch (const std::exception&) {
    sc.port = -1;
  }
  if (sc.port < 0 || sc.port > 65535 || config::IpAddress{}(sc.bind)) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "'" + serve + "' is not HOST:PORT with a numeric address");
  }
  auto server = StreamServer::open(sc, std::move(description));
  if (!server) return tl::unexpected(server.error());
  (*server)->start();
  if (on_listening) on_listening((*server)->endpoint().to_string());
  const core::MonoTime until = drivers::mono_now() + wait_timeout;
  while ((*server)->subscribed_clients() < static_cast<std::uint32_t>(wait_clients)) {
    if (drivers::mono_now() > until) {
      return core::make_error(core::ErrorCode::kTimeout,
                              std::to_string(wait_clients) +
                                  " stream clients did not subscribe within " +
                                  std::to_string(wait_timeout.count()) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return server;
}

void StreamServer::wait_for_room() {
  const std::uint64_t half_queue = std::uint64_t(std::max(1, config_.client_queue_blocks / 2));
  while (running_.load(std::memory_order_relaxed) &&
         (ring_.size_approx() > ring_.capacity() / 2 ||
          counters_.queued.load(std::memory_order_relaxed) > half_queue)) {
    bell_.ring();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void StreamServer::finish(std::chrono::milliseconds timeout) {
  const core::MonoTime until = drivers::mono_now() + timeout;
  while (!drained() && drivers::mono_now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  stop();
}

void StreamServer::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    (void)set_thread_name("streamer");
    if (config_.priority > 0) {  // above the clients and the rest, below the hard-timed threads
      if (auto ok = set_fifo_priority_if_permitted(config_.priority); ok) {
        realtime_.store(true, std::memory_order_relaxed);
      } else {
        spdlog::warn("stream: SCHED_FIFO {} refused ({}); the streamer runs with normal scheduling",
                     config_.priority, ok.error().message);
      }
    }
    run();
  });
}

void StreamServer::stop() {
  if (!running_.exchange(false)) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_.get(), &one, sizeof one);
  if (thread_.joinable()) thread_.join();
}

void StreamServer::set_description(nlohmann::json description) {
  std::lock_guard lock(description_mutex_);
  description_ = description.dump();
}

void StreamServer::Impl::flush(Client& c, core::MonoTime now, bool& alive) {
  sent_bytes += stream_detail::flush(c, now, alive, iov);
  const bool want = alive && !c.out.empty();
  if (c.writable_wanted == want) return;
  epoll_event ev{};
  ev.events = EPOLLIN | (want ? EPOLLOUT : 0u);
  ev.data.u64 = c.id;
  ::epoll_ctl(epoll.get(), EPOLL_CTL_MOD, c.fd.get(), &ev);
  c.writable_wanted = want;
}

void StreamServer::Impl::close(std::uint64_t id, const char* why) {
  auto it = clients.find(id);
  if (it == clients.end()) return;
  const Client& c = *it->second;
  spdlog::debug("stream: {} closed ({}; {} sent, {} dropped)", c.peer, why, c.sent, c.dropped);
  ::epoll_ctl(epoll.get(), EPOLL_CTL_DEL, c.fd.get(), nullptr);
  if (c.subscribed) n.subscribed.fetch_sub(1, std::memory_order_relaxed);
  clients.erase(it);
  n.closed.fetch_add(1, std::memory_order_relaxed);
  n.clients.store(static_cast<std::uint32_t>(clients.size()), std::memory_order_relaxed);
}

void StreamServer::Impl::accept_clients(core::MonoTime now) {
  for (;;) {
    sockaddr_storage peer{};
    socklen_t len = sizeof peer;
    drivers::UniqueFd fd(::accept4(s.listen_fd_.get(), reinterpret_cast<sockaddr*>(&peer), &len,
                                   SOCK_CLOEXEC | SOCK_NONBLOCK));
    if (!fd.valid()) return;
    if (clients.size() >= static_cast<std::size_t>(cfg.max_clients)) {
      std::vector<std::uint8_t> bytes;
      ws::encode(bytes, ws::ErrorMsg{ws::ErrorCode::kTooManyClients,
                                     "too many clients (stream.max_clients = " +
                                         std::to_string(cfg.max_clients) + ")"});
      [[maybe_unused]] const ssize_t sent =
          ::send(fd.get(), bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      n.refused.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (cfg.send_buffer_kib > 0) {
      const int bytes = cfg.send_buffer_kib * 1024;
      ::setsockopt(fd.get(), SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
    }
    auto c = std::make_unique<Client>();
    c->id = next_id++;
    c->fd = std::move(fd);
    c->peer = peer_name(peer);
    c->connected = c->progress = now;
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = c->id;
    ::epoll_ctl(epoll.get(), EPOLL_CTL_ADD, c->fd.get(), &ev);
    ws::Hello hello;
    hello.server_time_ns = core::to_ns(now);
    hello.max_block_points = static_cast<std::uint32_t>(ws::kMaxBlockPoints);
    {
      std::lock_guard lock(s.description_mutex_);
      hello.description = s.description_;
      c->out.push_back(control_message(hello));
    }
    bool alive = true;
    flush(*c, now, alive);
    spdlog::debug("stream: {} connected", c->peer);
    clients.emplace(c->id, std::move(c));
    n.accepted.fetch_add(1, std::memory_order_relaxed);
    n.clients.store(static_cast<std::uint32_t>(clients.size()), std::memory_order_relaxed);
  }
}

bool StreamServer::Impl::read_client(Client& c, core::MonoTime now) {
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t got = ::recv(c.fd.get(), buf, sizeof buf, 0);
    if (got == 0) return false;
    if (got < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    if (c.closing) continue;  // what it sends now does not matter
    c.framer.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(got)));
    for (;;) {
      auto m = c.framer.next();
      if (!m) {
        n.malformed.fetch_add(1, std::memory_order_relaxed);
        stream_detail::queue_error(c, ws::ErrorCode::kBadMessage, m.error().message, now);
        break;
      }
      if (m->empty()) break;
      auto d = ws::decode(*m);
      const ws::Subscribe* sub = d ? std::get_if<ws::Subscribe>(&d->message) : nullptr;
      if (sub == nullptr) {  // the stream is read-only: a subscription is all a client may say
        n.malformed.fetch_add(1, std::memory_order_relaxed);
        stream_detail::queue_error(c, ws::ErrorCode::kBadMessage,
                                   d ? "clients may only send subscriptions (got " +
                                           std::string(ws::to_string(d->type)) + ")"
                                     : "malformed subscription: " + d.error().message,
                                   now);
        break;
      }
      if (sub->version_major != ws::kVersionMajor) {
        stream_detail::queue_error(
            c, ws::ErrorCode::kBadVersion,
            "this server speaks stream protocol " + std::to_string(ws::kVersionMajor), now);
        break;
      }
      if (!c.subscribed) n.subscribed.fetch_add(1, std::memory_order_relaxed);
      c.subscribed = true;
      c.sub = *sub;
      c.next_status = now;
    }
  }
}

void StreamServer::Impl::send_block(const StreamMarker* line_end, core::MonoTime now) {
  if (block.empty()) return;
  ws::PointsHeader h;
  h.seq = seq++;
  h.base_time_ns = block.base_time_ns();
  if (line_end != nullptr) {
    h.received_ns = line_end->received_ns;
    if (h.received_ns > 0) cut_received.push_back(h.received_ns);
    h.scan = line_end->scan;
    h.line = line_end->line;
  }
  for (auto& [id, c] : clients) {
    if (c->subscribed && !c->closing)
      queue(*c, block.message(View{c->sub.frame, c->sub.decimation}, h), now);
  }
  block.clear();
  n.blocks.fetch_add(1, std::memory_order_relaxed);
  n.encodings.store(block.encodings(), std::memory_order_relaxed);
}

void StreamServer::Impl::send_marker(StreamItem::Kind kind, const StreamMarker& m,
                                     core::MonoTime now) {
  ws::ScanMarker w;
  w.seq = seq++;
  w.time_ns = m.time_ns;
  w.scan = m.scan;
  w.points = m.points;
  const auto d = [](float v) { return static_cast<double>(v); };
  w.pose = ws::Pose{d(m.qw), d(m.qx), d(m.qy), d(m.qz), d(m.tx), d(m.ty), d(m.tz)};
  auto msg = std::make_shared<stream_detail::Message>();
  msg->data = true;
  msg->seq = w.seq;
  ws::encode(msg->bytes,
             kind == StreamItem::Kind::kScanStart ? ws::MsgType::kScanStart : ws::MsgType::kScanEnd,
             w);
  for (auto& [id, c] : clients) {
    if (c->subscribed && !c->closing && (c->sub.flags & ws::kWantMarkers)) queue(*c, msg, now);
  }
  n.markers.fetch_add(1, std::memory_order_relaxed);
}

void StreamServer::Impl::take_ring(core::MonoTime now) {
  StreamItem item;
  std::uint64_t points = 0;
  for (std::size_t i = 0; i < kRingBatch && s.ring_.try_pop(item); ++i) {
    switch (item.kind) {
      case StreamItem::Kind::kPoint:
        block.add(item.point);
        ++points;
        if (block.full()) send_block(nullptr, now);  // line ends lost: cut anyway
        break;
      case StreamItem::Kind::kLineEnd:
        send_block(&item.marker, now);
        break;
      case StreamItem::Kind::kScanStart:
      case StreamItem::Kind::kScanEnd:
        send_block(nullptr, now);
        send_marker(item.kind, item.marker, now);
        break;
    }
  }
  n.points_in.fetch_add(points, std::memory_order_relaxed);
}

void StreamServer::Impl::serve(core::MonoTime now) {
  const auto status_period = std::chrono::milliseconds(cfg.status_period_ms);
  const auto subscribe_timeout = std::chrono::milliseconds(cfg.subscribe_timeout_ms);
  const auto idle_timeout = std::chrono::seconds(cfg.idle_timeout_s);
  std::vector<std::uint64_t> gone;
  std::uint64_t queued = 0;
  for (auto& [id, cp] : clients) {
    Client& c = *cp;
    if (c.subscribed && !c.closing && (c.sub.flags & ws::kWantStatus) && now >= c.next_status) {
      ws::Status st;
      st.server_time_ns = core::to_ns(now);
      st.points_in = n.points_in.load(std::memory_order_relaxed);
      st.ring_dropped = s.ring_.counters().dropped;
      st.sent = c.sent;
      st.dropped = c.dropped;
      st.queued = static_cast<std::uint32_t>(c.data_queued);
      st.queue_capacity = static_cast<std::uint32_t>(cfg.client_queue_blocks);
      st.clients = static_cast<std::uint32_t>(clients.size());
      c.out.push_back(control_message(st));
      c.next_status = now + status_period;
    }
    bool alive = true;
    if (!c.out.empty()) flush(c, now, alive);
    queued += c.out.size();
    if (!alive || (c.closing && (c.out.empty() || now >= c.close_by))) {
      gone.push_back(id);
    } else if (!c.subscribed && now - c.connected >= subscribe_timeout) {
      n.idle.fetch_add(1, std::memory_order_relaxed);
      stream_detail::queue_error(
          c, ws::ErrorCode::kIdle,
          "no subscription within " + std::to_string(cfg.subscribe_timeout_ms) + " ms", now);
    } else if (cfg.idle_timeout_s > 0 && !c.out.empty() && now - c.progress >= idle_timeout) {
      n.idle.fetch_add(1, std::memory_order_relaxed);
      stream_detail::queue_error(c, ws::ErrorCode::kIdle,
                                 "read nothing for " + std::to_string(cfg.idle_timeout_s) + " s",
                                 now);
    }
  }
  for (const std::uint64_t id : gone) close(id, "gone");
  n.queued.store(queued, std::memory_order_relaxed);
  n.bytes_sent.fetch_add(sent_bytes, std::memory_order_relaxed);
  sent_bytes = 0;
  if (now >= next_snapshot) {
    snapshot(now);
    next_snapshot = now + std::chrono::milliseconds(500);
  }
}

void StreamServer::Impl::snapshot(core::MonoTime now) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [id, c] : clients) {
    list.push_back({{"peer", c->peer},
                    {"subscribed", c->subscribed},
                    {"frame", ws::to_string(c->sub.frame)},
                    {"decimation", c->sub.decimation},
                    {"connected_s", core::to_seconds(now - c->connected)},
                    {"sent", c->sent},
                    {"dropped", c->dropped},
                    {"gaps", c->gaps},
                    {"queued", c->data_queued},
                    {"bytes", c->bytes}});
  }
  const core::LatencySummary l = latency.summary();
  std::lock_guard lock(s.clients_mutex_);
  s.clients_status_ = std::move(list);
  s.latency_status_ = {{"count", l.count},
                       {"p50", static_cast<double>(l.p50.count()) / 1e6},
                       {"p99", static_cast<double>(l.p99.count()) / 1e6},
                       {"max", static_cast<double>(l.max.count()) / 1e6}};
}

void StreamServer::run() {
  Impl& m = *impl_;
  std::vector<epoll_event> events(64);
  bool rung = false;
  while (running_.load(std::memory_order_acquire)) {
    if (rung) bell_.clear();
    rung = false;
    m.take_ring(drivers::mono_now());
    m.serve(drivers::mono_now());
    if (!m.cut_received.empty()) {
      const std::int64_t sent = core::to_ns(drivers::mono_now());
      for (const std::int64_t r : m.cut_received) m.latency.record(core::Nanos{sent - r});
      m.cut_received.clear();
    }
    bell_.arm();
    if (ring_.size_approx() > 0) continue;  // pushed before the bell was armed
    const int got =
        ::epoll_wait(m.epoll.get(), events.data(), static_cast<int>(events.size()), 100);
    if (got < 0 && errno != EINTR) {
      spdlog::error("stream: epoll_wait: {}", std::strerror(errno));
      break;
    }
    const core::MonoTime now = drivers::mono_now();
    for (std::size_t i = 0; i < static_cast<std::size_t>(std::max(got, 0)); ++i) {
      const std::uint64_t id = events[i].data.u64;
      if (id == kListenId) {
        m.accept_clients(now);
      } else if (id == kBellId) {
        rung = true;  // the ring is read at the top of the loop
      } else if (auto it = m.clients.find(id); it != m.clients.end()) {
        Client& c = *it->second;
        bool alive = true;
        if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) alive = m.read_client(c, now);
        if (alive && (events[i].events & EPOLLOUT)) m.flush(c, now, alive);
        if (!alive) m.close(id, "disconnected");
      }  // kWakeId: stop(); running_ is checked at the top of the loop
    }
  }
  // Shutting down: what the ring still holds, then a last word to every client.
  const core::MonoTime now = drivers::mono_now();
  while (ring_.size_approx() > 0) m.take_ring(now);
  for (auto& [id, c] : m.clients) {
    c->out.push_back(control_message(ws::ErrorMsg{ws::ErrorCode::kShuttingDown, "yawscand stops"}));
    bool alive = true;
    m.flush(*c, now, alive);
  }
  while (!m.clients.empty()) m.close(m.clients.begin()->first, "server stops");
  m.snapshot(now);
}

nlohmann::json StreamServer::status() const {
  const auto& c = counters_;
  nlohmann::json clients, latency;
  {
    std::lock_guard lock(clients_mutex_);
    clients = clients_status_;
    latency = latency_status_;
  }
  return {{"address", endpoint_.to_string()},
          {"clients", c.clients.load()},
          {"subscribed", c.subscribed.load()},
          {"max_clients", config_.max_clients},
          {"accepted", c.accepted.load()},
          {"refused", c.refused.load()},
          {"closed", c.closed.load()},
          {"malformed", c.malformed.load()},
          {"idle_closed", c.idle.load()},
          {"points_in", c.points_in.load()},
          {"blocks", c.blocks.load()},
          {"markers", c.markers.load()},
          {"encodings", c.encodings.load()},
          {"bytes_sent", c.bytes_sent.load()},
          {"dropped_blocks", c.dropped_blocks.load()},
          {"bell_writes", bell_.writes()},
          {"policy", realtime_.load() ? "fifo" : "other"},
          {"priority", realtime_.load() ? config_.priority : 0},
          {"latency_ms", latency},
          {"client_list", clients}};
}

}  // namespace yawscan::daemon
