// The control commands' arguments checked and translated apart from the daemon (pure, unit
// tested): `scan pattern` and `config set` as configuration assignments, `save`'s directory and
// formats, and the running configuration as JSON with the value at one key path.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/config/loader.hpp"
#include "yawscan/config/sections.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/formats/cloud_format.hpp"

namespace yawscan::daemon {

// {"cmd":"scan","action":"pattern","pattern":"yawing_top","variant":"180x0.5"} (either or both)
// as ["scanner.pattern=yawing_top", "lms.variant=180x0.5"]; the values are the loader's to check.
core::Expected<std::vector<std::string>> pattern_assignments(const nlohmann::json& request);

// {"cmd":"config","action":"set","assignments":["key.path=value", ...]}: at least one string.
core::Expected<std::vector<std::string>> config_assignments(const nlohmann::json& request);

// The assigned keys in the sections that take effect only at the next start (daemon, stream).
std::vector<std::string> next_start_keys(const std::vector<std::string>& assignments);

// {"cmd":"save","dir":D,"formats":[...]}: D absolute (default clouds.out_dir), the formats by
// name (default clouds.formats); refused when neither names a directory or a format.
struct SaveRequest {
  std::string dir;
  std::vector<core::formats::CloudFormat> formats;
};
core::Expected<SaveRequest> save_request(const nlohmann::json& request,
                                         const config::CloudsConfig& clouds);

// config::to_yaml's text as JSON: plain scalars typed (integers, reals, true/false, null),
// quoted ones as strings. Null when the text does not parse.
nlohmann::json yaml_to_json(const std::string& yaml);

// The value at a dotted key path in that JSON ("stream.port"; a section: "stream"); kNotFound
// naming the key otherwise.
core::Expected<nlohmann::json> config_value(const nlohmann::json& config, const std::string& key);

// A refused change as a reply: "error" names every problem (the loader's diagnostics, one per
// line, each with its key path), "diagnostics" lists them as {key, reason, text}.
nlohmann::json config_refusal(const std::string& what, const config::Diagnostics& diagnostics);

}  // namespace yawscan::daemon
