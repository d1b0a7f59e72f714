// Shared pieces of the point-stream commands (see stream_common.hpp).
#include "stream_common.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace yawscan::tools {

namespace ws = drivers::stream;

namespace {
volatile std::sig_atomic_t g_stop = 0;
}

void add_stream_target_options(CLI::App* c, StreamTarget& t) {
  auto* host = c->add_option("--host", t.host, "the daemon's stream address (stream.bind)")
                   ->capture_default_str();
  auto* port = c->add_option("--port", t.port, "the daemon's stream port (stream.port)")
                   ->capture_default_str()
                   ->check(CLI::Range(1, 65535));
  c->add_option("--stream", t.stream, "HOST:PORT instead of --host and --port")
      ->excludes(host)
      ->excludes(port);
  c->add_option("--frame", t.frame, "sensor: (r, theta, phi, i); world: (x, y, z, i)")
      ->capture_default_str()
      ->check(CLI::IsMember({"sensor", "world"}));
  c->add_option("--decimation", t.decimation, "keep every N-th point of each block (1..1000)")
      ->capture_default_str()
      ->check(CLI::Range(1, static_cast<int>(ws::kMaxDecimation)));
}

core::Expected<ws::ClientOptions> stream_client_options(const StreamTarget& t) {
  ws::ClientOptions o;
  if (!t.stream.empty()) {
    auto e = ws::parse_endpoint(t.stream);
    if (!e) return tl::unexpected(e.error());
    o.server = *e;
  } else {
    o.server = ws::Endpoint{t.host, static_cast<std::uint16_t>(t.port)};
  }
  o.subscribe.frame = t.frame == "world" ? ws::Frame::kWorld : ws::Frame::kSensor;
  o.subscribe.decimation = static_cast<std::uint16_t>(t.decimation);
  return o;
}

void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop = 1; };
  ::sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

ProgressLine::ProgressLine(core::MonoTime start)
    : tty_(::isatty(STDERR_FILENO) == 1), last_(start) {}

bool ProgressLine::due(core::MonoTime now) const {
  return now - last_ >= (tty_ ? std::chrono::milliseconds(250) : std::chrono::seconds(1));
}

void ProgressLine::show(core::MonoTime now, const std::string& text) {
  if (!due(now)) return;
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", text.c_str());  // the rest of the old line erased
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
  shown_ = true;
  last_ = now;
}

void ProgressLine::end() {
  if (tty_ && shown_) std::fputc('\n', stderr);
  shown_ = false;
}

core::Nanos seconds(double s) {
  return std::chrono::duration_cast<core::Nanos>(std::chrono::duration<double>(s));
}

}  // namespace yawscan::tools
