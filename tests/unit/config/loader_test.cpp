#include "yawscan/config/loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace yawscan::config {
namespace {

using ::testing::HasSubstr;

Diagnostics errors_of(const std::string& text) {
  auto r = load_config_text(text, "test.yaml");
  EXPECT_FALSE(r.has_value()) << "accepted:\n" << text;
  return r ? Diagnostics{} : r.error();
}

TEST(ConfigLoader, EmptyFileMeansDefaults) {
  auto r = load_config_text("", "empty.yaml");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->daemon.control_socket, "/run/yawscand/control.sock");
  EXPECT_EQ(r->threads.lms_rx.priority, 80);
}

TEST(ConfigLoader, ReadsEveryFieldType) {
  auto r = load_config_text(R"(
log: {level: debug, rt_ring_capacity: 64}
memory: {lock: false}
threads:
  can_rx: {policy: other, cpus: [0, 1], period_us: 250}
)",
                            "t.yaml");
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
  EXPECT_EQ(r->log.level, LogLevel::kDebug);
  EXPECT_EQ(r->log.rt_ring_capacity, 64);
  EXPECT_FALSE(r->memory.lock);
  EXPECT_EQ(r->threads.can_rx.policy, SchedPolicy::kOther);
  EXPECT_EQ(r->threads.can_rx.cpus, (std::vector<int>{0, 1}));
  EXPECT_EQ(r->threads.can_rx.period_us, 250);
  EXPECT_EQ(r->threads.gpio_rx.priority, 75);  // untouched default
}

TEST(ConfigLoader, UnknownKeyNamesLineColumnAndSuggestion) {
  const auto d = errors_of("threads:\n  lms_rx:\n    priorty: 10\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].to_string(),
            "test.yaml:3:5: threads.lms_rx.priorty: unknown key; did you mean 'priority'?");
}

TEST(ConfigLoader, UnknownSectionListsTheKnownOnes) {
  const auto d = errors_of("lidar:\n  baud: 9600\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 1);
  EXPECT_EQ(d[0].key_path, "lidar");
  EXPECT_THAT(d[0].reason,
              HasSubstr("expected one of: daemon, log, memory, supervisor, threads, lms"));
}

TEST(ConfigLoader, WrongTypeNamesKeyAndValue) {
  const auto d = errors_of("log:\n  rt_ring_capacity: lots\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].to_string(),
            "test.yaml:2:21: log.rt_ring_capacity: expected an integer, got 'lots'");
}

TEST(ConfigLoader, FractionIsNotAnInteger) {
  const auto d = errors_of("daemon: {stop_timeout_ms: 1.5}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].reason, HasSubstr("expected an integer"));
}

TEST(ConfigLoader, OutOfRangeNamesTheRange) {
  const auto d = errors_of("threads:\n  assembler:\n    priority: 120\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].to_string(),
            "test.yaml:3:15: threads.assembler.priority: 120 is out of range [1, 99]");
}

TEST(ConfigLoader, BadEnumListsTheChoices) {
  const auto d = errors_of("log:\n  level: loud\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].reason, HasSubstr("'loud' is not one of trace, debug, info"));
}

TEST(ConfigLoader, SequenceElementErrorsPointAtTheElement) {
  const auto d = errors_of("threads:\n  lms_rx:\n    cpus: [0, x, 2000]\n");
  ASSERT_EQ(d.size(), 1u);  // the bad element stops the range rule from running
  EXPECT_EQ(d[0].key_path, "threads.lms_rx.cpus[1]");
  EXPECT_EQ(d[0].column, 15);
}

TEST(ConfigLoader, SequenceRangeAppliesToEachElement) {
  const auto d = errors_of("threads:\n  lms_rx:\n    cpus: [0, 2000]\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].reason, HasSubstr("2000 is out of range [0, 1023]"));
}

TEST(ConfigLoader, SectionThatIsNotAMapping) {
  const auto d = errors_of("memory: 12\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].to_string(), "test.yaml:1:9: memory: expected a mapping, got '12'");
}

TEST(ConfigLoader, NullValueIsAWrongType) {
  const auto d = errors_of("memory:\n  lock:\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].reason, HasSubstr("expected true or false, got nothing (null)"));
}

TEST(ConfigLoader, DuplicateKeyIsRefused) {
  const auto d = errors_of("log:\n  level: info\n  level: debug\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].line, 3);
  EXPECT_EQ(d[0].reason, "duplicate key");
}

TEST(ConfigLoader, ReportsEveryProblemInLineOrder) {
  const auto d = errors_of("log:\n  level: loud\nmemory:\n  lok: true\n  prefault_heap_mib: -1\n");
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].line, 2);
  EXPECT_EQ(d[1].line, 4);
  EXPECT_EQ(d[2].line, 5);
}

TEST(ConfigLoader, SyntaxErrorHasAPlace) {
  const auto d = errors_of("log:\n  level: [info\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_GT(d[0].line, 0);
  EXPECT_THAT(d[0].reason, HasSubstr("YAML syntax error"));
}

TEST(ConfigLoader, TopLevelMustBeAMapping) {
  const auto d = errors_of("- a\n- b\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].reason, HasSubstr("top level must be a mapping"));
}

TEST(ConfigLoader, FileModeMustBeOctal) {
  EXPECT_THAT(errors_of("daemon: {control_socket_mode: \"0669\"}\n")[0].reason,
              HasSubstr("not an octal file mode"));
  EXPECT_EQ(parse_file_mode("0660"), 0660u);
}

TEST(ConfigLoader, ControlSocketMustBeAbsolute) {
  EXPECT_THAT(errors_of("daemon: {control_socket: run/x.sock}\n")[0].reason,
              HasSubstr("not an absolute path"));
}

TEST(ConfigLoader, MissingFileIsNotFound) {
  auto r = load_config_file("/nonexistent/yawscand.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_THAT(r.error()[0].to_string(), HasSubstr("/nonexistent/yawscand.yaml"));
}

TEST(ConfigShow, EffectiveConfigRoundTrips) {
  auto r = load_config_text("threads: {lms_rx: {priority: 42, cpus: [1]}}\n", "t.yaml");
  ASSERT_TRUE(r.has_value());
  const std::string shown = to_yaml(*r);
  auto again = load_config_text(shown, "shown.yaml");
  ASSERT_TRUE(again.has_value()) << shown;
  EXPECT_EQ(again->threads.lms_rx.priority, 42);
  EXPECT_EQ(again->threads.lms_rx.cpus, std::vector<int>{1});
  EXPECT_EQ(to_yaml(*again), shown);
}

TEST(ConfigShow, ListsEveryKey) {
  const std::string shown = to_yaml(YawscanConfig{});
  for (const auto& path : key_paths()) {
    const std::string leaf = path.substr(path.rfind('.') + 1);
    EXPECT_THAT(shown, HasSubstr(leaf + ":")) << path;
  }
}

}  // namespace
}  // namespace yawscan::config
