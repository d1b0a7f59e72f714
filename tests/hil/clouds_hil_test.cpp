// 3D scans while driving, end to end: yawscan-sim drives the robot through a world (with a
// tilted drive axis and a range bias: systematic errors the daemon is calibrated for), yawscand
// assembles move-compensated clouds and records the session; `yawscanctl eval cloud` scores them
// against the simulator's ground truth, `yawscanctl replay` reproduces them byte for byte, and a
// replay without the calibration is measurably worse.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "sim_robot.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class Clouds : public DaemonFixture {
 protected:
  static double number(const nlohmann::json& j, const std::string& pointer) {
    return number_at(j, pointer);
  }
  static std::vector<std::string> files(const std::string& dir, const std::string& ext) {
    std::vector<std::string> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ext) out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  static std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += " " + x;
    return s;
  }
  nlohmann::json eval(const std::vector<std::string>& clouds) {
    const CommandResult r =
        run_command(kCtl + " eval cloud --json --truth " + truth_ + joined(clouds));
    EXPECT_EQ(r.code, 0) << r.output;
    return nlohmann::json::parse(r.output, nullptr, false);
  }

  // Runs the simulator and the daemon until `scans` complete scans are written, then stops both.
  void run(const std::string& pattern, int scans) {
    clouds_ = (dir_ / "clouds").string();
    sessions_ = (dir_ / "sessions").string();
    SimRobot sim(dir_, "clouds",
                 "--world box --seed 5 --pattern " + pattern +
                     " --route-delay 2 --route-speed 0.5 --route-turn-deg-s 30"
                     " --axis-roll-deg 0.4 --axis-pitch-deg -0.3 --range-bias-m 0.03");
    ASSERT_TRUE(sim.started());
    truth_ = sim.truth_dir();
    std::ostringstream y;
    y << sim.daemon_yaml(socket_) << sim.base_at_start_yaml() << "stream: {port: 0}\n"
      << "scanner: {pattern: " << pattern
      << ", axis_roll_deg: 0.4, axis_pitch_deg: -0.3, range_bias_m: 0.03}\n"
      << "clouds: {out_dir: " << clouds_ << ", formats: [ply, 3dtk]}\n"
      << "recording: {enabled: true, dir: " << sessions_ << "}\n";
    write(y.str());
    start();
    ASSERT_TRUE(eventually([&] { return static_cast<int>(files(clouds_, ".ply").size()) >= scans; },
                           2 * kPatience))
        << status().dump(1) << log();
    const nlohmann::json s = status();
    // A line whose drive angles or poses are not known when it is assembled is dropped and
    // counted; on a loaded machine (TSan, without real-time scheduling) a few are. More is a fault.
    const double lines = number(s, "/assembler/scans/lines");
    EXPECT_LE(number(s, "/assembler/scans/lines_no_drive"), 0.01 * lines) << s.dump(1);
    EXPECT_LE(number(s, "/assembler/scans/lines_no_pose"), 0.01 * lines) << s.dump(1);
    EXPECT_GT(number(s, "/assembler/scans/lines_used"), 0.98 * lines) << s.dump(1);
    EXPECT_EQ(number(s, "/clouds/failed"), 0) << s.dump(1);
    EXPECT_EQ(number(s, "/recording/lost"), 0) << s.dump(1);
    daemon_->signal(SIGTERM);
    ASSERT_EQ(daemon_->wait_exit(kPatience), 0) << log();
    sim.process().signal(SIGTERM);
    ASSERT_EQ(sim.process().wait_exit(kPatience), 0);
    ASSERT_TRUE(fs::exists(truth_ + "/world_mesh.ply"));
  }

  std::string truth_, clouds_, sessions_;
};

TEST_F(Clouds, YawingScansAreAccurateReplayAndNeedCalibration) {
  run("yawing", 2);
  if (HasFatalFailure()) return;
  const std::vector<std::string> made = files(clouds_, ".ply");
  ASSERT_GE(made.size(), 2u);
  EXPECT_EQ(files(clouds_, ".3d").size(), made.size());
  EXPECT_EQ(files(clouds_, ".pose").size(), made.size());

  // Accurate: the made clouds lie on the true surfaces within the LMS's own noise (~1 cm), and
  // clearly better than without move compensation.
  const nlohmann::json e = eval(made);
  ASSERT_TRUE(e.is_object()) << e;
  const nlohmann::json& total = e["total"];
  EXPECT_GT(number(total, "/evaluated"), 50000) << total.dump(1);
  EXPECT_LT(number(total, "/made_rms_m"), 0.02) << total.dump(1);
  EXPECT_LT(number(total, "/made_p95_m"), 0.03) << total.dump(1);
  EXPECT_GT(number(total, "/uncompensated_rms_m"), 2 * number(total, "/made_rms_m"))
      << total.dump(1);

  // Replay: the same inputs through the same assembler give byte-identical files.
  const std::vector<std::string> sessions = [&] {
    std::vector<std::string> v;
    for (const auto& d : fs::directory_iterator(sessions_)) v.push_back(d.path().string());
    return v;
  }();
  ASSERT_EQ(sessions.size(), 1u);
  const std::string again = (dir_ / "replay").string();
  const CommandResult r = run_command(kCtl + " replay " + sessions[0] + " --out " + again);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<std::string> replayed = files(again, ".ply");
  ASSERT_GE(replayed.size(), made.size());
  for (const std::string& f : made) {
    const std::string name = fs::path(f).filename().string();
    const auto a = drivers::read_file(f);
    const auto b = drivers::read_file(again + "/" + name);
    ASSERT_TRUE(a && b) << name;
    EXPECT_TRUE(*a == *b) << name << " differs after replay";
  }

  // Without the calibration (the drive axis's tilt and the range bias) the same data is worse.
  const std::string uncalibrated = (dir_ / "uncalibrated").string();
  const CommandResult u =
      run_command(kCtl + " replay " + sessions[0] + " --out " + uncalibrated +
                  " --set scanner.axis_roll_deg=0 --set scanner.axis_pitch_deg=0"
                  " --set scanner.range_bias_m=0");
  ASSERT_EQ(u.code, 0) << u.output;
  const nlohmann::json eu = eval(files(uncalibrated, ".ply"));
  EXPECT_GT(number(eu, "/total/made_rms_m"), 1.5 * number(total, "/made_rms_m"))
      << eu["total"].dump(1);
}

TEST_F(Clouds, YawingTopScansEvery180Degrees) {
  run("yawing_top", 3);
  if (HasFatalFailure()) return;
  const std::vector<std::string> made = files(clouds_, ".ply");
  ASSERT_GE(made.size(), 3u);
  const nlohmann::json e = eval(made);
  ASSERT_TRUE(e.is_object()) << e;
  EXPECT_LT(number(e, "/total/made_rms_m"), 0.02) << e["total"].dump(1);
  // Half a turn per scan: about 180 lines of 1 deg, each point above the scanner's fan base.
  for (const nlohmann::json& c : e["clouds"]) {
    EXPECT_GT(number(c, "/points"), 10000) << c.dump(1);
  }
}

}  // namespace
}  // namespace yawscan::test
