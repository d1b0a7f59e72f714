// The control commands on a running yawscand fed by yawscan-sim, through the real yawscanctl:
// scan stop/start (servo set point and LMS lines), a pattern and resolution switch that keeps the
// stopped state across the pipeline restart, save of the latest scan, config get/apply/reload
// with refusals naming the key, and the flat counters. One daemon start for all (the machine is
// small): the steps build on each other in order.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "sim_robot.hpp"
#include "yawscan/drivers/cloud_files.hpp"

namespace yawscan::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class Control : public DaemonFixture {
 protected:
  double stat(const std::string& pointer) { return number_at(status(), pointer); }
  // `config get KEY --json`'s value.
  nlohmann::json get(const std::string& key) {
    const nlohmann::json r = ctl_json("config get " + key + " --json");
    return r.is_object() && r.contains("value") ? r["value"] : r;
  }
};

TEST_F(Control, CommandsSteerTheRunningDaemon) {
  // The robot stands (its route starts after an hour): only the scanner moves.
  SimRobot sim(dir_, "ctl", "--world box --seed 7 --route-delay 3600");
  ASSERT_TRUE(sim.started());
  std::ostringstream y;
  y << sim.daemon_yaml(socket_) << sim.base_at_start_yaml() << "scanner: {pattern: yawing}\n"
    << "stream: {enabled: false, port: 5999}\n"
    << "log: {level: info}\n";  // clouds.out_dir unset: the daemon writes no clouds itself
  write(y.str());
  start();
  const std::string saved = (dir_ / "saved").string();

  // save: refused without a directory, and before any scan has finished (one takes 4.8 s).
  CommandResult r = ctl("scan save");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("clouds.out_dir"));
  r = ctl("scan save --dir " + saved);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no 3D scan has finished"));

  ASSERT_TRUE(eventually([&] { return stat("/assembler/scans/lines_used") > 50; }, kPatience))
      << status().dump(1) << log();

  // counters: every number flat, rings and threads among them; the prefix filters.
  const nlohmann::json counters = ctl_json("counters --json");
  ASSERT_TRUE(counters.contains("counters")) << counters;
  const nlohmann::json& c = counters["counters"];
  for (const char* k :
       {"rings.lms_rx.scans.pushed", "rings.lms_rx.scans.dropped", "threads.assembler.overruns",
        "threads.lms_rx.cycles", "devices.can.frames.drive.lost", "assembler.scans.lines_used"}) {
    EXPECT_TRUE(c.contains(k) && c[k].is_number()) << k << "\n" << c.dump(1);
  }
  const nlohmann::json rings = ctl_json("counters --prefix rings. --json");
  ASSERT_TRUE(rings.contains("counters")) << rings;
  EXPECT_GE(rings["counters"].size(), 10u);
  for (const auto& [key, value] : rings["counters"].items()) EXPECT_EQ(key.rfind("rings.", 0), 0u);

  // config get / apply: a harmless key changes and the generation counts it; a refusal names
  // the key and changes nothing; the stream section waits for the next start.
  EXPECT_EQ(get("stream.port"), 5999);
  EXPECT_EQ(get("log.level"), "info");
  EXPECT_EQ(stat("/config/generation"), 1);
  r = ctl("config apply log.level=debug");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not written to " + config_));
  EXPECT_EQ(get("log.level"), "debug");
  nlohmann::json s = status();
  EXPECT_EQ(number_at(s, "/config/generation"), 2);
  EXPECT_EQ(s["config"]["unsaved"], nlohmann::json({"log.level=debug"}));
  r = ctl("config apply scanner.shadow_filter_deg=99");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("scanner.shadow_filter_deg"));
  r = ctl("config apply scanner.no_such_key=1");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("scanner.no_such_key"));
  EXPECT_EQ(stat("/config/generation"), 2);
  r = ctl("config apply stream.port=6000");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("next start"));
  EXPECT_EQ(get("stream.port"), 5999);

  // scan stop: set point 0, lines taken but not used.
  r = ctl("scan stop");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(stat("/devices/servo/set_point_deg_s"), 0.0);
  EXPECT_EQ(status()["assembler"]["scans"]["paused"], true);
  // Lines taken before the stop may still be waiting for their drive angles: let them pass.
  ASSERT_TRUE(eventually([&] { return stat("/assembler/scans/lines_paused") >= 40; }, kPatience))
      << status().dump(1);
  s = status();
  const double used = number_at(s, "/assembler/scans/lines_used");
  const double paused = number_at(s, "/assembler/scans/lines_paused");
  ASSERT_TRUE(
      eventually([&] { return stat("/assembler/scans/lines_paused") >= paused + 75; }, kPatience));
  EXPECT_EQ(stat("/assembler/scans/lines_used"), used);

  // scan pattern: yawing_top at 0.5 deg, the pipeline restarted: still stopped.
  r = ctl("scan pattern yawing_top --variant 180x0.5");
  ASSERT_EQ(r.code, 0) << r.output << log();
  const nlohmann::json state = ctl_json("scan status --json");
  EXPECT_EQ(state["pattern"], "yawing_top") << state;
  EXPECT_EQ(state["variant"], "180x0.5") << state;
  EXPECT_EQ(state["paused"], true) << state;
  EXPECT_EQ(state["generation"], 4) << state;
  EXPECT_EQ(get("scanner.pattern"), "yawing_top");
  EXPECT_EQ(stat("/devices/servo/set_point_deg_s"), 0.0);
  ASSERT_TRUE(eventually(
      [&] {
        s = status();
        return number_at(s, "/assembler/scans/lines_paused") > 20 &&
               s["devices"]["lms"]["unit"].value("variant", "") == "180x0.5";
      },
      kPatience))
      << status().dump(1) << log();
  EXPECT_EQ(number_at(s, "/assembler/scans/lines_used"), 0);

  // scan start: the scanning speed again, lines used, and scans of the new pattern finish.
  r = ctl("scan start");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json started = ctl_json("scan status --json");
  EXPECT_EQ(started["paused"], false) << started;
  EXPECT_GT(number_at(started, "/set_point_deg_s"), 0.0) << started;
  EXPECT_EQ(number_at(started, "/set_point_deg_s"), number_at(started, "/scanning_speed_deg_s"));
  ASSERT_TRUE(eventually([&] { return stat("/assembler/scans/scans") >= 1; }, 2 * kPatience))
      << status().dump(1) << log();
  EXPECT_GT(stat("/assembler/scans/lines_used"), 0);

  // save: the latest scan in three formats, files that read back.
  nlohmann::json save;
  ASSERT_TRUE(eventually(
      [&] {
        save = ctl_json("scan save --dir " + saved +
                        " --format ply --format pcd --format 3dtk --json");
        return save.contains("files");
      },
      kPatience))
      << save;
  ASSERT_EQ(save["files"].size(), 4u) << save;  // .ply, .pcd, .3d + .pose
  EXPECT_GT(save["points"].get<std::size_t>(), 1000u);
  for (const auto& f : save["files"]) {
    const std::string path = f.get<std::string>();
    EXPECT_EQ(fs::path(path).parent_path(), fs::path(saved)) << path;
    ASSERT_TRUE(fs::exists(path)) << path;
    if (fs::path(path).extension() == ".pose") continue;
    auto cloud = drivers::read_cloud(path);
    ASSERT_TRUE(cloud) << cloud.error().message;
    EXPECT_EQ(cloud->size(), save["points"].get<std::size_t>()) << path;
    EXPECT_EQ(cloud->index, save["index"].get<std::uint64_t>()) << path;
  }

  // config reload: back to the file (pattern, variant, log level), the pipeline restarted.
  r = ctl("config reload --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json reload = nlohmann::json::parse(r.output, nullptr, false);
  EXPECT_EQ(reload["generation"], 5) << reload;
  EXPECT_EQ(reload["restarted"], true) << reload;
  EXPECT_EQ(get("scanner.pattern"), "yawing");
  EXPECT_EQ(get("lms.variant"), "180x1");
  EXPECT_EQ(get("log.level"), "info");
  s = status();
  EXPECT_TRUE(s["config"]["unsaved"].empty()) << s["config"];
  EXPECT_EQ(s["config"]["last_reload"]["ok"], true);
  ASSERT_TRUE(eventually([&] { return stat("/assembler/scans/lines_used") > 20; }, kPatience))
      << status().dump(1);

  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait_exit(kPatience), 0) << log();
  sim.process().signal(SIGTERM);
  EXPECT_TRUE(sim.process().wait_exit(kPatience).has_value());
}

}  // namespace
}  // namespace yawscan::test
