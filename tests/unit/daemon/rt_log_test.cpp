#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>

#include "yawscan/daemon/rt/log_drain.hpp"

namespace yawscan::daemon {
namespace {

using ::testing::HasSubstr;

LogRecord pop_one(RtLog& log) {
  LogRecord r;
  EXPECT_TRUE(log.ring().try_pop(r));
  return r;
}

TEST(RtLog, RecordKeepsEveryArgumentKind) {
  RtLog log(8);
  const std::uint64_t big = 18'000'000'000'000'000'000ULL;
  log.log(core::mono_from_ns(5), config::LogLevel::kError, "{} {} {:.2f} {}", -3, big, 2.5, "text");
  const LogRecord r = pop_one(log);
  EXPECT_EQ(core::to_ns(r.time), 5);
  EXPECT_EQ(r.level, config::LogLevel::kError);
  EXPECT_EQ(format_record(r), "-3 18000000000000000000 2.50 text");
}

TEST(RtLog, FullRingDropsNewestAndCounts) {
  RtLog log(16);
  for (int i = 0; i < 20; ++i) log.log(core::MonoTime{}, config::LogLevel::kInfo, "n={}", i);
  EXPECT_EQ(log.ring().counters().dropped, 4u);
  EXPECT_EQ(format_record(pop_one(log)), "n=0");
}

TEST(RtLog, BadFormatIsReportedNotThrown) {
  RtLog log(4);
  log.log(core::MonoTime{}, config::LogLevel::kInfo, "{} {}", 1);  // one argument short
  EXPECT_THAT(format_record(pop_one(log)), HasSubstr("bad log format"));
}

TEST(LogDrain, WritesRecordsToSpdlogWithTheThreadName) {
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  auto logger = std::make_shared<spdlog::logger>("drain_test", sink);
  logger->set_pattern("%l %v");
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);

  RtLog log(8);
  LogDrain drain(std::chrono::milliseconds(1));
  drain.add("lms_rx", &log);
  drain.start();
  log.log(core::MonoTime{}, config::LogLevel::kWarn, "overrun #{}", 3);
  // Wait until the drain thread has taken the record (an atomic counter), then join it before
  // reading the stream it writes to.
  for (int i = 0; i < 30000 && log.ring().counters().popped == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // polls a condition, bounded
  }
  drain.stop();
  EXPECT_EQ(out.str(), "warning [lms_rx] overrun #3\n");
  spdlog::set_default_logger(previous);
}

TEST(LogDrain, RemoveDrainsWhatIsLeft) {
  std::ostringstream out;
  auto logger = std::make_shared<spdlog::logger>(
      "drain_test2", std::make_shared<spdlog::sinks::ostream_sink_mt>(out));
  logger->set_pattern("%v");
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  RtLog log(8);
  LogDrain drain(std::chrono::milliseconds(1000));
  drain.add("assembler", &log);
  log.log(core::MonoTime{}, config::LogLevel::kInfo, "last words");
  drain.remove(&log);
  EXPECT_EQ(out.str(), "[assembler] last words\n");
  spdlog::set_default_logger(previous);
}

}  // namespace
}  // namespace yawscan::daemon
