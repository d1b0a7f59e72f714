// yawscan-sim and yawscand as processes, as a user runs them: the simulator in the `box` world
// prints its endpoints, the daemon configured from them streams the LMS, aligns the drive and
// tracks the base driving its route; on SIGTERM the simulator writes its ground truth.
#include <signal.h>

#include <fstream>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "sim_robot.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;

class SimWorld : public DaemonFixture {};

TEST_F(SimWorld, TheDaemonScansTheBoxWorldWhileTheRobotDrivesAndTruthIsWritten) {
  SimRobot sim(dir_, "simworld", "--world box --seed 3 --route-delay 1");
  ASSERT_TRUE(sim.started());
  const nlohmann::json& endpoints = sim.endpoints();
  ASSERT_EQ(endpoints["world"], "box");
  std::ostringstream y;
  y << sim.daemon_yaml(socket_, ", speed_deg_s: 150") << "stream: {port: 0}\n";
  write(y.str());
  start();

  // The scanner streams lines of the world, the drive turns with its clock aligned, the index
  // pulse matches the encoder, and the base's odometry follows the route.
  ASSERT_TRUE(eventually(
      [&] {
        const nlohmann::json s = status();
        return number_at(s, "/devices/lms/scans") > 100 &&
               s.contains(nlohmann::json::json_pointer("/assembler/drive/clock/locked")) &&
               s["assembler"]["drive"]["clock"]["locked"] == true &&
               number_at(s, "/assembler/drive/index/checked") >= 1 &&
               number_at(s, "/assembler/odometry/distance_m") > 0.3;
      },
      kPatience))
      << status().dump(1) << log();
  const nlohmann::json s = status();
  EXPECT_EQ(s["devices"]["lms"]["checksum_errors"], 0);
  EXPECT_EQ(s["assembler"]["drive"]["index"]["mismatches"], 0);

  sim.process().signal(SIGTERM);
  const auto code = sim.process().wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
  for (const char* f :
       {"trajectory.csv", "world_mesh.ply", "walls.json", "people.csv", "odometry_errors.csv"}) {
    auto text = drivers::read_file(sim.truth_dir() + "/" + f);
    ASSERT_TRUE(text) << f;
    EXPECT_FALSE(text->empty()) << f;
  }
  // The trajectory at >= 100 Hz over the run.
  auto traj = drivers::read_file(sim.truth_dir() + "/trajectory.csv");
  std::istringstream lines(*traj);
  std::string line, last;
  std::size_t rows = 0;
  std::getline(lines, line);
  EXPECT_THAT(line, ::testing::StartsWith("t_s,mono_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad"));
  while (std::getline(lines, line)) {
    ++rows;
    last = line;
  }
  const double duration = std::stod(last.substr(0, last.find(',')));
  EXPECT_GE(static_cast<double>(rows) / duration, 95.0) << rows << " rows in " << duration << " s";
}

}  // namespace
}  // namespace yawscan::test
