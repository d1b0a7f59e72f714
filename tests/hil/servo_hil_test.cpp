// The Modbus client and the daemon's ServoLink against the simulated servo amplifier, a real
// libmodbus server, over Modbus TCP on loopback and Modbus RTU on a pseudo-terminal: enable,
// set point followed with the first-order response, status in ServoLink::status(), the timeout
// fault counted and recovered from, a latched fault code shown and reset; and yawscanctl drive
// as a real process through a control socket that forwards "drive" to the ServoLink.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "process.hpp"
#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/control_server.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/servo_link.hpp"
#include "yawscan/drivers/modbus/modbus_client.hpp"
#include "yawscan/sim/modbus_servo_server.hpp"

namespace yawscan {
namespace {

namespace mb = drivers::modbus;
using namespace std::chrono_literals;
using Transport = sim::ModbusServoServerConfig::Transport;

// Polls `done` until it holds or `limit` passes; the condition is the synchronisation.
bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return done();
}

class ServoHil : public ::testing::TestWithParam<Transport> {
 protected:
  void SetUp() override {
    sim::ModbusServoServerConfig c;
    c.transport = GetParam();
    c.slave_id = 7;
    auto s = sim::ModbusServoServer::open(c);
    ASSERT_TRUE(s) << s.error().message;
    server_ = std::move(*s);
    server_->start();
  }

  config::ServoConfig servo_config() const {
    config::ServoConfig c;
    c.transport = GetParam() == Transport::kTcp ? config::ModbusTransport::kTcp
                                                : config::ModbusTransport::kRtu;
    c.host = "127.0.0.1";
    c.port = server_->port();
    c.device = server_->device_path();
    c.baud = 115200;
    c.parity = config::Parity::kEven;
    c.slave_id = 7;
    c.poll_ms = 20;
    c.timeout_ms = 50;
    c.retries = 1;
    c.reconnect_ms = 100;
    c.enable_on_start = true;
    c.speed_deg_s = 90.0;
    c.max_speed_deg_s = 360.0;
    return c;
  }

  mb::ModbusClient client() {
    auto c = mb::ModbusClient::open(daemon::modbus_client_config(servo_config()));
    EXPECT_TRUE(c) << (c ? "" : c.error().message);
    return std::move(*c);
  }

  double sim_speed() { return server_->speed_at(daemon::mono_now()); }

  std::unique_ptr<sim::ModbusServoServer> server_;
};

TEST_P(ServoHil, ClientEnablesAndTheSpeedFollowsTheSetPointAsAFirstOrderResponse) {
  mb::ModbusClient c = client();
  ASSERT_TRUE(c.set_speed(120.0));
  auto before = c.read_status();
  ASSERT_TRUE(before) << before.error().message;
  EXPECT_FALSE(before->enabled());
  EXPECT_TRUE(before->ready());

  ASSERT_TRUE(c.set_enabled(true));
  const core::MonoTime t0 = daemon::mono_now();
  EXPECT_TRUE(server_->enabled());
  // Half-way after tau * ln 2 (0.21 s), near 120 after 5 tau: the response, not a jump.
  ASSERT_TRUE(wait_until([&] { return sim_speed() > 60.0; }));
  EXPECT_GT(core::to_seconds(daemon::mono_now() - t0), 0.15);
  ASSERT_TRUE(wait_until([&] {
    auto s = c.read_status();
    return s && s->at_speed();
  }));
  auto s = c.read_status();
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->actual_speed_deg_s, 120.0, 2.5);
  EXPECT_TRUE(s->enabled());
  EXPECT_TRUE(s->moving());
  EXPECT_GE(s->temperature_c, 25.0);
  EXPECT_EQ(s->fault_code, 0);
  auto cmd = c.read_command();
  ASSERT_TRUE(cmd) << cmd.error().message;
  EXPECT_TRUE(cmd->enable);
  EXPECT_NEAR(cmd->speed_deg_s, 120.0, 1e-9);

  ASSERT_TRUE(c.set_enabled(false));
  ASSERT_TRUE(wait_until([&] { return std::fabs(sim_speed()) < 0.5; }));
  EXPECT_GT(server_->counters().requests_served, 5u);
}

TEST_P(ServoHil, ClientRefusesASpeedBeyondTheLimitWithoutSendingIt) {
  mb::ModbusClient c = client();
  const auto served = server_->counters().requests_served;
  auto r = c.set_speed(400.0);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("servo.max_speed_deg_s"), std::string::npos);
  EXPECT_FALSE(c.set_speed(std::nan("")));
  EXPECT_EQ(server_->counters().requests_served, served);
  EXPECT_TRUE(c.set_speed(-360.0));
  EXPECT_DOUBLE_EQ(server_->set_point_deg_s(), -360.0);
}

TEST_P(ServoHil, ClientTimesOutWithRetriesAndANamedPeerWhenTheAmplifierIsSilent) {
  mb::ModbusClient c = client();
  server_->set_silent(true);
  auto r = c.read_status();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kTimeout);
  EXPECT_NE(r.error().message.find("slave 7"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("2 tries"), std::string::npos) << r.error().message;
  EXPECT_EQ(c.counters().timeouts, 2u);
  EXPECT_EQ(c.counters().retries, 1u);
  ASSERT_TRUE(wait_until([&] { return server_->counters().requests_ignored >= 2; }));
  server_->set_silent(false);
  // Recovered: the next request is answered (a late answer must not be taken for it).
  ASSERT_TRUE(wait_until([&] { return c.read_status().has_value(); }));
}

TEST_P(ServoHil, LinkAppliesTheStartStateAndReportsTheStatus) {
  daemon::ServoLink link(servo_config());
  link.start();
  ASSERT_TRUE(wait_until([&] {
    const auto s = link.status();
    return s["state"] == "connected" && s["bits"].is_object() && s["bits"]["at_speed"] == true;
  })) << link.status().dump();
  const auto s = link.status();
  EXPECT_EQ(s["enabled"], true);
  EXPECT_NEAR(s["actual_speed_deg_s"].get<double>(), 90.0, 2.0);
  EXPECT_DOUBLE_EQ(s["set_point_deg_s"].get<double>(), 90.0);
  EXPECT_EQ(s["fault_code"], 0);
  EXPECT_EQ(s["fault"], "none");
  EXPECT_GE(s["temperature_c"].get<double>(), 25.0);
  EXPECT_GT(s["polls"].get<int>(), 0);
  EXPECT_EQ(s["error"], "");
  EXPECT_TRUE(server_->enabled());

  // Stop leaves the drive stopped: set point 0 and disabled.
  link.stop();
  EXPECT_FALSE(server_->enabled());
  EXPECT_DOUBLE_EQ(server_->set_point_deg_s(), 0.0);
  EXPECT_EQ(link.status()["state"], "off");
}

TEST_P(ServoHil, LinkCommandsEnableDisableAndSpeedAndRefusesBeyondTheLimit) {
  auto cfg = servo_config();
  cfg.enable_on_start = false;
  daemon::ServoLink link(cfg);
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.status()["state"] == "connected"; }));
  EXPECT_FALSE(server_->enabled());

  auto r = link.handle({{"cmd", "drive"}, {"action", "speed"}, {"deg_s", -45.0}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  r = link.handle({{"cmd", "drive"}, {"action", "enable"}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  ASSERT_TRUE(wait_until([&] { return std::fabs(sim_speed() + 45.0) < 1.0; }));
  ASSERT_TRUE(wait_until([&] {
    const auto s = link.status();
    return s["actual_speed_deg_s"].is_number() &&
           std::fabs(s["actual_speed_deg_s"].get<double>() + 45.0) < 1.0;
  })) << link.status().dump();

  r = link.handle({{"cmd", "drive"}, {"action", "speed"}, {"deg_s", 361.0}});
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("servo.max_speed_deg_s"), std::string::npos);
  EXPECT_DOUBLE_EQ(server_->set_point_deg_s(), -45.0);
  r = link.handle({{"cmd", "drive"}, {"action", "speed"}});
  EXPECT_EQ(r["ok"], false);
  r = link.handle({{"cmd", "drive"}, {"action", "spin"}});
  EXPECT_EQ(r["ok"], false);

  r = link.handle({{"cmd", "drive"}, {"action", "disable"}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_FALSE(server_->enabled());
  r = link.handle({{"cmd", "drive"}, {"action", "status"}});
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["enable_requested"], false);
  link.stop();
}

TEST_P(ServoHil, LinkCountsTheTimeoutFaultAndReconnectsWhenTheAmplifierAnswersAgain) {
  daemon::ServoLink link(servo_config());
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.status()["state"] == "connected"; }));
  server_->set_silent(true);
  ASSERT_TRUE(wait_until([&] { return link.status()["state"] == "lost"; }));
  auto s = link.status();
  EXPECT_GE(s["timeouts"].get<int>(), 1);
  EXPECT_GE(s["poll_failures"].get<int>(), 1);
  EXPECT_NE(s["error"].get<std::string>().find("slave 7"), std::string::npos) << s.dump();
  auto r = link.handle({{"cmd", "drive"}, {"action", "enable"}});
  EXPECT_EQ(r["ok"], false);  // not connected

  server_->set_silent(false);
  ASSERT_TRUE(wait_until([&] { return link.status()["state"] == "connected"; }))
      << link.status().dump();
  s = link.status();
  EXPECT_EQ(s["reconnects"], 1);
  EXPECT_EQ(s["error"], "");
  // The wanted state is applied again on reconnect.
  EXPECT_TRUE(server_->enabled());
  EXPECT_DOUBLE_EQ(server_->set_point_deg_s(), 90.0);
  link.stop();
}

TEST_P(ServoHil, LinkShowsAFaultCodeRefusesEnableAndResetsIt) {
  daemon::ServoLink link(servo_config());
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.status()["enabled"] == true; }));
  server_->inject_fault(mb::FaultCode::kOverCurrent);
  ASSERT_TRUE(wait_until([&] { return link.status()["fault_code"] == 2; }));
  auto s = link.status();
  EXPECT_EQ(s["fault"], "over current");
  EXPECT_EQ(s["bits"]["fault"], true);
  EXPECT_EQ(s["faults"], 1);
  EXPECT_FALSE(server_->enabled());
  auto r = link.handle({{"cmd", "drive"}, {"action", "enable"}});
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("drive reset"), std::string::npos) << r.dump();

  r = link.handle({{"cmd", "drive"}, {"action", "reset"}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  ASSERT_TRUE(wait_until([&] { return link.status()["fault_code"] == 0; }));
  r = link.handle({{"cmd", "drive"}, {"action", "enable"}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_TRUE(server_->enabled());
  link.stop();
}

INSTANTIATE_TEST_SUITE_P(Transports, ServoHil, ::testing::Values(Transport::kTcp, Transport::kRtu),
                         [](const ::testing::TestParamInfo<Transport>& p) {
                           return p.param == Transport::kTcp ? "Tcp" : "RtuOverPty";
                         });

// yawscanctl drive as a process, through a control socket whose handler forwards "drive" to the
// ServoLink as the daemon does.
TEST(ServoHilCli, DriveCommandsReachTheAmplifierThroughTheControlSocket) {
  auto server = sim::ModbusServoServer::open({});
  ASSERT_TRUE(server) << server.error().message;
  (*server)->start();
  config::ServoConfig c;
  c.transport = config::ModbusTransport::kTcp;
  c.port = (*server)->port();
  c.poll_ms = 20;
  c.enable_on_start = false;
  daemon::ServoLink link(c);
  link.start();
  const std::string socket = std::string(::testing::TempDir()) + "/yawscan-servo-cli-" +
                             std::to_string(::getpid()) + ".sock";
  daemon::ControlServer::Options options;
  options.path = socket;
  auto control = daemon::ControlServer::open(options, [&](const nlohmann::json& r) {
    return r.value("cmd", "") == "drive" ? link.handle(r) : daemon::control_error("unknown");
  });
  ASSERT_TRUE(control) << control.error().message;
  (*control)->start();
  ASSERT_TRUE(wait_until([&] { return link.status()["state"] == "connected"; }));
  const std::string ctl = std::string(YAWSCAN_TOOLS_DIR) + "/yawscanctl drive ";
  const std::string opt = " --socket " + socket;

  auto r = test::run_command(ctl + "speed -30" + opt);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_DOUBLE_EQ((*server)->set_point_deg_s(), -30.0);
  r = test::run_command(ctl + "enable" + opt);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE((*server)->enabled());
  r = test::run_command(ctl + "speed 1000" + opt);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("servo.max_speed_deg_s"), std::string::npos) << r.output;
  EXPECT_DOUBLE_EQ((*server)->set_point_deg_s(), -30.0);

  ASSERT_TRUE(wait_until([&] { return link.status()["bits"].is_object(); }));
  r = test::run_command(ctl + "status" + opt);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("servo: connected"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("drive enabled"), std::string::npos) << r.output;
  r = test::run_command(ctl + "status --json" + opt);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_EQ(j["ok"], true);
  EXPECT_DOUBLE_EQ(j["set_point_deg_s"].get<double>(), -30.0);

  r = test::run_command(ctl + "disable" + opt);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE((*server)->enabled());
  r = test::run_command(ctl + "speed" + opt);
  EXPECT_EQ(r.code, 2) << r.output;  // usage: the speed is missing
  (*control)->stop();
  link.stop();
}

TEST(ServoHilLink, NothingListeningIsConnectingWithTheReasonAndCounted) {
  config::ServoConfig c;
  c.transport = config::ModbusTransport::kRtu;
  c.device = "/nonexistent/scandrive";
  c.reconnect_ms = 50;
  daemon::ServoLink link(c);
  link.start();
  ASSERT_TRUE(wait_until([&] { return link.status()["connect_failures"].get<int>() >= 2; }));
  const auto s = link.status();
  EXPECT_EQ(s["state"], "connecting");
  EXPECT_NE(s["error"].get<std::string>().find("/nonexistent/scandrive"), std::string::npos)
      << s.dump();
  link.stop();
}

TEST(ServoHilLink, DisabledInConfigIsOffAndRefusesCommands) {
  config::ServoConfig c;
  c.enabled = false;
  daemon::ServoLink link(c);
  link.start();
  EXPECT_EQ(link.status()["state"], "off");
  auto r = link.handle({{"cmd", "drive"}, {"action", "enable"}});
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("servo.enabled"), std::string::npos);
}

TEST(ServoHilServer, RtuRequestsForAnotherSlaveIdAreIgnoredAndTimeOut) {
  sim::ModbusServoServerConfig c;
  c.transport = Transport::kRtu;
  c.slave_id = 7;
  auto s = sim::ModbusServoServer::open(c);
  ASSERT_TRUE(s) << s.error().message;
  (*s)->start();
  mb::ModbusClientConfig cfg;
  cfg.transport = mb::ModbusClientConfig::Transport::kRtu;
  cfg.device = (*s)->device_path();
  cfg.slave_id = 3;
  cfg.timeout = 50ms;
  cfg.retries = 0;
  auto client = mb::ModbusClient::open(cfg);
  ASSERT_TRUE(client) << client.error().message;
  auto r = client->read_status();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kTimeout);
  EXPECT_NE(r.error().message.find("slave 3"), std::string::npos) << r.error().message;
  EXPECT_EQ((*s)->counters().requests_served, 0u);
}

TEST(ServoHilServer, RtuLinkPathPointsAtThePty) {
  sim::ModbusServoServerConfig c;
  c.transport = Transport::kRtu;
  c.link_path =
      std::string(::testing::TempDir()) + "/yawscan-servo-link-" + std::to_string(::getpid());
  auto s = sim::ModbusServoServer::open(c);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ((*s)->device_path(), c.link_path);
  char target[256] = {};
  ASSERT_GT(::readlink(c.link_path.c_str(), target, sizeof target - 1), 0);
  EXPECT_EQ(std::string(target), (*s)->slave_path());
  s->reset();
  EXPECT_NE(::access(c.link_path.c_str(), F_OK), 0);  // removed with the server
}

}  // namespace
}  // namespace yawscan
