// The simulated LMS 291 against the init sequences of the real host drivers, byte for byte as
// the protocol reference (§11) records them: sicktoolbox, ARIA, Player and MRPT. Each test talks
// raw telegrams over the pty, as those drivers do, and checks every reply.
#include <gtest/gtest.h>

#include <thread>

#include "yawscan/drivers/lms/lms_framer.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"
#include "yawscan/drivers/serial_port.hpp"
#include "yawscan/sim/lms_pty.hpp"

namespace yawscan {
namespace {

using namespace drivers::lms;
using namespace std::chrono_literals;

class HostDriverSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = sim::LmsPty::open({}, room_);
    ASSERT_TRUE(s) << s.error().message;
    sim_ = std::move(*s);
    sim_->start();
    auto p = drivers::SerialPort::open(sim_->path(), 9600);
    ASSERT_TRUE(p) << p.error().message;
    port_ = std::make_unique<drivers::SerialPort>(std::move(*p));
  }

  struct Answer {
    bool ack = false;
    Bytes reply;  // the first telegram with the awaited code, whole
  };

  // Sends `request` (flushing input first, as sicktoolbox does) and waits for `code`, skipping
  // streamed B0s; empty reply on timeout.
  Answer exchange(const Bytes& request, std::uint8_t code, std::chrono::milliseconds timeout = 3s) {
    port_->discard_input();
    framer_.reset();
    Answer a;
    EXPECT_TRUE(port_->write_all(request, 1s));
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::uint8_t buf[1024];
    while (a.reply.empty() && std::chrono::steady_clock::now() < deadline) {
      auto n = port_->read_some(buf, 50ms);
      if (!n) break;
      framer_.feed(std::span<const std::uint8_t>(buf, *n), [&](Framer::Event e, const Frame& f) {
        if (e == Framer::Event::kAckByte) a.ack = true;
        if (e == Framer::Event::kTelegram && f.command == code && a.reply.empty())
          a.reply.assign(f.raw.begin(), f.raw.end());
      });
    }
    return a;
  }

  template <class T, class Decode>
  T decoded(const Bytes& raw, Decode&& decode) {
    T out{};
    Framer f;
    f.feed(raw, [&](Framer::Event e, const Frame& fr) {
      if (e == Framer::Event::kTelegram) {
        auto r = decode(fr);
        EXPECT_TRUE(r);
        if (r) out = *r;
      }
    });
    return out;
  }

  void expect_mode_ok(const Bytes& request) {
    const Answer a = exchange(request, kModeReply);
    ASSERT_FALSE(a.reply.empty()) << "no A0";
    EXPECT_EQ(a.reply.size(), 9u);  // LEN 3: result + status (MRPT checks this)
    EXPECT_EQ(a.reply[5], 0x00);    // switched
    EXPECT_EQ(a.reply[6], 0x10);    // status 10h
  }

  void switch_port(std::uint32_t baud, std::chrono::milliseconds settle) {
    ASSERT_TRUE(port_->set_baud(baud));
    std::this_thread::sleep_for(settle);  // what the drivers do after a baud change
  }

  int scans(int n, std::chrono::milliseconds timeout = 10s) {
    int got = 0;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::uint8_t buf[1024];
    while (got < n && std::chrono::steady_clock::now() < deadline) {
      auto r = port_->read_some(buf, 50ms);
      if (!r) break;
      framer_.feed(std::span<const std::uint8_t>(buf, *r), [&](Framer::Event e, const Frame& f) {
        Scan s;
        if (e == Framer::Event::kTelegram && f.command == kScanData && decode_scan(f, s)) ++got;
      });
    }
    return got;
  }

  sim::FixedRoom room_;
  std::unique_ptr<sim::LmsPty> sim_;
  std::unique_ptr<drivers::SerialPort> port_;
  Framer framer_;
};

TEST_F(HostDriverSequence, Sicktoolbox) {
  // 20 40 at 9600; switch, 250 ms; 20 25; 3A; 31; 74; 20 24 and scans; 20 25; 20 42.
  expect_mode_ok(request_baud(Baud::k38400));
  switch_port(38400, 250ms);
  expect_mode_ok(request_operating_mode(OperatingMode::kOnRequest));
  const Answer type = exchange(request_type(), kTypeReply);
  ASSERT_FALSE(type.reply.empty());
  EXPECT_NE(std::string(type.reply.begin(), type.reply.end()).find("LMS291;S05"),
            std::string::npos);
  const Answer status = exchange(request_status(), kStatusReply);
  ASSERT_FALSE(status.reply.empty());
  EXPECT_EQ(status.reply[2], 154);       // LEN 154
  EXPECT_EQ(status.reply[5 + 7], 0x25);  // payload[8]: operating mode 25h after 20 25
  const Answer config = exchange(request_read_config(), kConfigReply);
  ASSERT_FALSE(config.reply.empty());
  EXPECT_EQ(config.reply[2], 36);  // LEN 36: F4 + 34 bytes + status
  expect_mode_ok(request_operating_mode(OperatingMode::kContinuous));
  EXPECT_EQ(scans(2), 2);
  expect_mode_ok(request_operating_mode(OperatingMode::kOnRequest));  // skipping B0s in between
  expect_mode_ok(request_baud(Baud::k9600));
  switch_port(9600, 250ms);
  EXPECT_FALSE(exchange(request_status(), kStatusReply).reply.empty());
}

TEST_F(HostDriverSequence, Aria) {
  // 20 40 without waiting for A0, switch after 20 ms; 3B; 20 00 SICK_LMS; 77 with a 32-byte
  // block (F7 00: not accepted); 20 24 (A0 within 1 s); stream.
  ASSERT_TRUE(port_->write_all(request_baud(Baud::k38400), 1s));
  std::this_thread::sleep_for(20ms);
  port_->drain_output();
  std::this_thread::sleep_for(15ms);  // the A0 at 9600 is out by now (10 bytes, 10.4 ms)
  switch_port(38400, 300ms);
  const Answer bb = exchange(request_variant({180, 50}), kVariantReply);
  ASSERT_FALSE(bb.reply.empty());
  EXPECT_EQ(bb.reply[5], 0x01);
  expect_mode_ok(request_installation_mode());
  const Bytes block32(32, 0x00);
  const Answer f7 = exchange(encode_request(kWriteConfig, block32), kWriteConfigReply, 14s);
  ASSERT_FALSE(f7.reply.empty())
      << "a 32-byte block must get F7 (not accepted), not silence or 92h";
  EXPECT_EQ(f7.reply[5], 0x00);
  const Answer a0 = exchange(request_operating_mode(OperatingMode::kContinuous), kModeReply, 1s);
  ASSERT_FALSE(a0.reply.empty());
  EXPECT_EQ(scans(2), 2);
}

TEST_F(HostDriverSequence, Player) {
  // 20 00 SICK_LMS at 38400 (nothing), then 9600 (A0); 20 48; 3A; 3B; 74; 77 echoing F4 with
  // mode and units changed; 20 24; stream at 500 kbaud.
  switch_port(38400, 0ms);
  EXPECT_TRUE(exchange(request_installation_mode(), kModeReply, 1s).reply.empty());
  switch_port(9600, 0ms);
  expect_mode_ok(request_installation_mode());
  expect_mode_ok(request_baud(Baud::k500000));
  switch_port(500000, 100ms);
  EXPECT_FALSE(exchange(request_type(), kTypeReply).reply.empty());
  const Answer bb = exchange(request_variant({180, 100}), kVariantReply);
  ASSERT_FALSE(bb.reply.empty());
  EXPECT_EQ(bb.reply[5], 0x01);
  const Answer f4 = exchange(request_read_config(), kConfigReply);
  ASSERT_FALSE(f4.reply.empty());
  ConfigBlock c =
      decoded<ConfigBlock>(f4.reply, [](const Frame& f) { return decode_config_reply(f); });
  c.set_units(Units::kMm);
  c.set_measuring_mode(MeasuringMode::k8mFieldsDazzle);
  const Answer f7 = exchange(request_write_config(c), kWriteConfigReply, 15s);
  ASSERT_FALSE(f7.reply.empty());
  EXPECT_EQ(f7.reply[5], 0x01);
  expect_mode_ok(request_operating_mode(OperatingMode::kContinuous));
  EXPECT_EQ(scans(3), 3);
}

TEST_F(HostDriverSequence, Mrpt) {
  // 20 25 + 31 at each baud until one answers; 20 40 (A0, LEN 3, status 10h); 31; 20 00
  // SICK_LMS; 74; 77 (34 bytes); 20 25; 3B; 20 24. MRPT waits for the ACK after every command.
  expect_mode_ok(request_operating_mode(OperatingMode::kOnRequest));
  EXPECT_FALSE(exchange(request_status(), kStatusReply).reply.empty());
  const Answer baud = exchange(request_baud(Baud::k38400), kModeReply);
  EXPECT_TRUE(baud.ack);
  ASSERT_EQ(baud.reply.size(), 9u);
  switch_port(38400, 500ms);
  for (const Bytes& r : {request_status()}) {
    const Answer a = exchange(r, kStatusReply);
    EXPECT_TRUE(a.ack);
    EXPECT_FALSE(a.reply.empty());
  }
  const Answer inst = exchange(request_installation_mode(), kModeReply);
  EXPECT_TRUE(inst.ack);
  const Answer f4 = exchange(request_read_config(), kConfigReply);
  EXPECT_TRUE(f4.ack);
  ConfigBlock c =
      decoded<ConfigBlock>(f4.reply, [](const Frame& f) { return decode_config_reply(f); });
  c.set_units(Units::kMm);
  const Answer f7 = exchange(request_write_config(c), kWriteConfigReply, 15s);
  EXPECT_TRUE(f7.ack);
  ASSERT_FALSE(f7.reply.empty());
  EXPECT_EQ(f7.reply[2], 37);  // LEN 37: F7 + result + 34 bytes + status
  EXPECT_EQ(f7.reply[5], 0x01);
  expect_mode_ok(request_operating_mode(OperatingMode::kOnRequest));
  const Answer bb = exchange(request_variant({100, 50}), kVariantReply);
  EXPECT_TRUE(bb.ack);
  EXPECT_EQ(bb.reply.at(5), 0x01);
  expect_mode_ok(request_operating_mode(OperatingMode::kContinuous));
  EXPECT_EQ(scans(2), 2);
}

// Every baud the LMS 291 has with every variant it has: the unit switches, streams full scans
// of the right size, and at the slow bauds drops the scans the line cannot carry.
struct BaudVariant {
  Baud baud;
  Variant variant;
};

class EveryBaudAndVariant : public HostDriverSequence,
                            public ::testing::WithParamInterface<BaudVariant> {};

TEST_P(EveryBaudAndVariant, StreamsFullScans) {
  // Not a structured binding: clang 14 cannot capture one in the lambda below.
  const Baud baud = GetParam().baud;
  const Variant v = GetParam().variant;
  if (baud != Baud::k9600) {
    expect_mode_ok(request_baud(baud));
    switch_port(static_cast<std::uint32_t>(baud), 50ms);
  }
  const Answer bb = exchange(request_variant(v), kVariantReply);
  ASSERT_FALSE(bb.reply.empty());
  EXPECT_EQ(bb.reply[5], 0x01);
  expect_mode_ok(request_operating_mode(OperatingMode::kContinuous));
  int good = 0;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::uint8_t buf[1024];
  while (good < 2 && std::chrono::steady_clock::now() < deadline) {
    auto r = port_->read_some(buf, 50ms);
    ASSERT_TRUE(r);
    framer_.feed(std::span<const std::uint8_t>(buf, *r), [&](Framer::Event e, const Frame& f) {
      Scan s;
      if (e == Framer::Event::kTelegram && f.command == kScanData && decode_scan(f, s)) {
        EXPECT_EQ(s.count.values, v.values());
        ++good;
      }
    });
  }
  EXPECT_EQ(good, 2);
  EXPECT_EQ(framer_.counters().checksum_errors, 0u);
}

std::vector<BaudVariant> every_baud_and_variant() {
  std::vector<BaudVariant> all;
  for (Baud b : {Baud::k9600, Baud::k19200, Baud::k38400, Baud::k500000}) {
    for (Variant v : {Variant{180, 100}, Variant{180, 50}, Variant{100, 100}, Variant{100, 50},
                      Variant{100, 25}}) {
      all.push_back({b, v});
    }
  }
  return all;
}

INSTANTIATE_TEST_SUITE_P(Lms291, EveryBaudAndVariant, ::testing::ValuesIn(every_baud_and_variant()),
                         [](const auto& param_info) {
                           return "b" +
                                  std::to_string(
                                      static_cast<std::uint32_t>(param_info.param.baud)) +
                                  "_" + std::to_string(param_info.param.variant.angle_deg) + "x" +
                                  std::to_string(param_info.param.variant.resolution_cdeg);
                         });

}  // namespace
}  // namespace yawscan
