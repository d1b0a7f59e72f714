// A fixture that runs the real yawscand as a process: its own directory, configuration file,
// control socket and notify socket; status through the real yawscanctl; the log for failures.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.hpp"

namespace yawscan::test {

inline const std::string kBin = YAWSCAN_BINARY_DIR;
inline const std::string kDaemon = kBin + "/daemon/yawscand";  // the program under test
// The programs the tests drive it with (YAWSCAN_TOOLS_DIR: a sanitizer build runs release's).
inline const std::string kTools = YAWSCAN_TOOLS_DIR;
inline const std::string kCtl = kTools + "/yawscanctl";
inline constexpr auto kPatience = std::chrono::seconds(30);  // the machine is small and shared

class DaemonFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    namespace fs = std::filesystem;
    dir_ = fs::temp_directory_path() /
           ("yawscand_hil_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    config_ = (dir_ / "yawscand.yaml").string();
    socket_ = (dir_ / "run" / "control.sock").string();
  }
  void TearDown() override {
    daemon_.reset();
    notify_.reset();
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  void write(const std::string& yaml) { std::ofstream(config_) << yaml; }

  void start(std::map<std::string, std::string> env = {}) {
    notify_ = std::make_unique<NotifySocket>((dir_ / "notify.sock").string());
    env["NOTIFY_SOCKET"] = notify_->path();
    daemon_ = std::make_unique<Process>(std::vector<std::string>{kDaemon, "--config", config_}, env,
                                        (dir_ / "yawscand.log").string());
    ASSERT_TRUE(notify_->wait_for("READY=1", kPatience)) << log();
  }

  nlohmann::json status() { return ctl_json("status --json"); }

  // `yawscanctl ARGS --socket S` parsed as JSON, or {"error": output}.
  nlohmann::json ctl_json(const std::string& args) {
    const CommandResult r = ctl(args);
    if (r.code != 0) return nlohmann::json{{"error", r.output}};
    return nlohmann::json::parse(r.output, nullptr, false);
  }
  // The socket option belongs to the innermost subcommand: it goes last.
  CommandResult ctl(const std::string& args) {
    return run_command(kCtl + " " + args + " --socket " + socket_);
  }

  std::string log() const {
    std::ifstream in(dir_ / "yawscand.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  std::filesystem::path dir_;
  std::string config_;
  std::string socket_;
  std::unique_ptr<NotifySocket> notify_;
  std::unique_ptr<Process> daemon_;
};

}  // namespace yawscan::test
