// The point-stream server over real loopback TCP sockets: what clients receive in both frames,
// decimation, the slow-client policy (its oldest blocks dropped and a gap message, the others
// untouched), refusals, limits, timeouts and connect/disconnect cycles.
#include "yawscan/daemon/stream_server.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"

namespace yawscan::daemon {
namespace {

namespace ws = drivers::stream;
using namespace std::chrono_literals;

constexpr std::size_t kBeams = 181;

config::StreamConfig test_config() {
  config::StreamConfig c;
  c.port = 0;
  c.client_queue_blocks = 64;
  c.status_period_ms = 100;
  return c;
}

// Waits (up to 20 s) for a condition the server reaches on its own thread.
template <class F>
bool eventually(F condition) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

StreamPoint point(std::uint32_t line, std::uint16_t beam) {
  StreamPoint p;
  p.time_ns = 1'000'000'000 + std::int64_t{line} * 13'333'333 + beam * 37'000;
  p.range_m = 1.0f + static_cast<float>(beam) * 0.01f;
  p.theta_rad = static_cast<float>(line) * 0.0174533f;
  p.phi_rad = static_cast<float>(beam) * 0.0174533f;
  p.intensity = 0.5f;
  p.x = static_cast<float>(line);
  p.y = static_cast<float>(beam);
  p.z = -1.0f;
  p.beam = beam;
  return p;
}

class StreamServerTest : public ::testing::Test {
 protected:
  void open(config::StreamConfig c = test_config()) {
    auto s = StreamServer::open(c, {{"sensor", {{"model", "LMS291"}}}});
    ASSERT_TRUE(s) << s.error().message;
    server_ = std::move(*s);
    server_->start();
  }
  ws::ClientOptions options(ws::Frame frame, std::uint16_t decimation = 1) {
    ws::ClientOptions o;
    o.server = server_->endpoint();
    o.subscribe.frame = frame;
    o.subscribe.decimation = decimation;
    return o;
  }
  // Pushes lines [first, first + n) of scan 0 as the assembler does, waiting when the ring fills.
  void push_lines(std::uint32_t first, std::uint32_t n) {
    for (std::uint32_t line = first; line < first + n; ++line) {
      for (std::uint16_t b = 0; b < kBeams; ++b) push(StreamItem::of(point(line, b)));
      StreamMarker end;
      end.received_ns = core::to_ns(drivers::mono_now());
      end.line = line;
      end.points = kBeams;
      push(StreamItem::of(StreamItem::Kind::kLineEnd, end));
      server_->bell().ring();
    }
  }
  void push(const StreamItem& item) {
    while (!server_->ring().try_push(item)) std::this_thread::sleep_for(100us);
  }
  void push_marker(StreamItem::Kind kind, std::uint32_t points) {
    StreamMarker m;
    m.points = points;
    m.tx = 2.5f;
    push(StreamItem::of(kind, m));
    server_->bell().ring();
  }

  std::unique_ptr<StreamServer> server_;
};

struct Received {
  std::vector<ws::MsgType> types;
  std::size_t points = 0, blocks = 0, missed = 0, gaps = 0;
  std::vector<std::uint64_t> seqs;
  std::vector<ws::WirePoint> first_block;
  ws::PointsHeader first_header;
  std::uint32_t scan_end_points = 0;
};

// Reads until `blocks` points blocks (or the stream goes quiet for 3 s).
Received read_blocks(ws::StreamClient& c, std::size_t blocks,
                     std::atomic<std::size_t>* progress = nullptr) {
  Received r;
  while (r.blocks + r.missed < blocks) {
    auto m = c.next(3s);
    if (!m || !*m) break;
    if ((*m)->type != ws::MsgType::kStatus) r.types.push_back((*m)->type);
    if (const auto* p = std::get_if<ws::Points>(&(*m)->message)) {
      if (r.blocks == 0) {
        r.first_header = p->header;
        for (std::size_t i = 0; i < p->count(); ++i) r.first_block.push_back(p->point(i));
      }
      ++r.blocks;
      r.points += p->count();
      r.seqs.push_back(p->header.seq);
      if (progress != nullptr) progress->store(r.blocks);
    } else if (const auto* g = std::get_if<ws::Gap>(&(*m)->message)) {
      ++r.gaps;
      r.missed += g->missed;
    } else if (const auto* s = std::get_if<ws::ScanMarker>(&(*m)->message)) {
      if ((*m)->type == ws::MsgType::kScanEnd) r.scan_end_points = s->points;
    }
  }
  return r;
}

TEST_F(StreamServerTest, ClientsGetEveryLineInTheirFrameWithScanMarkers) {
  open();
  auto sensor = ws::StreamClient::connect(options(ws::Frame::kSensor));
  auto world = ws::StreamClient::connect(options(ws::Frame::kWorld));
  ASSERT_TRUE(sensor) << sensor.error().message;
  ASSERT_TRUE(world) << world.error().message;
  EXPECT_NE(sensor->description().find("LMS291"), std::string::npos);
  ASSERT_TRUE(eventually([&] { return server_->subscribed_clients() == 2; }));
  push_marker(StreamItem::Kind::kScanStart, 0);
  push_lines(0, 20);
  push_marker(StreamItem::Kind::kScanEnd, 20 * kBeams);

  for (auto* c : {&*sensor, &*world}) {
    const Received r = read_blocks(*c, 20);
    EXPECT_EQ(r.blocks, 20u);
    EXPECT_EQ(r.points, 20 * kBeams);
    EXPECT_EQ(r.gaps, 0u);
    for (std::size_t i = 1; i < r.seqs.size(); ++i) EXPECT_EQ(r.seqs[i], r.seqs[i - 1] + 1);
    ASSERT_EQ(r.first_block.size(), kBeams);
    EXPECT_EQ(r.first_header.base_time_ns, point(0, 0).time_ns);
    EXPECT_EQ(r.first_header.line, 0u);
    EXPECT_GT(r.first_header.received_ns, 0);
    EXPECT_EQ(r.first_block[10].dt_ns, 10u * 37'000);
    const StreamPoint p = point(0, 10);
    if (c == &*sensor) {
      EXPECT_EQ(r.first_block[10].a, p.range_m);
      EXPECT_EQ(r.first_block[10].c, p.phi_rad);
    } else {
      EXPECT_EQ(r.first_block[10].b, p.y);
      EXPECT_EQ(r.first_block[10].c, p.z);
    }
    EXPECT_EQ(r.types.front(), ws::MsgType::kScanStart);
    auto more = c->next(5s);  // the scan's end follows its last line
    while (more && *more && (*more)->type == ws::MsgType::kStatus) more = c->next(5s);
    ASSERT_TRUE(more && *more);
    ASSERT_EQ((*more)->type, ws::MsgType::kScanEnd);
    EXPECT_EQ(std::get<ws::ScanMarker>((*more)->message).points, 20 * kBeams);
    EXPECT_EQ(std::get<ws::ScanMarker>((*more)->message).pose.tx, 2.5);
  }
  EXPECT_EQ(server_->status()["points_in"], 20 * kBeams);
}

TEST_F(StreamServerTest, DecimationKeepsEveryNthPointOfEachLine) {
  open();
  auto c = ws::StreamClient::connect(options(ws::Frame::kSensor, 4));
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_TRUE(eventually([&] { return server_->subscribed_clients() == 1; }));
  push_lines(0, 5);
  const Received r = read_blocks(*c, 5);
  EXPECT_EQ(r.blocks, 5u);
  EXPECT_EQ(r.points, 5u * 46);  // beams 0, 4, ..., 180
  EXPECT_EQ(r.first_header.decimation, 4);
  ASSERT_EQ(r.first_block.size(), 46u);
  EXPECT_EQ(r.first_block[1].dt_ns, 4u * 37'000);
}

TEST_F(StreamServerTest, ASlowClientLosesItsOldestBlocksAndIsToldTheOthersLoseNothing) {
  config::StreamConfig cfg = test_config();
  cfg.client_queue_blocks = 16;
  cfg.send_buffer_kib = 4;
  open(cfg);
  ws::ClientOptions slow_options = options(ws::Frame::kSensor);
  slow_options.receive_buffer_bytes = 4096;
  slow_options.subscribe.flags = 0;  // data only
  auto slow = ws::StreamClient::connect(slow_options);
  auto fast = ws::StreamClient::connect(options(ws::Frame::kWorld));
  ASSERT_TRUE(slow && fast);
  ASSERT_TRUE(eventually([&] { return server_->subscribed_clients() == 2; }));
  constexpr std::uint32_t kLines = 600;  // ~2.2 MB for each client
  Received fast_got;
  std::atomic<std::size_t> fast_blocks{0};
  std::thread reader([&] { fast_got = read_blocks(*fast, kLines, &fast_blocks); });
  for (std::uint32_t line = 0; line < kLines; line += 10) {
    // The fast client keeps up: each ten lines go out once it is within two lines of the last
    // ten, so that at most 12 blocks wait for it, fewer than its queue holds however the machine
    // schedules its reader (8 behind plus ten more could overflow the 16 of the queue and the
    // 4 KiB socket: the test lost a block that way on a loaded machine).
    push_lines(line, 10);
    ASSERT_TRUE(eventually([&] { return fast_blocks.load() + 2 >= line + 10; }));
  }
  reader.join();
  EXPECT_EQ(fast_got.blocks, kLines);
  EXPECT_EQ(fast_got.gaps, 0u);
  EXPECT_EQ(fast_got.missed, 0u);
  // Now the slow one reads: a gap message for what it lost, and the newest lines in order.
  const Received slow_got = read_blocks(*slow, kLines);
  EXPECT_GT(slow_got.gaps, 0u);
  EXPECT_GT(slow_got.missed, 0u);
  EXPECT_EQ(slow_got.blocks + slow_got.missed, kLines);
  EXPECT_EQ(slow_got.seqs.back(), fast_got.seqs.back());
  EXPECT_GT(server_->status()["dropped_blocks"].get<std::uint64_t>(), 0u);
}

// A raw TCP connection, for what a well-behaved client would never send.
drivers::UniqueFd raw_connect(const ws::Endpoint& e) {
  drivers::UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval tv{20, 0};
  ::setsockopt(fd.get(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

// Reads messages until the server closes; returns the error message it sent, if any.
std::optional<ws::ErrorMsg> until_closed(int fd, std::string& text) {
  ws::MessageFramer framer;
  std::uint8_t buf[4096];
  std::optional<ws::ErrorMsg> error;
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return error;
    framer.feed({buf, static_cast<std::size_t>(n)});
    for (auto m = framer.next(); m && !m->empty(); m = framer.next()) {
      auto d = ws::decode(*m);
      if (d && d->type == ws::MsgType::kError) {
        error = std::get<ws::ErrorMsg>(d->message);
        text = std::string(error->text);
      }
    }
  }
}

TEST_F(StreamServerTest, AnythingButASubscriptionIsRefusedAndTheConnectionClosed) {
  open();
  auto fd = raw_connect(server_->endpoint());
  std::vector<std::uint8_t> bytes;
  ws::encode(bytes, ws::Gap{1, 2, 3});  // well-formed, but not for a client to send
  ASSERT_EQ(::send(fd.get(), bytes.data(), bytes.size(), 0), static_cast<ssize_t>(bytes.size()));
  std::string text;
  const auto e = until_closed(fd.get(), text);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, ws::ErrorCode::kBadMessage);
  EXPECT_NE(text.find("only send subscriptions"), std::string::npos) << text;

  auto fd2 = raw_connect(server_->endpoint());
  const std::uint8_t huge[8] = {0xff, 0xff, 0, 0, 2, 0, 0, 0};  // 65535-byte "subscription"
  ASSERT_EQ(::send(fd2.get(), huge, sizeof huge, 0), 8);
  const auto e2 = until_closed(fd2.get(), text);
  ASSERT_TRUE(e2);
  EXPECT_EQ(e2->code, ws::ErrorCode::kBadMessage);
  EXPECT_TRUE(eventually([&] { return server_->status()["malformed"] == 2; }));
}

TEST_F(StreamServerTest, ClientsBeyondTheLimitAreRefused) {
  config::StreamConfig cfg = test_config();
  cfg.max_clients = 2;
  open(cfg);
  auto a = ws::StreamClient::connect(options(ws::Frame::kSensor));
  auto b = ws::StreamClient::connect(options(ws::Frame::kSensor));
  ASSERT_TRUE(a && b);
  auto c = ws::StreamClient::connect(options(ws::Frame::kSensor));
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("too many clients"), std::string::npos) << c.error().message;
}

TEST_F(StreamServerTest, AClientThatNeverSubscribesIsClosed) {
  config::StreamConfig cfg = test_config();
  cfg.subscribe_timeout_ms = 200;
  open(cfg);
  auto fd = raw_connect(server_->endpoint());
  std::string text;
  const auto e = until_closed(fd.get(), text);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, ws::ErrorCode::kIdle);
}

std::size_t open_fds() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

TEST_F(StreamServerTest, ConnectDisconnectCyclesLeaveNoDescriptorsBehind) {
  open();
  push_lines(0, 1);
  const std::size_t before = open_fds();
  for (int i = 0; i < 200; ++i) {
    auto c = ws::StreamClient::connect(options(i % 2 ? ws::Frame::kWorld : ws::Frame::kSensor));
    ASSERT_TRUE(c) << c.error().message;
    if (i % 10 == 0) push_lines(static_cast<std::uint32_t>(i), 1);
  }
  ASSERT_TRUE(eventually([&] { return server_->status()["closed"] == 200; }));
  EXPECT_LE(open_fds(), before);  // none left open (a sanitizer runtime may close one of its own)
  EXPECT_EQ(server_->status()["clients"], 0);
}

TEST_F(StreamServerTest, StoppingTellsClientsWhy) {
  open();
  auto c = ws::StreamClient::connect(options(ws::Frame::kSensor));
  ASSERT_TRUE(c);
  ASSERT_TRUE(eventually([&] { return server_->subscribed_clients() == 1; }));
  server_->stop();
  std::optional<ws::ErrorCode> code;
  for (;;) {
    auto m = c->next(5s);
    if (!m || !*m) break;
    if (const auto* e = std::get_if<ws::ErrorMsg>(&(*m)->message)) code = e->code;
  }
  EXPECT_EQ(code, ws::ErrorCode::kShuttingDown);
}

}  // namespace
}  // namespace yawscan::daemon
