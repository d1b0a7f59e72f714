// The LMS host session against the simulated LMS 291 over a real pseudo-terminal, at the real
// byte timing: baud search and switching, configuration, variants, and streamed scans whose
// decoded ranges equal the simulator's ground truth exactly.
#include <gtest/gtest.h>

#include "yawscan/drivers/lms/lms_host.hpp"
#include "yawscan/sim/lms_pty.hpp"

namespace yawscan {
namespace {

using namespace drivers::lms;
using namespace std::chrono_literals;

class LmsOverPty : public ::testing::Test {
 protected:
  void start_sim(sim::LmsDeviceConfig config = {}) {
    auto s = sim::LmsPty::open(config, room_);
    ASSERT_TRUE(s) << s.error().message;
    sim_ = std::move(*s);
    sim_->start();
  }
  LmsHost open_host(std::uint32_t baud = 9600) {
    auto port = drivers::SerialPort::open(sim_->path(), baud);
    EXPECT_TRUE(port) << (port ? "" : port.error().message);
    HostTimeouts t;
    t.settle = 50ms;
    return LmsHost(std::move(*port), t);
  }

  // Streams until `n` scans were decoded; each must equal a scan the simulator recorded.
  void expect_exact_scans(LmsHost& host, int n, Variant variant, Units units) {
    int matched = 0;
    auto r = host.read_frames(30s, [&](const Frame& f) {
      Scan scan;
      if (f.command != kScanData || !decode_scan(f, scan)) return false;
      EXPECT_EQ(scan.count.values, variant.values());
      EXPECT_EQ(scan.count.units, units);
      const auto truth = sim_->recent_scans();
      bool found = false;
      for (const auto& rec : truth) {
        if (rec.raw.size() != scan.count.values ||
            !std::equal(rec.raw.begin(), rec.raw.end(), scan.raw.begin()))
          continue;
        found = true;
        for (std::size_t i = 0; i < rec.raw.size(); ++i) {
          const Value v = decode_value(scan.raw[i], MeasuringMode::k8mFieldsDazzle);
          EXPECT_EQ(v.valid(), rec.ranges_m[i].has_value()) << i;
          if (v.valid()) {
            EXPECT_DOUBLE_EQ(v.distance * unit_metres(units), *rec.ranges_m[i]);
          }
        }
      }
      EXPECT_TRUE(found) << "a scan the simulator did not send";
      return ++matched == n;
    });
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_TRUE(*r) << "only " << matched << " scans within the timeout";
  }

  sim::FixedRoom room_;
  std::unique_ptr<sim::LmsPty> sim_;
};

TEST_F(LmsOverPty, ProbeAt9600ReadsAConsistentUnit) {
  start_sim();
  LmsHost host = open_host();
  const Baud order[] = {Baud::k38400, Baud::k19200};
  auto baud = host.find_unit(order);
  ASSERT_TRUE(baud) << baud.error().message;
  EXPECT_EQ(*baud, Baud::k9600);
  auto info = host.read_info();
  ASSERT_TRUE(info) << info.error().message;
  EXPECT_NE(info->type.find("LMS291;S05"), std::string::npos);
  EXPECT_EQ(info->status.operating_mode, 0x25);
  EXPECT_EQ(info->status.variant, (Variant{180, 50}));
  EXPECT_EQ(info->status.units, Units::kCm);
  EXPECT_EQ(info->status.baud, Baud::k9600);
  EXPECT_EQ(info->config.units(), 0);
}

TEST_F(LmsOverPty, SwitchesTo38400ConfiguresAndStreamsExactRanges) {
  start_sim();
  LmsHost host = open_host();
  const Baud none[] = {Baud::k9600};
  ASSERT_TRUE(host.find_unit(none));
  ASSERT_TRUE(host.set_baud(Baud::k38400));
  EXPECT_EQ(sim_->baud(), Baud::k38400);
  auto wrote = host.ensure_mode_and_units(MeasuringMode::k8mFieldsDazzle, Units::kMm);
  ASSERT_TRUE(wrote) << wrote.error().message;
  EXPECT_TRUE(*wrote);
  auto again = host.ensure_mode_and_units(MeasuringMode::k8mFieldsDazzle, Units::kMm);
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again) << "an unchanged configuration must not be written again";
  ASSERT_TRUE(host.set_variant({180, 100}));
  ASSERT_TRUE(host.start_stream());
  expect_exact_scans(host, 4, {180, 100}, Units::kMm);
  ASSERT_TRUE(host.stop_stream());
  ASSERT_TRUE(host.set_baud(Baud::k9600));
  EXPECT_EQ(sim_->baud(), Baud::k9600);
  EXPECT_EQ(host.read_status()->baud, Baud::k9600);
}

TEST_F(LmsOverPty, FindsAUnitLeftAt38400) {
  sim::LmsDeviceConfig c;
  c.power_on_baud = Baud::k38400;
  start_sim(c);
  LmsHost host = open_host(9600);
  const Baud order[] = {Baud::k19200, Baud::k38400, Baud::k500000};
  auto baud = host.find_unit(order);
  ASSERT_TRUE(baud) << baud.error().message;
  EXPECT_EQ(*baud, Baud::k38400);
  EXPECT_GT(sim_->counters().bytes_lost_baud, 0u);  // the 9600 and 19200 probes went nowhere
}

TEST_F(LmsOverPty, StreamsAt500kbaudWithQuarterDegrees) {
  start_sim();
  LmsHost host = open_host();
  const Baud none[] = {Baud::k9600};
  ASSERT_TRUE(host.find_unit(none));
  auto b = host.set_baud(Baud::k500000);
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_TRUE(host.set_variant({100, 25}));
  ASSERT_TRUE(host.start_stream());
  expect_exact_scans(host, 6, {100, 25}, Units::kCm);
  ASSERT_TRUE(host.stop_stream());
}

TEST_F(LmsOverPty, StreamsAt9600DroppingScansThatDoNotFit) {
  start_sim();
  LmsHost host = open_host();
  ASSERT_TRUE(host.set_variant({100, 100}));  // 212-byte telegrams: 221 ms each at 9600
  ASSERT_TRUE(host.start_stream());
  expect_exact_scans(host, 2, {100, 100}, Units::kCm);
  EXPECT_GT(sim_->counters().scans_dropped, 0u);
}

TEST_F(LmsOverPty, RefusedCommandIsAnErrorNotATimeout) {
  start_sim();
  LmsHost host = open_host();
  ASSERT_TRUE(host.start_stream());
  // 3Bh while streaming is not allowed; transact sees the 92h between the B0s.
  auto r = host.transact(request_variant({180, 100}), kVariantReply, 2s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kRefused);
}

}  // namespace
}  // namespace yawscan
