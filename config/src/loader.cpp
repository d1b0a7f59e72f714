// Loading, showing and editing configuration files (see loader.hpp).
#include "yawscan/config/loader.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>

#include "yaml_binders.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::config {

std::string Diagnostic::to_string() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": ";
  if (!key_path.empty()) s += key_path + ": ";
  return s + reason;
}

std::string to_string(const Diagnostics& diagnostics) {
  std::string s;
  for (const auto& d : diagnostics) s += d.to_string() + "\n";
  return s;
}

namespace {

Diagnostic syntax_error(const std::string& file, const YAML::Exception& e) {
  const bool known = !e.mark.is_null();
  return Diagnostic{file, known ? e.mark.line + 1 : 0, known ? e.mark.column + 1 : 0, "",
                    "YAML syntax error: " + e.msg};
}

ConfigResult<YawscanConfig> load_root(const YAML::Node& root, const std::string& file) {
  YawscanConfig config;
  Diagnostics diags;
  if (root.IsNull()) return config;  // an empty file means every default
  if (!root.IsMap()) {
    detail::Reader top(root, "", file, diags);
    top.report(root, "", "the top level must be a mapping of sections");
    return tl::unexpected(diags);
  }
  detail::Reader reader(root, "", file, diags);
  config.visit(reader);
  reader.finish();
  std::sort(diags.begin(), diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::tie(a.line, a.column) < std::tie(b.line, b.column);
  });
  if (!diags.empty()) return tl::unexpected(diags);
  return config;
}

std::string trim(std::string s) {
  auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// The byte span [begin, end) of the scalar that starts at `pos`, or nothing when the scalar's
// form (block scalar, alias, multi-line) is not one this editor rewrites in place.
std::optional<std::pair<std::size_t, std::size_t>> scalar_span(const std::string& text,
                                                               std::size_t pos) {
  if (pos >= text.size()) return std::nullopt;
  const char c = text[pos];
  if (c == '|' || c == '>' || c == '*' || c == '&' || c == '!') return std::nullopt;
  std::size_t end = pos;
  if (c == '"' || c == '\'') {
    for (end = pos + 1; end < text.size(); ++end) {
      if (text[end] == '\n') return std::nullopt;
      if (c == '"' && text[end] == '\\') {
        ++end;
      } else if (text[end] == c) {
        if (c == '\'' && end + 1 < text.size() && text[end + 1] == '\'') {
          ++end;
        } else {
          return std::make_pair(pos, end + 1);
        }
      }
    }
    return std::nullopt;
  }
  while (end < text.size() && text[end] != '\n' && text[end] != ',' && text[end] != ']' &&
         text[end] != '}' && !(text[end] == '#' && end > pos && text[end - 1] == ' ')) {
    ++end;
  }
  while (end > pos && (text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
  return std::make_pair(pos, end);
}

struct Edit {
  std::size_t begin;
  std::size_t end;
  std::string replacement;
};

}  // namespace

ConfigResult<YawscanConfig> load_config_text(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return tl::unexpected(Diagnostics{syntax_error(file, e)});
  }
  return load_root(root, file);
}

ConfigResult<YawscanConfig> load_config_file(const std::string& path) {
  auto text = drivers::read_file(path);
  if (!text) return tl::unexpected(Diagnostics{Diagnostic{path, 0, 0, "", text.error().message}});
  return load_config_text(*text, path);
}

std::string to_yaml(const YawscanConfig& config) {
  YAML::Emitter out;
  YawscanConfig copy = config;
  out << YAML::BeginMap;
  detail::Writer writer(out);
  copy.visit(writer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::vector<std::string> key_paths() {
  std::vector<std::string> paths;
  YawscanConfig config;
  detail::KeyLister lister(paths, "");
  config.visit(lister);
  return paths;
}

ConfigResult<EditedText> apply_assignments(const std::string& text, const std::string& file,
                                           const std::vector<std::string>& assignments) {
  const std::string cli = "(command line)";
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return tl::unexpected(Diagnostics{syntax_error(file, e)});
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    return tl::unexpected(Diagnostics{{file, 1, 1, "", "the top level must be a mapping"}});
  }

  const std::vector<std::string> known = key_paths();
  Diagnostics diags;
  std::vector<Edit> edits;
  bool in_place = true;
  std::vector<std::string> assigned;
  for (const auto& assignment : assignments) {
    const std::size_t eq = assignment.find('=');
    const std::string path = trim(assignment.substr(0, eq));
    if (eq == std::string::npos || path.empty()) {
      diags.push_back({cli, 0, 0, "", "'" + assignment + "' is not of the form key.path=value"});
      continue;
    }
    if (std::find(known.begin(), known.end(), path) == known.end()) {
      const std::string near = detail::closest_key(path, known);
      diags.push_back({cli, 0, 0, path,
                       "unknown key" + (near.empty() ? "" : "; did you mean '" + near + "'?")});
      continue;
    }
    const std::string value_text = trim(assignment.substr(eq + 1));
    YAML::Node value;
    try {
      value = YAML::Load(value_text);
    } catch (const YAML::Exception& e) {
      diags.push_back({cli, 0, 0, path, "value is not valid YAML: " + e.msg});
      continue;
    }
    assigned.push_back(path);

    // Walk to the parent map, creating sections the file does not have yet.
    const std::vector<std::string> parts = split_path(path);
    std::vector<YAML::Node> chain{root};
    bool walk_ok = true;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (!next.IsDefined() || next.IsNull()) {
        next = YAML::Node(YAML::NodeType::Map);
        chain.back()[parts[i]] = next;
        in_place = false;
      } else if (!next.IsMap()) {
        diags.push_back({file, next.Mark().line + 1, next.Mark().column + 1,
                         detail::join_path("", parts[i]), "is not a mapping; cannot set " + path});
        walk_ok = false;
        break;
      }
      chain.push_back(next);
    }
    if (!walk_ok) continue;
    YAML::Node parent = chain.back();
    const YAML::Node old = static_cast<const YAML::Node&>(parent)[parts.back()];
    std::optional<std::pair<std::size_t, std::size_t>> span;
    if (old && old.IsScalar() && value.IsScalar() && !old.Mark().is_null()) {
      span = scalar_span(text, static_cast<std::size_t>(old.Mark().pos));
    }
    if (span) {
      edits.push_back({span->first, span->second, value_text});
    } else {
      in_place = false;
    }
    parent[parts.back()] = value;
  }
  if (!diags.empty()) return tl::unexpected(diags);

  // Prefer an in-place edit that keeps comments; accept it only if it parses to the same tree.
  EditedText edited_text;
  std::string& result = edited_text.text;
  const std::string expected = YAML::Dump(root);
  if (in_place) {
    std::sort(edits.begin(), edits.end(),
              [](const Edit& a, const Edit& b) { return a.begin > b.begin; });
    std::string edited = text;
    for (const auto& e : edits) edited.replace(e.begin, e.end - e.begin, e.replacement);
    try {
      if (YAML::Dump(YAML::Load(edited)) == expected) result = edited;
    } catch (const YAML::Exception&) {
    }
  }
  if (result.empty()) {
    result = expected + "\n";
    edited_text.layout_kept = false;
  }

  auto checked = load_config_text(result, file);
  if (!checked) {
    Diagnostics out = checked.error();
    for (auto& d : out) {
      for (const auto& a : assigned) {
        if (d.key_path == a || d.key_path.rfind(a + "[", 0) == 0) {
          d.file = cli;
          d.line = d.column = 0;
        }
      }
    }
    return tl::unexpected(out);
  }
  return edited_text;
}

Reason FileMode::operator()(const std::string& s) const {
  const bool octal = !s.empty() && s.size() <= 4 &&
                     std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '7'; });
  if (!octal) return "'" + s + "' is not an octal file mode such as \"0660\"";
  return std::nullopt;
}

Reason IpAddress::operator()(const std::string& s) const {
  in6_addr a6{};
  in_addr a4{};
  if (::inet_pton(AF_INET, s.c_str(), &a4) == 1 || ::inet_pton(AF_INET6, s.c_str(), &a6) == 1)
    return std::nullopt;
  return "'" + s + "' is not a numeric IP address such as \"127.0.0.1\" or \"::\"";
}

std::uint32_t parse_file_mode(const std::string& s) {
  return static_cast<std::uint32_t>(std::stoul(s, nullptr, 8));
}

}  // namespace yawscan::config
