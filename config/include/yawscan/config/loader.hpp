// Loading, showing and editing yawscand configuration files (YAML). Every refusal is a
// Diagnostic that prints as `FILE:LINE:COL: key.path: reason`.
#pragma once

#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "yawscan/config/sections.hpp"

namespace yawscan::config {

struct Diagnostic {
  std::string file;
  int line = 0;          // 1-based; 0 when the place is unknown
  int column = 0;        // 1-based
  std::string key_path;  // "threads.lms_rx.priority"; empty for syntax errors
  std::string reason;

  std::string to_string() const;
};

using Diagnostics = std::vector<Diagnostic>;

template <class T>
using ConfigResult = tl::expected<T, Diagnostics>;

// Parses and validates; every problem in the file is reported, not just the first.
ConfigResult<YawscanConfig> load_config_text(const std::string& text, const std::string& file);
ConfigResult<YawscanConfig> load_config_file(const std::string& path);

// The effective configuration, every key with its value (defaults filled in), as YAML.
std::string to_yaml(const YawscanConfig& config);

// Every key path the schema knows, in schema order ("daemon.control_socket", ...).
std::vector<std::string> key_paths();

// Applies `key.path=value` assignments (value is YAML: `3`, `fifo`, `[0, 1]`) to a file's
// text and validates the result. Comments and layout survive where the key already holds a
// scalar; otherwise the document is re-emitted. Returns the new text; writes nothing.
struct EditedText {
  std::string text;
  bool layout_kept = true;  // false: re-emitted, comments are gone
};
ConfigResult<EditedText> apply_assignments(const std::string& text, const std::string& file,
                                           const std::vector<std::string>& assignments);

// Joins diagnostics, one per line.
std::string to_string(const Diagnostics& diagnostics);

}  // namespace yawscan::config
