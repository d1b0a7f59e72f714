// Status counters flattened (see header).
#include "yawscan/daemon/counters.hpp"

#include <string>

namespace yawscan::daemon {

namespace {

void flatten(const nlohmann::json& j, const std::string& path, std::string_view prefix,
             nlohmann::json& out) {
  if (j.is_number()) {
    if (path.compare(0, prefix.size(), prefix) == 0) out[path] = j;
    return;
  }
  const auto child = [&](const std::string& key) { return path.empty() ? key : path + "." + key; };
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) flatten(value, child(key), prefix, out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      const nlohmann::json& e = j[i];
      const auto name = e.is_object() ? e.find("name") : e.end();
      const bool named = e.is_object() && name != e.end() && name->is_string();
      flatten(e, child(named ? name->get<std::string>() : std::to_string(i)), prefix, out);
    }
  }
}

}  // namespace

nlohmann::json flatten_counters(const nlohmann::json& status, std::string_view prefix) {
  nlohmann::json out = nlohmann::json::object();
  flatten(status, "", prefix, out);
  return out;
}

}  // namespace yawscan::daemon
