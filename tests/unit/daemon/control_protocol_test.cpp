#include "yawscan/daemon/control_protocol.hpp"

#include <gtest/gtest.h>

namespace yawscan::daemon {
namespace {

TEST(ControlProtocol, AcceptsAnObjectWithACommand) {
  auto r = parse_control_request(R"({"cmd": "status", "extra": 1})");
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["cmd"], "status");
}

TEST(ControlProtocol, RefusesWhatIsNotARequest) {
  for (const char* bad :
       {"", "status", "[1,2]", "{\"cmd\": 3}", "{\"command\": \"status\"}", "{\"cmd\":"}) {
    auto r = parse_control_request(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
  }
}

TEST(LineFramer, SplitsLinesAcrossAndWithinChunks) {
  LineFramer f;
  std::string line;
  EXPECT_TRUE(f.feed("{\"a\":1}\n{\"b\""));
  ASSERT_TRUE(f.next(line));
  EXPECT_EQ(line, "{\"a\":1}");
  EXPECT_FALSE(f.next(line));
  EXPECT_TRUE(f.feed(":2}\r\n"));
  ASSERT_TRUE(f.next(line));
  EXPECT_EQ(line, "{\"b\":2}");
}

TEST(LineFramer, RefusesOverlongLines) {
  LineFramer f;
  EXPECT_TRUE(f.feed(std::string(kMaxControlLine, 'x')));
  EXPECT_FALSE(f.feed("y"));
}

}  // namespace
}  // namespace yawscan::daemon
