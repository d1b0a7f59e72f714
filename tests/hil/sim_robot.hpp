// The simulated robot for HIL tests: yawscan-sim started in a test's directory, its endpoints
// line read, and the daemon configuration that connects yawscand to it (the LMS pty, the
// user-space CAN bus and GPIO chip, the amplifier on Modbus TCP, test-friendly priorities).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"

namespace yawscan::test {

inline const std::string kSim = kTools + "/sim/yawscan-sim";

// The first line of a file as a JSON object, or null while it is not complete.
inline nlohmann::json first_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line) && !line.empty() && line.back() == '}')
    return nlohmann::json::parse(line, nullptr, false);
  return nullptr;
}

// The last complete JSON line of a file that a process appends to (null while there is none).
inline nlohmann::json last_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '{' && line.back() == '}') last = line;
  }
  return last.empty() ? nlohmann::json(nullptr) : nlohmann::json::parse(last, nullptr, false);
}

// A number at a JSON pointer, or -1 when it is not there.
inline double number_at(const nlohmann::json& j, const std::string& pointer) {
  const nlohmann::json::json_pointer p(pointer);
  return j.contains(p) && j[p].is_number() ? j[p].get<double>() : -1.0;
}

class SimRobot {
 public:
  // Starts `yawscan-sim ARGS` (e.g. "--world box --seed 7 --route-delay 2") in DIR/sim, its bus
  // and chip named NAME + pid, and waits for its endpoints; check started() after.
  SimRobot(const std::filesystem::path& dir, const std::string& name, const std::string& args)
      : name_(name + std::to_string(::getpid())), out_((dir / "sim").string()) {
    const std::string lines = (dir / "sim.jsonl").string();
    process_ = std::make_unique<Process>(
        std::vector<std::string>{
            "/bin/sh", "-c",
            "exec " + kSim + " " + args + " --out " + out_ + " --name " + name_ + " > " + lines},
        std::map<std::string, std::string>{}, (dir / "sim.log").string());
    eventually([&] { return (endpoints_ = first_json_line(lines)).is_object(); }, kPatience);
  }

  bool started() const { return endpoints_.is_object(); }
  const nlohmann::json& endpoints() const { return endpoints_; }
  std::string truth_dir() const { return out_ + "/ground_truth"; }
  Process& process() { return *process_; }

  // The daemon's configuration for this robot; `servo` adds keys to the servo section (", k: v").
  // The caller appends the sections its test is about.
  std::string daemon_yaml(const std::string& control_socket, const std::string& servo = "") const {
    const std::string modbus = endpoints_.value("modbus", ":0");
    std::ostringstream y;
    y << "daemon: {control_socket: " << control_socket << "}\n"
      << "lms: {device: " << endpoints_.value("lms", "") << ", reconnect_ms: 200}\n"
      << "supervisor: {check_period_ms: 20, stall_timeout_ms: 5000}\n"
      << "memory: {prefault_heap_mib: 4}\n"
      << "threads:\n  lms_rx: {priority: 12}\n  can_rx: {priority: 12}\n"
      << "  gpio_rx: {priority: 11}\n  assembler: {priority: 10}\n"
      << "can: {backend: user, interface: " << name_ << "}\n"
      << "gpio: {backend: user, chip: " << name_ << "}\n"
      << "servo: {transport: tcp, port: " << modbus.substr(modbus.rfind(':') + 1) << servo << "}\n";
    return y.str();
  }
  // The base section that starts the dead reckoning at the route's start (clouds in the world
  // frame).
  std::string base_at_start_yaml() const {
    std::ostringstream y;
    y << "base: {initial_x_m: " << endpoints_["start"]["x_m"]
      << ", initial_y_m: " << endpoints_["start"]["y_m"]
      << ", initial_yaw_deg: " << endpoints_["start"]["yaw_deg"] << "}\n";
    return y.str();
  }

 private:
  std::string name_;
  std::string out_;
  nlohmann::json endpoints_;
  std::unique_ptr<Process> process_;
};

}  // namespace yawscan::test
