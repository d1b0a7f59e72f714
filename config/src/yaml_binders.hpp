// The three walkers over a config struct's visit(): read from YAML (with diagnostics), write
// to YAML, and list key paths. Private to yawscan_config.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "yawscan/config/loader.hpp"

namespace yawscan::config::detail {

// A config section is any struct with a visit(visitor) member template.
struct ProbeVisitor {
  template <class... A>
  void field(A&&...) {}
};
template <class T>
concept Section = std::is_class_v<T> && requires(T& t, ProbeVisitor& p) {
  t.visit(p);
};
template <class T>
concept Enum = std::is_enum_v<T>;
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

std::string join_path(const std::string& prefix, const std::string& key);
std::string closest_key(const std::string& key, const std::vector<std::string>& known);
std::string describe(const YAML::Node& node);

class Reader {
 public:
  Reader(const YAML::Node& map, std::string prefix, std::string file, Diagnostics& diags)
      : map_(map), prefix_(std::move(prefix)), file_(std::move(file)), diags_(diags) {}

  template <class T, class... Rules>
  void field(const char* key, T& member, const Rules&... rules) {
    known_.emplace_back(key);
    const YAML::Node node = map_[key];
    if (!node) return;  // absent: keep the default
    const std::string path = join_path(prefix_, key);
    if constexpr (Section<T>) {
      if (!node.IsMap()) {
        report(node, path, "expected a mapping, got " + describe(node));
        return;
      }
      Reader sub(node, path, file_, diags_);
      member.visit(sub);
      sub.finish();
    } else {
      T value{};
      if (!decode(node, path, value)) return;
      bool ok = true;
      (
          [&] {
            if (!ok) return;
            if (auto reason = rules(value)) {
              report(node, path, *reason);
              ok = false;
            }
          }(),
          ...);
      if (ok) member = std::move(value);
    }
  }

  // Reports keys that no field() claimed, and duplicate keys.
  void finish();

  void report(const YAML::Node& node, const std::string& path, const std::string& reason);

 private:
  bool decode(const YAML::Node& node, const std::string& path, bool& out);
  bool decode(const YAML::Node& node, const std::string& path, std::string& out);
  bool decode(const YAML::Node& node, const std::string& path, double& out);

  template <class T>
  requires std::is_integral_v<T> &&
      (!std::is_same_v<T, bool>)bool decode(const YAML::Node& node, const std::string& path,
                                            T& out) {
    long long wide = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, wide)) {
      report(node, path, "expected an integer, got " + describe(node));
      return false;
    }
    if (wide < static_cast<long long>(std::numeric_limits<T>::min()) ||
        wide > static_cast<long long>(std::numeric_limits<T>::max())) {
      report(node, path, std::to_string(wide) + " does not fit the key's integer type");
      return false;
    }
    out = static_cast<T>(wide);
    return true;
  }

  template <Enum T>
  bool decode(const YAML::Node& node, const std::string& path, T& out) {
    const auto& names = enum_names(T{});
    if (node.IsScalar()) {
      for (const auto& [name, value] : names) {
        if (node.Scalar() == name) {
          out = value;
          return true;
        }
      }
    }
    std::string list;
    for (const auto& [name, value] : names) list += (list.empty() ? "" : ", ") + std::string(name);
    report(node, path, describe(node) + " is not one of " + list);
    return false;
  }

  template <class T>
  bool decode(const YAML::Node& node, const std::string& path, std::vector<T>& out) {
    if (!node.IsSequence()) {
      report(node, path, "expected a sequence, got " + describe(node));
      return false;
    }
    out.clear();
    bool ok = true;
    for (std::size_t i = 0; i < node.size(); ++i) {
      T element{};
      if (decode(node[i], path + "[" + std::to_string(i) + "]", element)) {
        out.push_back(element);
      } else {
        ok = false;
      }
    }
    return ok;
  }

  const YAML::Node& map_;
  std::string prefix_;
  std::string file_;
  Diagnostics& diags_;
  std::vector<std::string> known_;
};

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}

  template <class T, class... Rules>
  void field(const char* key, T& member, const Rules&...) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (Section<T>) {
      out_ << YAML::BeginMap;
      member.visit(*this);
      out_ << YAML::EndMap;
    } else if constexpr (Enum<T>) {
      out_ << std::string(name_of(enum_names(T{}), member));
    } else if constexpr (IsVector<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (const auto& e : member) {
        if constexpr (Enum<typename T::value_type>) {
          out_ << std::string(name_of(enum_names(e), e));
        } else {
          out_ << e;
        }
      }
      out_ << YAML::EndSeq;
    } else if constexpr (std::is_same_v<T, std::string>) {
      out_ << YAML::DoubleQuoted << member;
    } else {
      out_ << member;
    }
  }

 private:
  YAML::Emitter& out_;
};

class KeyLister {
 public:
  KeyLister(std::vector<std::string>& out, std::string prefix)
      : out_(out), prefix_(std::move(prefix)) {}

  template <class T, class... Rules>
  void field(const char* key, T& member, const Rules&...) {
    const std::string path = join_path(prefix_, key);
    if constexpr (Section<T>) {
      KeyLister sub(out_, path);
      member.visit(sub);
    } else {
      out_.push_back(path);
    }
  }

 private:
  std::vector<std::string>& out_;
  std::string prefix_;
};

}  // namespace yawscan::config::detail
