// yawscanctl config validate|show|set.
#include <cstdio>

#include "commands.hpp"
#include "yawscan/config/loader.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::tools {

namespace {

int print_diagnostics(const config::Diagnostics& d) {
  std::fputs(config::to_string(d).c_str(), stderr);
  return kInvalidConfig;
}

}  // namespace

void add_config_commands(CLI::App& app, Action& action) {
  CLI::App* cfg = app.add_subcommand("config", "check, show and change a configuration file");
  cfg->require_subcommand(1);

  static std::string validate_file;
  CLI::App* validate = cfg->add_subcommand(
      "validate", "check FILE; print every problem as FILE:LINE:COL: key: reason");
  validate->add_option("FILE", validate_file, "configuration file")->required();
  validate->callback([&action] {
    action = [] {
      auto r = config::load_config_file(validate_file);
      if (!r) return print_diagnostics(r.error());
      std::printf("%s: valid\n", validate_file.c_str());
      return static_cast<int>(kOk);
    };
  });

  static std::string show_file;
  static bool show_keys = false;
  CLI::App* show =
      cfg->add_subcommand("show", "print the effective configuration of FILE, defaults filled in");
  show->add_option("FILE", show_file, "configuration file; without it, the built-in defaults");
  show->add_flag("--keys", show_keys, "list the key paths only");
  show->callback([&action] {
    action = [] {
      if (show_keys) {
        for (const auto& k : config::key_paths()) std::printf("%s\n", k.c_str());
        return static_cast<int>(kOk);
      }
      config::YawscanConfig c;
      if (!show_file.empty()) {
        auto r = config::load_config_file(show_file);
        if (!r) return print_diagnostics(r.error());
        c = *r;
      }
      std::fputs(config::to_yaml(c).c_str(), stdout);
      return static_cast<int>(kOk);
    };
  });

  static std::string set_file;
  static std::vector<std::string> assignments;
  CLI::App* set =
      cfg->add_subcommand("set", "change keys in FILE (validated first, written atomically)");
  set->add_option("FILE", set_file, "configuration file (created if missing)")->required();
  set->add_option("ASSIGNMENT", assignments,
                  "key.path=value, the value in YAML (3, fifo, \"0600\", [0, 1])")
      ->required();
  set->callback([&action] {
    action = [] {
      auto text = drivers::read_file(set_file);
      if (!text && text.error().code != core::ErrorCode::kNotFound) {
        std::fprintf(stderr, "%s\n", text.error().message.c_str());
        return static_cast<int>(kFailure);
      }
      auto edited = config::apply_assignments(text ? *text : "", set_file, assignments);
      if (!edited) return print_diagnostics(edited.error());
      if (auto ok = drivers::write_file_atomic(set_file, edited->text); !ok) {
        std::fprintf(stderr, "%s\n", ok.error().message.c_str());
        return static_cast<int>(kFailure);
      }
      if (!edited->layout_kept && text && !text->empty()) {
        std::fprintf(stderr,
                     "%s: a key was added, so the file was re-emitted; its comments are gone\n",
                     set_file.c_str());
      }
      std::printf("%s: %zu key%s set\n", set_file.c_str(), assignments.size(),
                  assignments.size() == 1 ? "" : "s");
      return static_cast<int>(kOk);
    };
  });
}

}  // namespace yawscan::tools
