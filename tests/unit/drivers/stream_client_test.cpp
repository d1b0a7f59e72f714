// The point stream's TCP client against a scripted server on loopback: it reads the hello,
// subscribes, hands out messages, times out, and reports a closed, refusing or foreign server.
#include "yawscan/drivers/stream/stream_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <functional>
#include <thread>
#include <vector>

namespace yawscan::drivers::stream {
namespace {

using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

void send_all(int fd, const Bytes& b) {
  std::size_t at = 0;
  while (at < b.size()) {
    const ssize_t n = ::send(fd, b.data() + at, b.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return;
    at += static_cast<std::size_t>(n);
  }
}

// Reads one message of the client (at most kMaxClientMessage bytes), waiting up to 10 s.
Bytes read_message(int fd) {
  MessageFramer f(kMaxClientMessage);
  std::uint8_t buf[64];
  for (;;) {
    auto m = f.next();
    if (!m) return {};
    if (!m->empty()) return Bytes(m->begin(), m->end());
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10000) != 1) return {};
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return {};
    f.feed(std::span(buf, static_cast<std::size_t>(n)));
  }
}

// Accepts one connection on 127.0.0.1 (any port) and runs `script` on it in a thread.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::function<void(int)> script) {
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (::bind(listen_, reinterpret_cast<sockaddr*>(&a), len) != 0 || ::listen(listen_, 4) != 0 ||
        ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      ADD_FAILURE() << "cannot listen on loopback";
    }
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this, script = std::move(script)] {
      const int fd = ::accept(listen_, nullptr, nullptr);
      if (fd < 0) return;
      script(fd);
      ::close(fd);
    });
  }
  ~ScriptedServer() {
    ::shutdown(listen_, SHUT_RDWR);  // wakes accept() if nobody came
    thread_.join();
    ::close(listen_);
  }
  Endpoint endpoint() const { return {"127.0.0.1", port_}; }

 private:
  int listen_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

Bytes hello(std::uint16_t major = kVersionMajor) {
  Bytes b;
  encode(b, Hello{major, 0, 42, kMaxBlockPoints, R"({"daemon":"test"})"});
  return b;
}

ClientOptions options(const Endpoint& e, std::chrono::milliseconds timeout = 10s) {
  ClientOptions o;
  o.server = e;
  o.subscribe = Subscribe{kVersionMajor, Frame::kWorld, kWantMarkers, 4};
  o.timeout = timeout;
  return o;
}

TEST(StreamClient, ReadsTheHelloSubscribesAndHandsOutMessages) {
  Bytes subscription;  // read after the server's thread ended
  {
    ScriptedServer server([&](int fd) {
      send_all(fd, hello());
      subscription = read_message(fd);
      Bytes data;
      PointsWriter w(data);
      w.begin({7, 100, 200, 1, 2, Frame::kWorld, 4});
      w.add({1, 1, 2, 3, 4});
      w.finish();
      encode(data, Gap{8, 2, 2});
      send_all(fd, data);
      read_message(fd);  // until the client closes
    });
    auto c = StreamClient::connect(options(server.endpoint()));
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_EQ(c->description(), R"({"daemon":"test"})");
    EXPECT_EQ(c->hello().server_time_ns, 42);
    EXPECT_EQ(c->hello().description, c->description());
    auto m = c->next(10s);
    ASSERT_TRUE(m) << m.error().message;
    ASSERT_TRUE(*m);
    ASSERT_EQ((*m)->type, MsgType::kPoints);
    EXPECT_EQ(std::get<Points>((*m)->message).header.seq, 7u);
    EXPECT_EQ(std::get<Points>((*m)->message).point(0).c, 3.0f);
    m = c->next(10s);
    ASSERT_TRUE(m && *m);
    EXPECT_EQ((*m)->type, MsgType::kGap);
    EXPECT_GT(c->bytes_received(), hello().size());
  }
  auto sub = decode(subscription);
  ASSERT_TRUE(sub) << "the server got no valid subscription";
  EXPECT_EQ(std::get<Subscribe>(sub->message).frame, Frame::kWorld);
  EXPECT_EQ(std::get<Subscribe>(sub->message).decimation, 4);
}

TEST(StreamClient, NextReturnsNothingWhenNothingComesInTime) {
  ScriptedServer server([](int fd) {
    send_all(fd, hello());
    read_message(fd);  // the subscription
    read_message(fd);  // until the client closes
  });
  auto c = StreamClient::connect(options(server.endpoint()));
  ASSERT_TRUE(c) << c.error().message;
  auto m = c->next(20ms);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_FALSE(*m);
}

TEST(StreamClient, AServerClosingTheStreamIsAnIoError) {
  ScriptedServer server([](int fd) {
    send_all(fd, hello());
    read_message(fd);
  });
  auto c = StreamClient::connect(options(server.endpoint()));
  ASSERT_TRUE(c) << c.error().message;
  auto m = c->next(10s);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, core::ErrorCode::kIo);
}

TEST(StreamClient, AnErrorInsteadOfTheHelloIsARefusalWithItsText) {
  ScriptedServer server([](int fd) {
    Bytes b;
    encode(b, ErrorMsg{ErrorCode::kTooManyClients, "too many clients (32)"});
    send_all(fd, b);
  });
  auto c = StreamClient::connect(options(server.endpoint()));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, core::ErrorCode::kRefused);
  EXPECT_NE(c.error().message.find("too many clients (32)"), std::string::npos);
}

TEST(StreamClient, AnotherMajorVersionIsRefused) {
  ScriptedServer server([](int fd) { send_all(fd, hello(2)); });
  auto c = StreamClient::connect(options(server.endpoint()));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, core::ErrorCode::kRefused);
  EXPECT_NE(c.error().message.find("protocol 2"), std::string::npos);
}

TEST(StreamClient, ABrokenStreamIsAParseError) {
  ScriptedServer server([](int fd) {
    Bytes b = {3, 0, 0, 0, 1, 0, 0, 0};  // size 3: below the header
    send_all(fd, b);
    read_message(fd);
  });
  auto c = StreamClient::connect(options(server.endpoint()));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, core::ErrorCode::kParse);
}

TEST(StreamClient, NoHelloInTimeIsATimeout) {
  ScriptedServer server([](int fd) { read_message(fd); });
  auto c = StreamClient::connect(options(server.endpoint(), 50ms));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, core::ErrorCode::kTimeout);
}

TEST(StreamClient, NobodyListeningIsAnIoErrorNamingTheAddress) {
  Endpoint gone;
  {
    ScriptedServer server([](int) {});
    gone = server.endpoint();
  }  // closed: nobody listens there now
  auto c = StreamClient::connect(options(gone, 2s));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, core::ErrorCode::kIo);
  EXPECT_NE(c.error().message.find(gone.to_string()), std::string::npos);
}

TEST(StreamEndpoint, ParsesHostPortForms) {
  auto a = parse_endpoint("10.0.0.2:5417");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "10.0.0.2");
  EXPECT_EQ(a->port, 5417);
  auto b = parse_endpoint("[::1]:80");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->host, "::1");
  EXPECT_EQ(b->to_string(), "[::1]:80");
  auto c = parse_endpoint(":9");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->to_string(), "127.0.0.1:9");
  for (const char* bad : {"host", "host:", "host:0", "host:65536", "host:12x", ""}) {
    auto e = parse_endpoint(bad);
    ASSERT_FALSE(e) << bad;
    EXPECT_EQ(e.error().code, core::ErrorCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace yawscan::drivers::stream
