// yawscan-sim and yawscand as processes, as a user runs them: the simulator in the `box` world
// prints its endpoints, the daemon configured from them streams the LMS, aligns the drive and
// tracks the base driving its route; on SIGTERM the simulator writes its ground truth.
#include <signal.h>

#include <fstream>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;

const std::string kSim = kBin + "/tools/sim/yawscan-sim";

class SimWorld : public DaemonFixture {
 protected:
  nlohmann::json first_line(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    if (std::getline(in, line) && !line.empty() && line.back() == '}')
      return nlohmann::json::parse(line, nullptr, false);
    return nullptr;
  }
  double number(const nlohmann::json& j, const std::string& pointer) {
    const nlohmann::json::json_pointer p(pointer);
    return j.contains(p) && j[p].is_number() ? j[p].get<double>() : -1.0;
  }
};

TEST_F(SimWorld, TheDaemonScansTheBoxWorldWhileTheRobotDrivesAndTruthIsWritten) {
  const std::string out = (dir_ / "sim").string();
  const std::string name = "simworld" + std::to_string(::getpid());
  const std::string sim_out = (dir_ / "sim.jsonl").string();
  Process sim({"/bin/sh", "-c",
               "exec " + kSim + " --world box --seed 3 --out " + out + " --name " + name +
                   " --route-delay 1 --status-every 0.5 > " + sim_out},
              {}, (dir_ / "sim.log").string());
  nlohmann::json endpoints;
  ASSERT_TRUE(eventually([&] { return (endpoints = first_line(sim_out)).is_object(); }, kPatience));
  ASSERT_EQ(endpoints["world"], "box");

  const std::string modbus = endpoints["modbus"];
  std::ostringstream y;
  y << "daemon: {control_socket: " << socket_ << "}\n"
    << "lms: {device: " << endpoints["lms"].get<std::string>() << ", reconnect_ms: 200}\n"
    << "supervisor: {check_period_ms: 20, stall_timeout_ms: 5000}\n"
    << "memory: {prefault_heap_mib: 4}\n"
    << "threads:\n  lms_rx: {priority: 12}\n  can_rx: {priority: 12}\n"
    << "  gpio_rx: {priority: 11}\n  assembler: {priority: 10}\n"
    << "can: {backend: user, interface: " << name << "}\n"
    << "gpio: {backend: user, chip: " << name << "}\n"
    << "servo: {transport: tcp, port: " << modbus.substr(modbus.rfind(':') + 1)
    << ", speed_deg_s: 150}\n";
  write(y.str());
  start();

  // The scanner streams lines of the world, the drive turns with its clock aligned, the index
  // pulse matches the encoder, and the base's odometry follows the route.
  ASSERT_TRUE(eventually(
      [&] {
        const nlohmann::json s = status();
        return number(s, "/devices/lms/scans") > 100 &&
               s.contains(nlohmann::json::json_pointer("/assembler/drive/clock/locked")) &&
               s["assembler"]["drive"]["clock"]["locked"] == true &&
               number(s, "/assembler/drive/index/checked") >= 1 &&
               number(s, "/assembler/odometry/distance_m") > 0.3;
      },
      kPatience))
      << status().dump(1) << log();
  const nlohmann::json s = status();
  EXPECT_EQ(s["devices"]["lms"]["checksum_errors"], 0);
  EXPECT_EQ(s["assembler"]["drive"]["index"]["mismatches"], 0);

  sim.signal(SIGTERM);
  const auto code = sim.wait_exit(kPatience);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
  for (const char* f :
       {"trajectory.csv", "world_mesh.ply", "walls.json", "people.csv", "odometry_errors.csv"}) {
    auto text = drivers::read_file(out + "/ground_truth/" + f);
    ASSERT_TRUE(text) << f;
    EXPECT_FALSE(text->empty()) << f;
  }
  // The trajectory at >= 100 Hz over the run.
  auto traj = drivers::read_file(out + "/ground_truth/trajectory.csv");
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
