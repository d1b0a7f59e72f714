// Control command arguments (see header).
#include "yawscan/daemon/control_requests.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cstdlib>

namespace yawscan::daemon {

using core::ErrorCode;

core::Expected<std::vector<std::string>> pattern_assignments(const nlohmann::json& request) {
  std::vector<std::string> out;
  for (const auto& [member, key] :
       {std::pair{"pattern", "scanner.pattern"}, std::pair{"variant", "lms.variant"}}) {
    const auto it = request.find(member);
    if (it == request.end() || it->is_null()) continue;
    if (!it->is_string() || it->get<std::string>().empty()) {
      return core::make_error(
          ErrorCode::kInvalidArgument,
          std::string("scan pattern: \"") + member + "\" must be a name (" + key + ")");
    }
    out.push_back(std::string(key) + "=" + it->get<std::string>());
  }
  if (out.empty()) {
    return core::make_error(
        ErrorCode::kInvalidArgument,
        "scan pattern: needs \"pattern\" (yawing, yawing_top) and/or \"variant\" (180x1, "
        "180x0.5, 100x1, 100x0.5, 100x0.25)");
  }
  return out;
}

core::Expected<std::vector<std::string>> config_assignments(const nlohmann::json& request) {
  const auto it = request.find("assignments");
  const auto refuse = [] {
    return core::make_error(
        ErrorCode::kInvalidArgument,
        "config set: needs \"assignments\": a non-empty array of \"key.path=value\" strings");
  };
  if (it == request.end() || !it->is_array() || it->empty()) return refuse();
  std::vector<std::string> out;
  for (const auto& a : *it) {
    if (!a.is_string()) return refuse();
    out.push_back(a.get<std::string>());
  }
  return out;
}

std::vector<std::string> next_start_keys(const std::vector<std::string>& assignments) {
  std::vector<std::string> out;
  for (const std::string& a : assignments) {
    std::string key = a.substr(0, a.find('='));
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key.rfind("daemon.", 0) == 0 || key.rfind("stream.", 0) == 0) out.push_back(key);
  }
  return out;
}

core::Expected<SaveRequest> save_request(const nlohmann::json& request,
                                         const config::CloudsConfig& clouds) {
  SaveRequest r;
  const auto dir = request.find("dir");
  if (dir != request.end() && !dir->is_null()) {
    if (!dir->is_string()) {
      return core::make_error(ErrorCode::kInvalidArgument, "save: \"dir\" must be a string");
    }
    r.dir = dir->get<std::string>();
    if (r.dir.empty() || r.dir.front() != '/') {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "save: \"dir\" must be an absolute path (the daemon's working "
                              "directory is not the caller's): '" +
                                  r.dir + "'");
    }
  } else {
    r.dir = clouds.out_dir;
    if (r.dir.empty()) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "save: no directory: give one (\"dir\", `yawscanctl scan save "
                              "--dir DIR`) or configure clouds.out_dir");
    }
  }
  const auto formats = request.find("formats");
  if (formats != request.end() && !formats->is_null()) {
    if (!formats->is_array() || formats->empty()) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "save: \"formats\" must be a non-empty array of names (" +
                                  core::formats::cloud_format_names() + ")");
    }
    for (const auto& f : *formats) {
      if (!f.is_string()) {
        return core::make_error(
            ErrorCode::kInvalidArgument,
            "save: \"formats\" must hold names (" + core::formats::cloud_format_names() + ")");
      }
      auto parsed = core::formats::parse_cloud_format(f.get<std::string>());
      if (!parsed) return core::make_error(parsed.error().code, "save: " + parsed.error().message);
      r.formats.push_back(*parsed);
    }
  } else {
    for (const config::CloudFormatName f : clouds.formats) {
      auto parsed =
          core::formats::parse_cloud_format(config::name_of(config::kCloudFormatNames, f));
      if (parsed) r.formats.push_back(*parsed);
    }
    if (r.formats.empty()) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "save: no format: give some (\"formats\") or configure "
                              "clouds.formats");
    }
  }
  return r;
}

namespace {

nlohmann::json scalar_json(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return s;  // quoted: a string whatever it looks like
  if (s == "true") return true;
  if (s == "false") return false;
  if (s == "~" || s == "null" || s.empty()) return nullptr;
  std::int64_t i = 0;
  const char* end = s.data() + s.size();
  if (auto [p, ec] = std::from_chars(s.data(), end, i); ec == std::errc() && p == end) return i;
  char* stop = nullptr;
  const double d = std::strtod(s.c_str(), &stop);
  if (stop == s.c_str() + s.size() && (std::isdigit(static_cast<unsigned char>(s.front())) ||
                                       s.front() == '-' || s.front() == '+' || s.front() == '.')) {
    return d;
  }
  return s;
}

nlohmann::json node_json(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : n) j[kv.first.as<std::string>()] = node_json(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& e : n) j.push_back(node_json(e));
      return j;
    }
    case YAML::NodeType::Scalar:
      return scalar_json(n);
    default:
      return nullptr;
  }
}

}  // namespace

nlohmann::json yaml_to_json(const std::string& yaml) {
  try {
    return node_json(YAML::Load(yaml));
  } catch (const YAML::Exception&) {
    return nullptr;
  }
}

core::Expected<nlohmann::json> config_value(const nlohmann::json& config, const std::string& key) {
  const nlohmann::json* at = &config;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key.find('.', begin);
    const std::string part = key.substr(begin, dot == std::string::npos ? dot : dot - begin);
    const auto it = at->is_object() ? at->find(part) : at->end();
    if (part.empty() || !at->is_object() || it == at->end()) {
      return core::make_error(
          ErrorCode::kNotFound,
          "config get: unknown key '" + key + "' (`yawscanctl config show --keys` lists them)");
    }
    at = &*it;
    if (dot == std::string::npos) return *at;
    begin = dot + 1;
  }
}

nlohmann::json config_refusal(const std::string& what, const config::Diagnostics& diagnostics) {
  std::string text = what + " refused; the running configuration is unchanged:";
  nlohmann::json list = nlohmann::json::array();
  for (const config::Diagnostic& d : diagnostics) {
    text += "\n" + d.to_string();
    list.push_back({{"key", d.key_path}, {"reason", d.reason}, {"text", d.to_string()}});
  }
  return {{"ok", false}, {"error", text}, {"diagnostics", list}};
}

}  // namespace yawscan::daemon
