// 2D mapping while driving, end to end: yawscan-sim drives the robot around the box world,
// yawscand (map2d.enabled) turns every finished 3D scan into a virtual 2D scan and integrates its
// line segments with the EKF SLAM; at stop it writes map.json / .svg / .png. `yawscanctl eval
// map2d` scores the map against the true walls and trajectory, and `yawscanctl map2d --session`
// makes the same map again from the recorded session.
#include <signal.h>

#include <filesystem>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "sim_robot.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class Map2d : public DaemonFixture {};

TEST_F(Map2d, DrivingMakesAConsistentLineMapThatReplaysIdentically) {
  const std::string map_dir = (dir_ / "map").string();
  const std::string sessions = (dir_ / "sessions").string();
  const std::string sim_lines = (dir_ / "sim.jsonl").string();
  SimRobot sim(dir_, "map2d",
               "--world box --seed 3 --pattern yawing_top --status-every 1"
               " --route-delay 2 --route-speed 0.2 --route-turn-deg-s 30");
  ASSERT_TRUE(sim.started());
  std::ostringstream y;
  y << sim.daemon_yaml(socket_) << sim.base_at_start_yaml() << "stream: {port: 0}\n"
    << "scanner: {pattern: yawing_top}\n"
    << "map2d: {enabled: true, out_dir: " << map_dir << ", write_period_s: 1}\n"
    << "recording: {enabled: true, dir: " << sessions << "}\n";
  write(y.str());
  start();
  // While it drives, the map grows and is written periodically.
  ASSERT_TRUE(
      eventually([&] { return number_at(status(), "/map2d/features") >= 4; }, 4 * kPatience))
      << status().dump(1) << log();
  ASSERT_TRUE(eventually([&] { return fs::exists(map_dir + "/map.json"); }, kPatience));
  ASSERT_TRUE(eventually(
      [&] {
        const nlohmann::json s = last_json_line(sim_lines);
        return s.is_object() && s.contains("route") && s["route"].value("done", false);
      },
      6 * kPatience))
      << last_json_line(sim_lines).dump(1);
  const nlohmann::json s = status();
  EXPECT_EQ(number_at(s, "/map2d/dropped"), 0) << s.dump(1);
  EXPECT_EQ(number_at(s, "/map2d/write_failures"), 0) << s.dump(1);
  EXPECT_GE(number_at(s, "/map2d/scans"), 8) << s.dump(1);
  daemon_->signal(SIGTERM);
  ASSERT_EQ(daemon_->wait_exit(kPatience), 0) << log();
  sim.process().signal(SIGTERM);
  ASSERT_EQ(sim.process().wait_exit(kPatience), 0);
  for (const char* f : {"/map.json", "/map.svg", "/map.png"}) {
    EXPECT_TRUE(fs::exists(map_dir + f)) << f;
  }

  // Scored against the truth: the room's walls mapped, nothing spurious, a consistent pose.
  const CommandResult e = run_command(kCtl + " eval map2d --json --truth " + sim.truth_dir() + " " +
                                      map_dir + "/map.json");
  ASSERT_EQ(e.code, 0) << e.output;
  const nlohmann::json ev = nlohmann::json::parse(e.output, nullptr, false);
  ASSERT_TRUE(ev.is_object()) << e.output;
  EXPECT_GT(number_at(ev, "/coverage"), 0.9) << ev.dump(1);
  EXPECT_LT(number_at(ev, "/spurious"), 0.05) << ev.dump(1);
  EXPECT_LT(number_at(ev, "/slam/rms_m"), 0.05) << ev.dump(1);

  // The session again, offline: the same map.
  std::vector<std::string> recorded;
  for (const auto& d : fs::directory_iterator(sessions)) recorded.push_back(d.path().string());
  ASSERT_EQ(recorded.size(), 1u);
  const std::string again = (dir_ / "again").string();
  const CommandResult r =
      run_command(kCtl + " map2d --json --session " + recorded[0] + " --out " + again);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = drivers::read_file(map_dir + "/map.json");
  const auto b = drivers::read_file(again + "/map.json");
  ASSERT_TRUE(a && b);
  const nlohmann::json ja = nlohmann::json::parse(*a, nullptr, false);
  const nlohmann::json jb = nlohmann::json::parse(*b, nullptr, false);
  EXPECT_EQ(ja["features"], jb["features"]);
  EXPECT_EQ(ja["path"], jb["path"]);
}

}  // namespace
}  // namespace yawscan::test
