// A gpio-sim chip made through configfs for one test, with the three lines the daemon uses
// named as on the robot; inputs driven through sysfs `pull`, outputs read through `value`
// (Documentation/admin-guide/gpio/gpio-sim.rst). Removed again when the test ends.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace yawscan::test {

class GpioSim {
 public:
  // Lines 0.. get `names`; the bank's label is `label`.
  GpioSim(std::string device, std::string label, std::vector<std::string> names)
      : dir_("/sys/kernel/config/gpio-sim/" + std::move(device)), names_(std::move(names)) {
    namespace fs = std::filesystem;
    fs::create_directory(dir_);
    fs::create_directory(dir_ + "/bank0");
    put(dir_ + "/bank0/label", label);
    put(dir_ + "/bank0/num_lines", std::to_string(names_.size() + 1));  // one spare, unnamed
    for (std::size_t i = 0; i < names_.size(); ++i) {
      fs::create_directory(line_dir(i));
      put(line_dir(i) + "/name", names_[i]);
    }
    live(true);
  }
  ~GpioSim() {
    namespace fs = std::filesystem;
    if (live_) live(false);
    std::error_code ec;
    for (std::size_t i = 0; i < names_.size(); ++i) fs::remove(line_dir(i), ec);
    fs::remove(dir_ + "/bank0", ec);
    fs::remove(dir_, ec);
  }
  GpioSim(const GpioSim&) = delete;
  GpioSim& operator=(const GpioSim&) = delete;

  void live(bool on) {
    put(dir_ + "/live", on ? "1" : "0");
    live_ = on;
    if (on) {
      chip_ = get(dir_ + "/bank0/chip_name");
      sysfs_ = "/sys/devices/platform/" + get(dir_ + "/dev_name") + "/" + chip_;
    }
  }
  bool ok() const { return !chip_.empty() && std::filesystem::exists(sysfs_); }
  const std::string& chip() const { return chip_; }  // gpiochipN

  // Pulls input `line` up or down: an edge for whoever watches it, stamped by the kernel.
  void pull(std::size_t line, bool up) {
    put(sysfs_ + "/sim_gpio" + std::to_string(line) + "/pull", up ? "pull-up" : "pull-down");
  }
  // The level on `line` (what an output drives).
  int value(std::size_t line) const {
    return std::stoi(get(sysfs_ + "/sim_gpio" + std::to_string(line) + "/value"));
  }

 private:
  std::string line_dir(std::size_t i) const { return dir_ + "/bank0/line" + std::to_string(i); }
  static void put(const std::string& path, const std::string& text) {
    std::ofstream(path) << text << std::flush;
  }
  static std::string get(const std::string& path) {
    std::ifstream in(path);
    std::string s;
    std::getline(in, s);
    return s;
  }

  std::string dir_;
  std::vector<std::string> names_;
  std::string chip_, sysfs_;
  bool live_ = false;
};

}  // namespace yawscan::test
