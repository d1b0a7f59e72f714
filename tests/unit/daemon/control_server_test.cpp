// The control server over a real Unix socket in a temporary directory.
#include "yawscan/daemon/control_server.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "yawscan/daemon/control_protocol.hpp"

namespace yawscan::daemon {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_ctl_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    path_ = (dir_ / "run" / "control.sock").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<ControlServer> open_server() {
    auto s = ControlServer::open({path_, 0660, "", 4}, [](const nlohmann::json& r) {
      return nlohmann::json{{"ok", true}, {"echo", r["cmd"]}};
    });
    EXPECT_TRUE(s) << (s ? "" : s.error().message);
    if (!s) return nullptr;
    (*s)->start();
    return std::move(*s);
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(ControlServerTest, AnswersRequestsWithTheHandlersReply) {
  auto server = open_server();
  auto reply = control_call(path_, {{"cmd", "status"}}, 30s);
  ASSERT_TRUE(reply) << reply.error().message;
  EXPECT_EQ((*reply)["echo"], "status");
}

TEST_F(ControlServerTest, SocketHasTheConfiguredMode) {
  auto server = open_server();
  struct stat st {};
  ASSERT_EQ(::lstat(path_.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(ControlServerTest, MalformedRequestGetsAnErrorAndTheServerGoesOn) {
  auto server = open_server();
  auto reply = control_call(path_, nlohmann::json::array({1, 2}), 30s);
  ASSERT_TRUE(reply);
  EXPECT_FALSE((*reply)["ok"].get<bool>());
  EXPECT_THAT((*reply)["error"].get<std::string>(), HasSubstr("JSON object"));
  EXPECT_TRUE(control_call(path_, {{"cmd", "x"}}, 30s));
}

TEST_F(ControlServerTest, SeveralRequestsInOneWriteGetSeveralReplies) {
  auto server = open_server();
  int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path_.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string two = "{\"cmd\":\"a\"}\n{\"cmd\":\"b\"}\n";
  ASSERT_EQ(::send(fd, two.data(), two.size(), 0), static_cast<ssize_t>(two.size()));
  std::string got;
  char buf[256];
  while (std::count(got.begin(), got.end(), '\n') < 2) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0);
    got.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  EXPECT_THAT(got, HasSubstr("\"echo\":\"a\""));
  EXPECT_THAT(got, HasSubstr("\"echo\":\"b\""));
}

TEST_F(ControlServerTest, SecondServerOnALiveSocketIsRefused) {
  auto server = open_server();
  auto second = ControlServer::open({path_, 0660, "", 4},
                                    [](const nlohmann::json&) { return nlohmann::json{}; });
  ASSERT_FALSE(second);
  EXPECT_THAT(second.error().message, HasSubstr("already answers"));
}

TEST_F(ControlServerTest, StaleSocketFileIsReplaced) {
  fs::create_directories(fs::path(path_).parent_path());
  {
    int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strcpy(addr.sun_path, path_.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);  // the file stays, nobody listens: what a crashed daemon leaves
  }
  auto server = open_server();
  EXPECT_TRUE(control_call(path_, {{"cmd", "status"}}, 30s));
}

TEST_F(ControlServerTest, UnknownGroupIsAClearError) {
  auto s = ControlServer::open({path_, 0660, "no_such_group_yawscan", 4},
                               [](const nlohmann::json&) { return nlohmann::json{}; });
  ASSERT_FALSE(s);
  EXPECT_THAT(s.error().message, HasSubstr("no_such_group_yawscan"));
  EXPECT_FALSE(fs::exists(path_));
}

TEST_F(ControlServerTest, SocketFileIsRemovedOnShutdown) {
  auto server = open_server();
  EXPECT_TRUE(fs::exists(path_));
  server.reset();
  EXPECT_FALSE(fs::exists(path_));
}

TEST_F(ControlServerTest, ClientOfAMissingDaemonIsToldSo) {
  auto reply = control_call(path_, {{"cmd", "status"}}, 1s);
  ASSERT_FALSE(reply);
  EXPECT_EQ(reply.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(reply.error().message, HasSubstr("is yawscand running?"));
}

}  // namespace
}  // namespace yawscan::daemon
