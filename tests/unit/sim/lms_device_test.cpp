// The simulated LMS 291 as a pure state machine: what a host sees for each command.
#include "yawscan/sim/lms_device.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace yawscan::sim {
namespace {

using namespace drivers::lms;

// Splits device output into ACK/NAK bytes and decoded telegrams.
struct Seen {
  int acks = 0;
  int naks = 0;
  std::vector<Bytes> telegrams;
  std::optional<Baud> switch_to;
};

Seen parse(const std::vector<LmsDevice::Output>& out) {
  Seen s;
  Framer framer(FrameSource::kDevice);
  for (const auto& o : out) {
    if (o.switch_baud_after) s.switch_to = o.switch_baud_after;
    framer.feed(o.bytes, [&](Framer::Event e, const Frame& f) {
      if (e == Framer::Event::kAckByte) ++s.acks;
      if (e == Framer::Event::kNakByte) ++s.naks;
      if (e == Framer::Event::kTelegram) s.telegrams.emplace_back(f.raw.begin(), f.raw.end());
    });
  }
  return s;
}

template <class F>
void with_frame(const Bytes& t, F&& f) {
  Framer framer;
  framer.feed(t, [&](Framer::Event e, const Frame& fr) {
    if (e == Framer::Event::kTelegram) f(fr);
  });
}

class LmsDeviceTest : public ::testing::Test {
 protected:
  Seen send(const Bytes& request, double now = 0.0) {
    std::vector<LmsDevice::Output> out;
    device.receive(request, now, out);
    return parse(out);
  }
  StatusBlock status() {
    const Seen s = send(request_status());
    StatusBlock b;
    with_frame(s.telegrams.at(0), [&](const Frame& f) { b = *decode_status_reply(f); });
    return b;
  }

  FixedRoom room;
  LmsDevice device{LmsDeviceConfig{}, room};
};

TEST_F(LmsDeviceTest, PowerOnAnnouncesItselfAt9600) {
  std::vector<LmsDevice::Output> out;
  device.power_on(out);
  const Seen s = parse(out);
  ASSERT_EQ(s.telegrams.size(), 1u);
  with_frame(s.telegrams[0], [](const Frame& f) {
    EXPECT_NE(decode_power_on(f)->text.find("LMS291;S05"), std::string::npos);
  });
  EXPECT_EQ(device.baud(), Baud::k9600);
}

TEST_F(LmsDeviceTest, AcksThenRepliesWithAConsistentStatusBlock) {
  const Seen s = send(request_status());
  EXPECT_EQ(s.acks, 1);
  ASSERT_EQ(s.telegrams.size(), 1u);
  EXPECT_EQ(s.telegrams[0][2], 154);  // LEN 154
  const StatusBlock b = status();
  EXPECT_EQ(b.operating_mode, 0x25);
  EXPECT_EQ(b.baud, Baud::k9600);
  EXPECT_EQ(b.variant, (Variant{180, 50}));
  EXPECT_EQ(b.units, Units::kCm);
  EXPECT_EQ(b.software_version, "X01.27");
}

TEST_F(LmsDeviceTest, BadChecksumGetsANak) {
  Bytes r = request_status();
  r.back() ^= 0xFF;
  const Seen s = send(r);
  EXPECT_EQ(s.naks, 1);
  EXPECT_EQ(s.acks, 0);
  EXPECT_TRUE(s.telegrams.empty());
}

TEST_F(LmsDeviceTest, BaudChangeIsAnsweredAtTheOldSpeedThenApplied) {
  const Seen s = send(request_baud(Baud::k38400));
  ASSERT_EQ(s.telegrams.size(), 1u);
  EXPECT_EQ(s.telegrams[0], (Bytes{0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A}));
  EXPECT_EQ(s.switch_to, Baud::k38400);
  EXPECT_EQ(device.baud(), Baud::k38400);
  EXPECT_EQ(status().baud, Baud::k38400);
}

TEST_F(LmsDeviceTest, VariantOnlyInOnRequestMode) {
  Seen s = send(request_variant({100, 25}));
  with_frame(s.telegrams.at(0), [](const Frame& f) {
    auto r = decode_variant_reply(f);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->accepted);
    EXPECT_EQ(r->variant, (Variant{100, 25}));
  });
  send(request_operating_mode(OperatingMode::kContinuous));
  s = send(request_variant({180, 100}));
  with_frame(s.telegrams.at(0), [](const Frame& f) { EXPECT_TRUE(is_not_acknowledged(f)); });
}

TEST_F(LmsDeviceTest, ImpossibleVariantIsRefusedAndTheOldOneReported) {
  const Seen s = send(request_variant({180, 25}));
  with_frame(s.telegrams.at(0), [](const Frame& f) {
    auto r = decode_variant_reply(f);
    EXPECT_FALSE(r->accepted);
    EXPECT_EQ(r->variant, (Variant{180, 50}));
  });
}

TEST_F(LmsDeviceTest, ConfigWriteNeedsInstallationModeAndChangesUnits) {
  ConfigBlock c;
  with_frame(send(request_read_config()).telegrams.at(0),
             [&](const Frame& f) { c = *decode_config_reply(f); });
  EXPECT_EQ(c.units(), 0);  // cm
  c.set_units(Units::kMm);
  Seen s = send(request_write_config(c));
  with_frame(s.telegrams.at(0), [](const Frame& f) { EXPECT_TRUE(is_not_acknowledged(f)); });

  s = send(request_installation_mode("WRONG_PW"));
  with_frame(s.telegrams.at(0), [](const Frame& f) {
    EXPECT_EQ(decode_mode_reply(f)->result, ModeResult::kBadPassword);
  });
  send(request_installation_mode());
  EXPECT_EQ(status().operating_mode, 0x00);
  s = send(request_write_config(c));
  with_frame(s.telegrams.at(0),
             [](const Frame& f) { EXPECT_TRUE(decode_write_config_reply(f)->accepted); });
  send(request_operating_mode(OperatingMode::kOnRequest));
  EXPECT_EQ(status().units, Units::kMm);
}

TEST_F(LmsDeviceTest, OneScanOnRequestCarriesTheRoom) {
  send(request_variant({180, 100}));
  const Seen s = send(request_scan(), 1.0);
  ASSERT_EQ(s.telegrams.size(), 1u);
  with_frame(s.telegrams[0], [&](const Frame& f) {
    Scan scan;
    ASSERT_TRUE(decode_scan(f, scan));
    ASSERT_EQ(scan.count.values, 181);
    EXPECT_EQ(scan.count.units, Units::kCm);
    // Straight ahead (90 deg) the front wall is 6 m: 600 cm.
    EXPECT_EQ(decode_value(scan.raw[90], MeasuringMode::k8mFieldsDazzle).distance, 600);
    // To the right (0 deg) the wall is 3 m.
    EXPECT_EQ(decode_value(scan.raw[0], MeasuringMode::k8mFieldsDazzle).distance, 300);
    const ScanRecord& rec = device.recent_scans().back();
    for (std::size_t i = 0; i < 181; ++i) {
      const Value v = decode_value(scan.raw[i], MeasuringMode::k8mFieldsDazzle);
      ASSERT_EQ(v.valid(), rec.ranges_m[i].has_value());
      if (v.valid()) {
        EXPECT_DOUBLE_EQ(v.distance * 0.01, *rec.ranges_m[i]);
      }
    }
  });
}

TEST_F(LmsDeviceTest, StreamsAtTheMirrorRateWhenTheLineKeepsUp) {
  send(request_variant({180, 100}));
  send(request_operating_mode(OperatingMode::kContinuous), 0.0);
  int sent = 0;
  for (int i = 1; i <= 75; ++i) {  // one second of 13.33 ms revolutions; an idle line
    if (device.scan_due(i / 75.0 + 1e-6, 0.0)) ++sent;
  }
  EXPECT_EQ(sent, 75);
  EXPECT_EQ(device.scans_dropped(), 0u);
}

TEST_F(LmsDeviceTest, DropsScansThatCompleteWhileTheLineIsBusy) {
  send(request_variant({180, 100}));
  send(request_operating_mode(OperatingMode::kContinuous), 0.0);
  // At 38400 a 372-byte telegram takes 96.9 ms: the line is busy for seven revolutions.
  const double line_time = 372 * 10.0 / 38400;
  double line_free = 0;
  int sent = 0;
  for (double t = 0; t < 1.0; t += 0.001) {
    if (auto b = device.scan_due(t, line_free)) {
      ++sent;
      line_free = t + line_time;
    }
  }
  EXPECT_GE(sent, 9);  // 75 / 8 = 9.4 per second
  EXPECT_LE(sent, 10);
  EXPECT_GT(device.scans_dropped(), 60u);
}

TEST_F(LmsDeviceTest, InterlacedHalfDegreeScansComeAt37_5HzAndPartialsEveryRevolution) {
  send(request_operating_mode(OperatingMode::kContinuous), 0.0);  // 180 x 0.5 by default
  int complete = 0;
  for (int i = 1; i <= 150; ++i) {
    if (device.scan_due(i / 150.0 + 1e-6, 0.0)) ++complete;  // polled twice per revolution
  }
  EXPECT_EQ(complete, 37);  // 37.5 per second
  EXPECT_EQ(device.recent_scans().back().raw.size(), 361u);

  send(request_operating_mode(OperatingMode::kContinuousPartial), 1.0);
  std::vector<std::pair<int, std::size_t>> partials;  // (index, values)
  for (int i = 1; i <= 4; ++i) {
    if (device.scan_due(1.0 + i / 75.0 + 1e-6, 0.0)) {
      partials.emplace_back(device.recent_scans().back().partial_index,
                            device.recent_scans().back().raw.size());
    }
  }
  ASSERT_EQ(partials.size(), 4u);
  EXPECT_EQ(partials[0], (std::pair<int, std::size_t>{0, 181}));  // 0, 1, ... 180 deg
  EXPECT_EQ(partials[1], (std::pair<int, std::size_t>{2, 180}));  // 0.5, 1.5, ... 179.5 deg
  EXPECT_EQ(partials[2].first, 0);
}

TEST_F(LmsDeviceTest, UnknownCommandIsNotAcknowledged) {
  const Seen s = send(encode_request(0x55));
  EXPECT_EQ(s.acks, 1);
  with_frame(s.telegrams.at(0), [](const Frame& f) { EXPECT_TRUE(is_not_acknowledged(f)); });
}

TEST_F(LmsDeviceTest, ResetConfirmsAndRestartsAt9600) {
  send(request_baud(Baud::k38400));
  const Seen s = send(request_reset());
  ASSERT_EQ(s.telegrams.size(), 2u);
  with_frame(s.telegrams[0], [](const Frame& f) { EXPECT_TRUE(is_reset_confirm(f)); });
  EXPECT_EQ(device.baud(), Baud::k9600);
}

}  // namespace
}  // namespace yawscan::sim

namespace yawscan::sim {
namespace {

using namespace drivers::lms;

TEST(LmsDeviceFaults, DazzleAndNoReturnReplaceRanges) {
  FixedRoom room;
  LmsDevice device{LmsDeviceConfig{}, room};
  LmsFaults f;
  f.dazzle_fraction = 0.3;
  f.no_return_fraction = 0.2;
  f.seed = 5;
  device.set_faults(f);
  std::vector<LmsDevice::Output> out;
  device.receive(request_scan(), 1.0, out);
  const ScanRecord& rec = device.recent_scans().back();
  int dazzled = 0, no_return = 0;
  for (const std::uint16_t w : rec.raw) {
    const Value v = decode_value(w, MeasuringMode::k8mFieldsDazzle);
    dazzled += v.invalid == Invalid::kDazzled ? 1 : 0;
    no_return += v.invalid == Invalid::kNoReturn ? 1 : 0;
  }
  // 361 values: about 108 dazzled and 72 without return (binomial, fixed seed).
  EXPECT_GT(dazzled, 80);
  EXPECT_LT(dazzled, 140);
  EXPECT_GT(no_return, 45);
  EXPECT_LT(no_return, 100);
  for (std::size_t i = 0; i < rec.raw.size(); ++i) {
    EXPECT_EQ(decode_value(rec.raw[i], MeasuringMode::k8mFieldsDazzle).valid(),
              rec.ranges_m[i].has_value());
  }
}

TEST(LmsDeviceFaults, StallWithholdsScansForItsWindow) {
  FixedRoom room;
  LmsDevice device{LmsDeviceConfig{}, room};
  LmsFaults f;
  f.stall_every_s = 1.0;
  f.stall_for_s = 0.25;
  device.set_faults(f);
  std::vector<LmsDevice::Output> out;
  device.receive(request_variant({180, 100}), 0.0, out);
  device.receive(request_operating_mode(OperatingMode::kContinuous), 0.0, out);
  int sent = 0;
  for (int i = 1; i <= 300; ++i) {  // four seconds of revolutions, idle line
    if (device.scan_due(i / 75.0 + 1e-6, 0.0)) ++sent;
  }
  // A quarter of every second is withheld.
  EXPECT_NEAR(static_cast<double>(device.scans_stalled()), 75.0, 6.0);
  EXPECT_NEAR(static_cast<double>(sent), 225.0, 6.0);
}

}  // namespace
}  // namespace yawscan::sim
