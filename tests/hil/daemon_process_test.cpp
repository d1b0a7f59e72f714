// yawscand as a real process: it starts, tells "systemd" (a notify socket of the test's) it is
// ready, answers yawscanctl status, feeds the watchdog, reloads on SIGHUP (keeping the old
// configuration when the new one is invalid) and stops on SIGTERM/SIGINT.
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"

namespace yawscan::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

class DaemonProcess : public DaemonFixture {
 protected:
  void SetUp() override {
    DaemonFixture::SetUp();
    write_config();
  }

  // A test config: low FIFO priorities (the machine is shared), this test's socket.
  void write_config(const std::string& can_rx = "{priority: 12}", const std::string& lms = "") {
    std::ostringstream y;
    y << "daemon:\n  control_socket: " << socket_ << "\n"
      << "lms: {device: " << (lms.empty() ? (dir_ / "no-lms").string() : lms)
      << ", reconnect_ms: 100, baud: 38400}\n"
      << "supervisor: {check_period_ms: 20, stall_timeout_ms: 2000}\n"
      << "stream: {port: 0}\n"  // tests run in parallel: never the default port
      << "memory: {prefault_heap_mib: 4}\n"
      << "threads:\n"
      << "  lms_rx: {priority: 12}\n  can_rx: " << can_rx << "\n"
      << "  gpio_rx: {priority: 11}\n  assembler: {priority: 10}\n";
    write(y.str());
  }
};

std::uint64_t total_heartbeats(const nlohmann::json& s) {
  std::uint64_t sum = 0;
  for (const auto& t : s.value("threads", nlohmann::json::array()))
    sum += t.value("heartbeat", 0ULL);
  return sum;
}

TEST_F(DaemonProcess, StartsAnswersStatusAndStopsOnSigterm) {
  start();
  const nlohmann::json s = status();
  ASSERT_TRUE(s.value("ok", false)) << s.dump();
  EXPECT_EQ(s["pid"].get<int>(), daemon_->pid());
  ASSERT_EQ(s["threads"].size(), 4u);
  std::vector<std::string> names;
  for (const auto& t : s["threads"]) names.push_back(t["name"]);
  EXPECT_THAT(names, ::testing::ElementsAre("lms_rx", "can_rx", "gpio_rx", "assembler"));
  // Four log rings, the LMS scan ring, five CAN sample rings, the index-edge ring, the
  // assembler's point stream and its finished clouds.
  EXPECT_EQ(s["rings"].size(), 13u);
  // No scanner at the configured path: the daemon runs on and says why.
  EXPECT_EQ(s["devices"]["lms"]["state"], "connecting");
  EXPECT_THAT(s["devices"]["lms"]["error"].get<std::string>(), HasSubstr("no-lms"));
  EXPECT_EQ(s["config"]["generation"], 1);

  // Heartbeats advance: the threads really run.
  const std::uint64_t before = total_heartbeats(s);
  EXPECT_TRUE(eventually([&] { return total_heartbeats(status()) > before + 40; }, kPatience));

  // The human-readable form names every thread.
  const CommandResult human = run_command(kCtl + " status --socket " + socket_);
  EXPECT_EQ(human.code, 0);
  EXPECT_THAT(human.output, HasSubstr("assembler"));

  const auto t0 = std::chrono::steady_clock::now();
  daemon_->signal(SIGTERM);
  const auto code = daemon_->wait_exit(kPatience);
  const auto stop_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  ASSERT_TRUE(code.has_value()) << "did not stop\n" << log();
  EXPECT_EQ(*code, 0) << log();
  std::printf("SIGTERM to exit: %lld ms\n", static_cast<long long>(stop_ms.count()));
  EXPECT_TRUE(notify_->wait_for("STOPPING=1", 1s));
  EXPECT_FALSE(fs::exists(socket_)) << "the control socket was left behind";
  EXPECT_THAT(log(), HasSubstr("SIGTERM: stopping"));
}

TEST_F(DaemonProcess, SigintStopsItToo) {
  start();
  daemon_->signal(SIGINT);
  const auto code = daemon_->wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
}

TEST_F(DaemonProcess, FeedsTheWatchdogWhileEveryThreadBeats) {
  start({{"WATCHDOG_USEC", "200000"}});
  // Half the interval: about ten per second.
  EXPECT_TRUE(eventually(
      [&] {
        notify_->wait_for("WATCHDOG=1-never", 50ms);  // drains what has arrived
        return notify_->count("WATCHDOG=1") >= 5;
      },
      kPatience));
  const nlohmann::json s = status();
  EXPECT_TRUE(s["watchdog"]["enabled"].get<bool>());
  EXPECT_EQ(s["watchdog"]["interval_us"], 200000);
  EXPECT_GE(s["watchdog"]["sent"].get<int>(), 5);
  EXPECT_TRUE(s["watchdog"]["stalled"].empty());
}

TEST_F(DaemonProcess, ReloadsOnSighupAndKeepsTheOldConfigWhenTheNewIsInvalid) {
  start();
  ASSERT_EQ(status()["threads"].size(), 4u);

  write_config("{enabled: false}");  // can_rx off: the pipeline restarts with three threads
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(eventually([&] { return status()["config"]["generation"] == 2; }, kPatience))
      << log();
  nlohmann::json s = status();
  EXPECT_EQ(s["threads"].size(), 3u);
  EXPECT_TRUE(s["config"]["last_reload"]["ok"].get<bool>());
  EXPECT_TRUE(notify_->wait_for("RELOADING=1", 1s));

  // An invalid file: logged with file, line and key; generation and threads stay.
  std::ofstream(config_) << "threads:\n  lms_rx:\n    priority: 500\n";
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(
      eventually([&] { return status()["config"]["last_reload"]["ok"] == false; }, kPatience))
      << log();
  s = status();
  EXPECT_EQ(s["config"]["generation"], 2);
  EXPECT_EQ(s["threads"].size(), 3u);
  EXPECT_THAT(s["config"]["last_reload"]["error"].get<std::string>(),
              HasSubstr(config_ + ":3:15: threads.lms_rx.priority: 500 is out of range [1, 99]"));
  EXPECT_TRUE(daemon_->running());
  EXPECT_THAT(log(), HasSubstr("reload refused"));

  daemon_->signal(SIGTERM);
  const auto code = daemon_->wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
}

TEST_F(DaemonProcess, ASecondDaemonOnTheSameSocketRefusesToStart) {
  start();
  Process second({kDaemon, "--config", config_}, {}, (dir_ / "second.log").string());
  const auto code = second.wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 1);
  std::ifstream in(dir_ / "second.log");
  EXPECT_THAT(std::string(std::istreambuf_iterator<char>(in), {}), HasSubstr("already answers"));
  EXPECT_TRUE(status().value("ok", false)) << "the first daemon must be unharmed";
}

// The daemon with a simulated LMS 291 (yawscan-sim-lms as its own process on a pty): it finds the
// unit, switches to 38400, streams; when the simulator vanishes it notices, and when a new one
// appears at the same path it is back to streaming quickly.
TEST_F(DaemonProcess, StreamsFromTheSimulatedLmsAndRecoversFromUnplugAndReplug) {
  const std::string link = (dir_ / "lms291").string();
  const std::string sim = kTools + "/sim/yawscan-sim-lms";
  auto start_sim = [&] {
    auto p = std::make_unique<Process>(std::vector<std::string>{sim, "--link", link},
                                       std::map<std::string, std::string>{},
                                       (dir_ / "sim.log").string());
    EXPECT_TRUE(eventually([&] { return fs::exists(link); }, kPatience));
    return p;
  };
  auto sim1 = start_sim();
  write_config("{priority: 12}", link);
  start();
  auto lms = [&] { return status()["devices"]["lms"]; };
  ASSERT_TRUE(eventually([&] { return lms()["state"] == "streaming"; }, kPatience))
      << lms().dump() << log();
  ASSERT_TRUE(eventually([&] { return lms()["scans"].get<int>() >= 5; }, kPatience))
      << lms().dump();
  const auto l = lms();
  EXPECT_EQ(l["unit"]["type"], "LMS291;S05");
  EXPECT_EQ(l["unit"]["baud"], 38400);
  EXPECT_EQ(l["unit"]["variant"], "180x1");
  EXPECT_EQ(l["unit"]["units"], "mm");
  EXPECT_EQ(l["checksum_errors"], 0);

  // Unplug: the pty vanishes.
  sim1->signal(SIGTERM);
  ASSERT_TRUE(sim1->wait_exit(kPatience).has_value());
  fs::remove(link);
  ASSERT_TRUE(eventually([&] { return lms()["state"] != "streaming"; }, kPatience)) << lms().dump();
  // Replug: a new unit (at power-up: 9600, cm) at the same path.
  const auto before = lms()["scans"].get<int>();
  auto sim2 = start_sim();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually(
      [&] { return lms()["state"] == "streaming" && lms()["scans"].get<int>() > before; },
      kPatience))
      << lms().dump() << log();
  const auto back_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  std::printf("replug to streaming: %lld ms\n", static_cast<long long>(back_ms.count()));
  EXPECT_EQ(lms()["reconnects"], 1);

  daemon_->signal(SIGTERM);
  const auto code = daemon_->wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << log();
  // The daemon left the unit as found at power-up: 9600 baud, not streaming.
  const CommandResult probe = run_command(kCtl + " lms probe --json --device " + link);
  ASSERT_EQ(probe.code, 0) << probe.output;
  const auto unit = nlohmann::json::parse(probe.output);
  EXPECT_EQ(unit["baud"], 9600);
  EXPECT_EQ(unit["operating_mode"], 0x25);
}

// Everything the simulated line can do wrong at once: flipped and lost bytes, garbage bursts,
// stalls of the scan stream and an unplug. The daemon counts each and keeps streaming.
TEST_F(DaemonProcess, KeepsStreamingThroughInjectedFaults) {
  const std::string link = (dir_ / "lms291").string();
  Process sim({kTools + "/sim/yawscan-sim-lms", "--link", link, "--seed", "3", "--flip", "0.0005",
               "--drop", "0.0005", "--garbage-every", "0.5", "--stall-every", "3", "--stall-for",
               "1", "--unplug-every", "6", "--unplug-for", "0.5"},
              {}, (dir_ / "sim.log").string());
  ASSERT_TRUE(eventually([&] { return fs::exists(link); }, kPatience));
  write_config("{priority: 12}", link);
  start();
  auto lms = [&] { return status()["devices"]["lms"]; };
  ASSERT_TRUE(eventually(
      [&] {
        const auto l = lms();
        return l["stalls"].get<int>() >= 1 && l["reconnects"].get<int>() >= 1 &&
               l["checksum_errors"].get<int>() + l["resyncs"].get<int>() > 0;
      },
      std::chrono::seconds(60)))
      << lms().dump() << log();
  // And it streams again after all of them.
  const int before = lms()["scans"].get<int>();
  EXPECT_TRUE(eventually([&] { return lms()["scans"].get<int>() >= before + 5; }, kPatience))
      << lms().dump();
  std::printf("faults: %s\n", lms().dump().c_str());
  daemon_->signal(SIGTERM);
  const auto code = daemon_->wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << log();
}

TEST(DaemonCommandLine, CheckValidatesAndNamesLineAndKey) {
  const fs::path dir = fs::temp_directory_path() / ("yawscand_check_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string good = (dir / "good.yaml").string();
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(good) << "log: {level: warn}\n";
  std::ofstream(bad) << "log:\n  level: warn\n  colour: true\nmemory:\n  lock: sometimes\n";

  EXPECT_EQ(run_command(kDaemon + " --check --config " + good).code, 0);
  const CommandResult r = run_command(kDaemon + " --check --config " + bad);
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.output, HasSubstr(bad + ":3:3: log.colour: unknown key"));
  EXPECT_THAT(r.output,
              HasSubstr(bad + ":5:9: memory.lock: expected true or false, got 'sometimes'"));

  const CommandResult v = run_command(kCtl + " config validate " + bad);
  EXPECT_EQ(v.code, 3);
  EXPECT_EQ(v.output, r.output);
  EXPECT_THAT(run_command(kDaemon + " --version").output, HasSubstr("yawscand "));
  EXPECT_EQ(run_command(kDaemon + " --no-such-flag").code, 2);
  fs::remove_all(dir);
}

TEST(CtlCommandLine, ConfigSetWritesAtomicallyAndRefusesBadValues) {
  const fs::path dir = fs::temp_directory_path() / ("yawscanctl_set_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "c.yaml").string();
  fs::copy_file(std::string(YAWSCAN_SOURCE_DIR) + "/config/yawscand.yaml", file,
                fs::copy_options::overwrite_existing);

  CommandResult r =
      run_command(kCtl + " config set " + file + " threads.assembler.priority=65 log.level=warn");
  EXPECT_EQ(r.code, 0) << r.output;
  r = run_command(kCtl + " config show " + file);
  EXPECT_THAT(r.output, HasSubstr("priority: 65"));
  EXPECT_THAT(r.output, HasSubstr("level: warn"));

  r = run_command(kCtl + " config set " + file + " threads.assembler.priority=0");
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.output, HasSubstr("threads.assembler.priority: 0 is out of range [1, 99]"));
  EXPECT_THAT(run_command(kCtl + " config show " + file).output,
              HasSubstr("priority: 65"));  // unchanged

  r = run_command(kCtl + " status --socket " + (dir / "nobody.sock").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("is yawscand running?"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace yawscan::test
