// Validation rules for configuration fields: a rule is a callable taking the decoded value and
// returning an error reason, or nothing when the value is fine. Components use them in visit().
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace yawscan::config {

using Reason = std::optional<std::string>;

// Inclusive range; applies to each element of a vector field.
template <class T>
struct Range {
  T lo;
  T hi;
  Reason operator()(const T& v) const {
    if (v < lo || v > hi) {
      return std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]";
    }
    return std::nullopt;
  }
  Reason operator()(const std::vector<T>& vs) const {
    for (const T& v : vs) {
      if (auto r = (*this)(v)) return r;
    }
    return std::nullopt;
  }
};

// One of a fixed set of values.
template <class T>
struct OneOf {
  std::vector<T> values;
  Reason operator()(const T& v) const {
    std::string list;
    for (const T& x : values) {
      if (x == v) return std::nullopt;
      list += (list.empty() ? "" : ", ") + std::to_string(x);
    }
    return std::to_string(v) + " is not one of " + list;
  }
};

// A string that must not be empty.
struct NonEmpty {
  Reason operator()(const std::string& s) const {
    return s.empty() ? Reason{"must not be empty"} : std::nullopt;
  }
};

// An absolute file-system path.
struct AbsolutePath {
  Reason operator()(const std::string& s) const {
    return (s.empty() || s.front() != '/') ? Reason{"'" + s + "' is not an absolute path"}
                                           : std::nullopt;
  }
};

// An absolute path, or empty (the feature is off).
struct OptionalAbsolutePath {
  Reason operator()(const std::string& s) const {
    return s.empty() ? std::nullopt : AbsolutePath{}(s);
  }
};

// A table of an enum's names, found by ADL through `enum_names(E{})` by the YAML binders.
template <class E, std::size_t N>
using EnumNames = std::array<std::pair<std::string_view, E>, N>;

template <class E, std::size_t N>
std::string_view name_of(const EnumNames<E, N>& names, E value) {
  for (const auto& [name, v] : names) {
    if (v == value) return name;
  }
  return "?";
}

}  // namespace yawscan::config
