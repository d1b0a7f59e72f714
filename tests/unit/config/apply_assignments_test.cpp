#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "yawscan/config/loader.hpp"

namespace yawscan::config {
namespace {

using ::testing::HasSubstr;

const std::string kText =
    "# top comment\n"
    "log:\n"
    "  level: info   # keep me\n"
    "threads:\n"
    "  lms_rx: {policy: fifo, priority: 80}\n";

TEST(ApplyAssignments, EditsScalarsInPlaceKeepingComments) {
  auto r = apply_assignments(kText, "f.yaml", {"log.level=debug", "threads.lms_rx.priority=90"});
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
  EXPECT_TRUE(r->layout_kept);
  EXPECT_EQ(r->text,
            "# top comment\n"
            "log:\n"
            "  level: debug   # keep me\n"
            "threads:\n"
            "  lms_rx: {policy: fifo, priority: 90}\n");
}

TEST(ApplyAssignments, AddsMissingKeysBySection) {
  auto r = apply_assignments(kText, "f.yaml", {"memory.lock=false", "threads.can_rx.cpus=[0, 1]"});
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
  EXPECT_FALSE(r->layout_kept);
  auto cfg = load_config_text(r->text, "f.yaml");
  ASSERT_TRUE(cfg.has_value());
  EXPECT_FALSE(cfg->memory.lock);
  EXPECT_EQ(cfg->threads.can_rx.cpus, (std::vector<int>{0, 1}));
  EXPECT_EQ(cfg->log.level, LogLevel::kInfo);
  EXPECT_EQ(cfg->threads.lms_rx.priority, 80);
}

TEST(ApplyAssignments, RefusesUnknownKeyWithSuggestion) {
  auto r = apply_assignments(kText, "f.yaml", {"log.levle=debug"});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error()[0].to_string(),
            "(command line): log.levle: unknown key; did you mean 'log.level'?");
}

TEST(ApplyAssignments, RefusesInvalidValueNamingTheKey) {
  auto r = apply_assignments(kText, "f.yaml", {"threads.lms_rx.priority=120"});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error()[0].to_string(),
            "(command line): threads.lms_rx.priority: 120 is out of range [1, 99]");
}

TEST(ApplyAssignments, RefusesMalformedAssignment) {
  auto r = apply_assignments(kText, "f.yaml", {"log.level"});
  ASSERT_FALSE(r.has_value());
  EXPECT_THAT(r.error()[0].reason, HasSubstr("not of the form key.path=value"));
}

TEST(ApplyAssignments, QuotedScalarsAreReplacedWhole) {
  auto r = apply_assignments("daemon:\n  control_socket_mode: \"0660\" # x\n", "f.yaml",
                             {"daemon.control_socket_mode=\"0600\""});
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
  EXPECT_EQ(r->text, "daemon:\n  control_socket_mode: \"0600\" # x\n");
}

TEST(ApplyAssignments, WorksOnAnEmptyFile) {
  auto r = apply_assignments("", "f.yaml", {"log.level=warn"});
  ASSERT_TRUE(r.has_value());
  auto cfg = load_config_text(r->text, "f.yaml");
  ASSERT_TRUE(cfg.has_value());
  EXPECT_EQ(cfg->log.level, LogLevel::kWarn);
}

}  // namespace
}  // namespace yawscan::config
