// The LMS host session against the simulated LMS 291 over a real pseudo-terminal, at the real
// byte timing: baud search and switching, configuration, variants, and streamed scans whose
// decoded ranges equal the simulator's ground truth exactly.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sstream>

#include "process.hpp"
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

TEST_F(LmsOverPty, At500kbaudTheLineKeepsUpWithEveryMirrorRevolution) {
  // 180 x 1 deg: 372-byte telegrams, 7.4 ms each at 500 kbaud, inside the 13.3 ms revolution:
  // a real unit sends every one. (The pty once paced a telegram a byte per wake-up once the
  // sender woke late, and sent 4 % of them.)
  start_sim();
  LmsHost host = open_host();
  const Baud none[] = {Baud::k9600};
  ASSERT_TRUE(host.find_unit(none));
  ASSERT_TRUE(host.set_baud(Baud::k500000));
  ASSERT_TRUE(host.set_variant({180, 100}));
  ASSERT_TRUE(host.start_stream());
  const auto before = sim_->counters();
  expect_exact_scans(host, 150, {180, 100}, Units::kCm);
  const auto after = sim_->counters();
  const auto sent = after.scans_sent - before.scans_sent;
  const auto dropped = after.scans_dropped - before.scans_dropped;
  std::printf("500 kbaud, 180 x 1: %llu scans sent, %llu dropped\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(dropped));
  EXPECT_LT(dropped, sent / 2) << "the simulated line cannot keep up with the mirror";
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

const std::string kCtl = std::string(YAWSCAN_TOOLS_DIR) + "/yawscanctl";

TEST_F(LmsOverPty, ProbeToolReportsTheUnit) {
  start_sim();
  const test::CommandResult r =
      test::run_command(kCtl + " lms probe --json --device " + sim_->path());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["type"], "LMS291;S05");
  EXPECT_EQ(j["firmware"], "X01.27");
  EXPECT_EQ(j["baud"], 9600);
  EXPECT_EQ(j["units"], "cm");
  EXPECT_EQ(j["variant"]["angle_deg"], 180);
  EXPECT_DOUBLE_EQ(j["variant"]["resolution_deg"].get<double>(), 0.5);
}

TEST_F(LmsOverPty, DumpToolPrintsTheSimulatedRangesExactly) {
  start_sim();
  const test::CommandResult r = test::run_command(
      kCtl + " lms dump --json --baud 38400 --variant 180x1 --count 3 --device " + sim_->path());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto truth = sim_->recent_scans();
  std::istringstream lines(r.output);
  std::string line;
  int scans = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["count"], 181);
    EXPECT_EQ(j["units"], "cm");
    EXPECT_DOUBLE_EQ(j["resolution_deg"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(j["start_deg"].get<double>(), 0.0);
    EXPECT_EQ(j["status"], 0x10);
    EXPECT_TRUE(j["t_ns"].is_number_integer());
    const auto& ranges = j["ranges_mm"];
    bool found = false;
    for (const auto& rec : truth) {
      if (rec.ranges_m.size() != ranges.size()) continue;
      bool same = true;
      for (std::size_t i = 0; i < ranges.size() && same; ++i) {
        const auto& want = rec.ranges_m[i];
        same = want ? (ranges[i].is_number() &&
                       ranges[i].get<std::int64_t>() == std::llround(*want * 1000.0))
                    : ranges[i].is_null();
      }
      found = found || same;
    }
    EXPECT_TRUE(found) << "scan " << scans << " is not one the simulator sent";
    ++scans;
  }
  EXPECT_EQ(scans, 3);
  EXPECT_EQ(sim_->baud(), Baud::k9600) << "dump must leave the unit at 9600";
}

}  // namespace
}  // namespace yawscan
