// Non-template parts of the YAML walkers (see yaml_binders.hpp).
#include "yaml_binders.hpp"

#include <algorithm>

#include "yawscan/core/near_miss.hpp"

namespace yawscan::config::detail {

std::string join_path(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string closest_key(const std::string& key, const std::vector<std::string>& known) {
  return core::closest_name(key, known);
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "an undefined value";
}

void Reader::report(const YAML::Node& node, const std::string& path, const std::string& reason) {
  const YAML::Mark mark = node.Mark();
  const bool known = mark.line >= 0 && !mark.is_null();
  diags_.push_back(
      Diagnostic{file_, known ? mark.line + 1 : 0, known ? mark.column + 1 : 0, path, reason});
}

void Reader::finish() {
  std::set<std::string> seen;
  for (auto it = map_.begin(); it != map_.end(); ++it) {
    const YAML::Node key_node = it->first;  // a copy: the iterator hands out a temporary
    if (!key_node.IsScalar()) {
      report(key_node, prefix_, "keys must be plain names, got " + describe(key_node));
      continue;
    }
    const std::string& key = key_node.Scalar();
    const std::string path = join_path(prefix_, key);
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      const std::string near = closest_key(key, known_);
      std::string reason = "unknown key";
      if (!near.empty()) {
        reason += "; did you mean '" + near + "'?";
      } else {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        reason += "; expected one of: " + list;
      }
      report(key_node, path, reason);
    } else if (!seen.insert(key).second) {
      report(key_node, path, "duplicate key");
    }
  }
}

bool Reader::decode(const YAML::Node& node, const std::string& path, bool& out) {
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, out)) {
    report(node, path, "expected true or false, got " + describe(node));
    return false;
  }
  return true;
}

bool Reader::decode(const YAML::Node& node, const std::string& path, std::string& out) {
  if (!node.IsScalar()) {
    report(node, path, "expected a string, got " + describe(node));
    return false;
  }
  out = node.Scalar();
  return true;
}

bool Reader::decode(const YAML::Node& node, const std::string& path, double& out) {
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, out) || !std::isfinite(out)) {
    report(node, path, "expected a finite number, got " + describe(node));
    return false;
  }
  return true;
}

}  // namespace yawscan::config::detail
