// The shipped config and its documentation stay complete: every schema key is set in
// config/yawscand.yaml and documented in docs/config.md.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "yawscan/config/loader.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::config {
namespace {

const std::string kSource = YAWSCAN_SOURCE_DIR;

TEST(ShippedConfig, IsValid) {
  auto r = load_config_file(kSource + "/config/yawscand.yaml");
  ASSERT_TRUE(r.has_value()) << to_string(r.error());
}

TEST(ShippedConfig, SetsEveryKeyExplicitly) {
  const YAML::Node root = YAML::LoadFile(kSource + "/config/yawscand.yaml");
  for (const auto& path : key_paths()) {
    YAML::Node node = YAML::Clone(root);
    std::size_t start = 0;
    for (;;) {
      const std::size_t dot = path.find('.', start);
      node = node[path.substr(start, dot - start)];
      if (!node || dot == std::string::npos) break;
      start = dot + 1;
    }
    EXPECT_TRUE(node.IsDefined()) << path << " is not set in config/yawscand.yaml";
  }
}

TEST(ShippedConfig, EveryKeyIsDocumented) {
  auto doc = drivers::read_file(kSource + "/docs/config.md");
  ASSERT_TRUE(doc.has_value()) << doc.error().message;
  for (const auto& path : key_paths()) {
    EXPECT_NE(doc->find("`" + path + "`"), std::string::npos)
        << path << " is not in docs/config.md";
  }
}

}  // namespace
}  // namespace yawscan::config
