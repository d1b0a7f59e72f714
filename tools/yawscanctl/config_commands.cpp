// yawscanctl config validate|show|set (a configuration file) and config get|apply|reload (the
// running daemon's configuration, over its control socket).
#include <cstdio>

#include "commands.hpp"
#include "daemon_call.hpp"
#include "yawscan/config/loader.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::tools {

namespace {

int print_diagnostics(const config::Diagnostics& d) {
  std::fputs(config::to_string(d).c_str(), stderr);
  return kInvalidConfig;
}

struct LiveOptions : DaemonCallOptions {
  std::string key;
  std::vector<std::string> assignments;
};

void print_value(const nlohmann::json& v) {
  if (v.is_string()) {
    std::printf("%s\n", v.get<std::string>().c_str());
  } else {
    std::printf("%s\n", v.dump(v.is_structured() ? 2 : -1).c_str());
  }
}

void print_change(const nlohmann::json& r) {
  if (r.contains("warning")) {
    std::fprintf(stderr, "warning: %s\n", r.value("warning", "").c_str());
  }
  std::printf("configuration generation %d in force%s\n", r.value("generation", 0),
              r.value("restarted", false) ? "; the pipeline was restarted" : "");
  if (r.contains("note")) std::printf("%s\n", r.value("note", "").c_str());
}

// config get|apply|reload: the running daemon's configuration.
void add_live_commands(CLI::App* cfg, Action& action) {
  static LiveOptions opts;
  opts.timeout_ms = 30000;  // apply and reload may restart the pipeline

  CLI::App* get = cfg->add_subcommand(
      "get", "print the running daemon's configuration, or the value at KEY (e.g. stream.port)");
  get->add_option("KEY", opts.key, "a dotted key path or a section; without it, everything");
  add_daemon_options(get, opts);
  get->callback([&action] {
    action = [] {
      nlohmann::json request = {{"cmd", "config"}, {"action", "get"}};
      if (!opts.key.empty()) request["key"] = opts.key;
      nlohmann::json r;
      if (const int rc = call_daemon(opts, request, "config get", r); rc != kOk) return rc;
      if (opts.json) {
        std::printf("%s\n", r.dump(2).c_str());
      } else if (!opts.key.empty()) {
        print_value(r["value"]);
      } else {
        std::printf("# the running configuration of yawscand (generation %d; file %s)\n",
                    r.value("generation", 0), r.value("file", "?").c_str());
        for (const auto& a : r["unsaved"]) {
          std::printf("# not in the file: %s\n", a.get<std::string>().c_str());
        }
        std::fputs(r.value("yaml", "").c_str(), stdout);
      }
      return static_cast<int>(kOk);
    };
  });

  CLI::App* apply = cfg->add_subcommand(
      "apply",
      "change keys of the running daemon (validated; the pipeline restarted when needed); the "
      "file is NOT written");
  apply
      ->add_option("ASSIGNMENT", opts.assignments,
                   "key.path=value, the value in YAML (3, fifo, \"0600\", [0, 1])")
      ->required();
  add_daemon_options(apply, opts);
  apply->callback([&action] {
    action = [] {
      nlohmann::json r;
      const nlohmann::json request = {
          {"cmd", "config"}, {"action", "set"}, {"assignments", opts.assignments}};
      if (const int rc = call_daemon(opts, request, "config apply", r); rc != kOk) return rc;
      if (opts.json) {
        std::printf("%s\n", r.dump(2).c_str());
      } else {
        print_change(r);
      }
      return static_cast<int>(kOk);
    };
  });

  CLI::App* reload = cfg->add_subcommand(
      "reload",
      "make the running daemon reload its file (as SIGHUP does) and wait for the outcome");
  add_daemon_options(reload, opts);
  reload->callback([&action] {
    action = [] {
      nlohmann::json r;
      if (const int rc =
              call_daemon(opts, {{"cmd", "config"}, {"action", "reload"}}, "config reload", r);
          rc != kOk) {
        return rc;
      }
      if (opts.json) {
        std::printf("%s\n", r.dump(2).c_str());
      } else {
        std::printf("%s reloaded\n", r.value("file", "?").c_str());
        print_change(r);
      }
      return static_cast<int>(kOk);
    };
  });
}

}  // namespace

void add_config_commands(CLI::App& app, Action& action) {
  CLI::App* cfg = app.add_subcommand(
      "config",
      "configuration files (validate, show, set FILE) and the running daemon's configuration "
      "(get, apply, reload)");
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
      cfg->add_subcommand("show",
                          "print the effective configuration of FILE, defaults filled in "
                          "(`config get` asks the running daemon)");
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
  CLI::App* set = cfg->add_subcommand(
      "set",
      "change keys in FILE (validated first, written atomically); the running daemon reads it "
      "at `config reload`; `config apply` changes the running daemon instead");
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

  add_live_commands(cfg, action);
}

}  // namespace yawscan::tools
