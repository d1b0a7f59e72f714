// The control commands' arguments: `scan pattern` and `config set` as assignments the loader
// checks, `save`'s directory and formats with their defaults, the running configuration as JSON
// and one key's value in it.
#include "yawscan/daemon/control_requests.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace yawscan::daemon {
namespace {

using ::testing::HasSubstr;

TEST(ControlRequests, APatternRequestBecomesAssignmentsTheLoaderChecks) {
  auto both = pattern_assignments({{"pattern", "yawing_top"}, {"variant", "180x0.5"}});
  ASSERT_TRUE(both);
  EXPECT_THAT(*both, ::testing::ElementsAre("scanner.pattern=yawing_top", "lms.variant=180x0.5"));
  auto one = pattern_assignments({{"variant", "100x0.25"}});
  ASSERT_TRUE(one);
  EXPECT_THAT(*one, ::testing::ElementsAre("lms.variant=100x0.25"));
  // The loader refuses unknown names with its diagnostic naming the key.
  auto edited = config::apply_assignments("", "x", *pattern_assignments({{"variant", "180x2"}}));
  ASSERT_FALSE(edited);
  EXPECT_EQ(edited.error().at(0).key_path, "lms.variant");
}

TEST(ControlRequests, APatternRequestNeedsAPatternOrAVariant) {
  for (const nlohmann::json& bad :
       {nlohmann::json::object(), nlohmann::json{{"pattern", 3}}, nlohmann::json{{"variant", ""}},
        nlohmann::json{{"pattern", nullptr}}}) {
    auto r = pattern_assignments(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
  }
}

TEST(ControlRequests, ConfigSetNeedsANonEmptyArrayOfStrings) {
  auto ok = config_assignments({{"assignments", {"log.level=debug", "stream.port=1"}}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->size(), 2u);
  for (const nlohmann::json& bad :
       {nlohmann::json::object(), nlohmann::json{{"assignments", "log.level=debug"}},
        nlohmann::json{{"assignments", nlohmann::json::array()}},
        nlohmann::json{{"assignments", {"log.level=debug", 3}}}}) {
    auto r = config_assignments(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_THAT(r.error().message, HasSubstr("key.path=value"));
  }
}

TEST(ControlRequests, OnlyTheDaemonAndStreamSectionsWaitForTheNextStart) {
  EXPECT_THAT(next_start_keys({"log.level=debug", " stream.port = 9", "daemon.stop_timeout_ms=500",
                               "scanner.pattern=yawing", "streamer=1"}),
              ::testing::ElementsAre("stream.port", "daemon.stop_timeout_ms"));
  EXPECT_TRUE(next_start_keys({"lms.variant=180x1"}).empty());
}

TEST(ControlRequests, SaveDefaultsToTheConfiguredDirectoryAndFormats) {
  config::CloudsConfig clouds;
  clouds.out_dir = "/var/lib/yawscan/clouds";
  clouds.formats = {config::CloudFormatName::kPly, config::CloudFormatName::k3dtk};
  auto r = save_request({{"cmd", "save"}}, clouds);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->dir, "/var/lib/yawscan/clouds");
  EXPECT_THAT(r->formats, ::testing::ElementsAre(core::formats::CloudFormat::kPly,
                                                 core::formats::CloudFormat::k3dtk));
  auto given = save_request({{"dir", "/tmp/x"}, {"formats", {"pcd", "ply_ascii"}}}, clouds);
  ASSERT_TRUE(given);
  EXPECT_EQ(given->dir, "/tmp/x");
  EXPECT_THAT(given->formats, ::testing::ElementsAre(core::formats::CloudFormat::kPcd,
                                                     core::formats::CloudFormat::kPlyAscii));
}

TEST(ControlRequests, SaveRefusesWithoutADirectoryAndWithBadArguments) {
  config::CloudsConfig clouds;  // out_dir empty: clouds are not written
  auto none = save_request({{"cmd", "save"}}, clouds);
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().message, HasSubstr("clouds.out_dir"));
  auto relative = save_request({{"dir", "clouds"}}, clouds);
  ASSERT_FALSE(relative);
  EXPECT_THAT(relative.error().message, HasSubstr("absolute"));
  auto unknown = save_request({{"dir", "/tmp"}, {"formats", {"ply", "obj"}}}, clouds);
  ASSERT_FALSE(unknown);
  EXPECT_THAT(unknown.error().message, HasSubstr("obj"));
  EXPECT_THAT(unknown.error().message, HasSubstr("3dtk"));  // names the valid ones
  EXPECT_FALSE(save_request({{"dir", "/tmp"}, {"formats", nlohmann::json::array()}}, clouds));
  EXPECT_FALSE(save_request({{"dir", 3}}, clouds));
}

TEST(ControlRequests, TheRunningConfigurationAsJsonKeepsTypes) {
  config::YawscanConfig c;
  c.stream.port = 6001;
  c.daemon.control_socket_mode = "0600";
  c.lms.variant = config::LmsVariant::k100x05;
  const nlohmann::json j = yaml_to_json(config::to_yaml(c));
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["stream"]["port"], 6001);
  EXPECT_TRUE(j["stream"]["enabled"].is_boolean());
  EXPECT_EQ(j["daemon"]["control_socket_mode"], "0600");  // quoted: stays a string
  EXPECT_EQ(j["lms"]["variant"], "100x0.5");
  EXPECT_TRUE(j["scanner"]["drive_step_deg"].is_number());
  EXPECT_TRUE(j["clouds"]["formats"].is_array());
  // Every key path of the schema is there.
  for (const std::string& key : config::key_paths()) EXPECT_TRUE(config_value(j, key)) << key;
}

TEST(ControlRequests, AKeyPathGivesItsValueOrItsSection) {
  const nlohmann::json j = {{"stream", {{"port", 5417}, {"bind", "127.0.0.1"}}}};
  auto port = config_value(j, "stream.port");
  ASSERT_TRUE(port);
  EXPECT_EQ(*port, 5417);
  auto section = config_value(j, "stream");
  ASSERT_TRUE(section);
  EXPECT_EQ((*section)["bind"], "127.0.0.1");
  for (const char* bad : {"stream.nope", "nope", "stream.port.x", "", "stream.", ".stream"}) {
    auto r = config_value(j, bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, core::ErrorCode::kNotFound);
    EXPECT_THAT(r.error().message, HasSubstr("'" + std::string(bad) + "'"));
  }
}

TEST(ControlRequests, ARefusalListsEveryDiagnosticWithItsKey) {
  const config::Diagnostics d = {{"(command line)", 0, 0, "lms.variant", "'x' is not one of a, b"},
                                 {"(command line)", 0, 0, "scanner.nope", "unknown key"}};
  const nlohmann::json r = config_refusal("config set", d);
  EXPECT_EQ(r["ok"], false);
  const std::string error = r["error"];
  EXPECT_THAT(error, HasSubstr("config set refused"));
  EXPECT_THAT(error, HasSubstr("(command line): lms.variant: 'x' is not one of a, b"));
  EXPECT_THAT(error, HasSubstr("scanner.nope: unknown key"));
  ASSERT_EQ(r["diagnostics"].size(), 2u);
  EXPECT_EQ(r["diagnostics"][1]["key"], "scanner.nope");
}

}  // namespace
}  // namespace yawscan::daemon
