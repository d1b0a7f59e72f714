// The Daemon's control commands beyond status and the devices (docs/protocols.md "Control
// socket"): scan start|stop|status|pattern, save, config get|set|reload and counters. They run
// on the control thread; configuration changes are handed to the main loop (change_config).
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <algorithm>
#include <cmath>

#include "yawscan/config/loader.hpp"
#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/control_requests.hpp"
#include "yawscan/daemon/counters.hpp"
#include "yawscan/daemon/daemon.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/scanner_setup.hpp"

namespace yawscan::daemon {

namespace {

std::string joined(const std::vector<std::string>& v, const char* separator) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : separator) + x;
  return s;
}

// What the reply of a change says about the file: `config set` never writes it.
std::string not_written(const std::string& file) {
  return "not written to " + file +
         ": a reload (SIGHUP, `yawscanctl config reload`) or a restart goes back to the file; "
         "`yawscanctl config set FILE` changes the file";
}

}  // namespace

Daemon::ConfigChange Daemon::config_change(bool reload, std::vector<std::string> assignments,
                                           std::string what) {
  ConfigChange c;
  c.reload = reload;
  c.assignments = std::move(assignments);
  c.what = std::move(what);
  return c;
}

nlohmann::json Daemon::scan_state() {
  const core::MonoTime now = mono_now();
  std::shared_lock devices_lock(devices_mutex_);
  nlohmann::json j = {{"ok", true}, {"paused", scan_paused_.load()}};
  {
    std::lock_guard lock(state_mutex_);
    j["pattern"] = config::name_of(config::kScanPatternNames, config_.scanner.pattern);
    j["variant"] = config::name_of(config::kLmsVariantNames, config_.lms.variant);
    j["scanning_speed_deg_s"] = scanning_speed_deg_s(config_);
    j["generation"] = generation_;
  }
  j["set_point_deg_s"] = nullptr;
  j["servo"] = nullptr;
  if (devices_.servo) {
    const nlohmann::json s = devices_.servo->status();
    j["set_point_deg_s"] = s.value("set_point_deg_s", 0.0);
    j["servo"] = s.value("state", "?");
  }
  if (devices_.assembler) {
    const nlohmann::json a = devices_.assembler->status(now);
    const nlohmann::json& scans = a["scans"];
    for (const char* k : {"lines_used", "lines_paused", "scans", "points"}) j[k] = scans[k];
    j["drive_speed_deg_s"] = a["drive"].value("speed_deg_s", 0.0);
  }
  return j;
}

nlohmann::json Daemon::scan_command(const nlohmann::json& request) {
  const auto action_it = request.find("action");
  if (action_it == request.end() || !action_it->is_string()) {
    return control_error("scan: needs a string \"action\": start, stop, status or pattern");
  }
  const std::string action = action_it->get<std::string>();
  if (action == "status") return scan_state();
  if (action == "pattern") {
    auto assignments = pattern_assignments(request);
    if (!assignments) return control_error(assignments.error().message);
    const nlohmann::json reply = change_config(config_change(false, *assignments, "scan pattern"));
    if (!reply.value("ok", false)) return reply;
    nlohmann::json j = scan_state();
    for (const char* k : {"restarted", "note"}) j[k] = reply[k];
    return j;
  }
  if (action != "start" && action != "stop") {
    return control_error("scan: unknown action \"" + action +
                         "\"; use start, stop, status or pattern");
  }
  const bool pause = action == "stop";
  std::string servo_error;
  {
    std::lock_guard scan_lock(scan_mutex_);
    std::shared_lock devices_lock(devices_mutex_);
    scan_paused_.store(pause);
    if (devices_.assembler) devices_.assembler->set_paused(pause);
    if (devices_.servo) {
      double speed = 0.0;
      if (!pause) {
        std::lock_guard lock(state_mutex_);
        // As ServoLink does with a start speed beyond the limit: clipped.
        speed = std::clamp(scanning_speed_deg_s(config_), -config_.servo.max_speed_deg_s,
                           config_.servo.max_speed_deg_s);
      }
      const nlohmann::json r =
          devices_.servo->handle({{"cmd", "drive"}, {"action", "speed"}, {"deg_s", speed}});
      if (!r.value("ok", false)) servo_error = r.value("error", "refused");
    }
  }
  if (!servo_error.empty()) {
    spdlog::warn("scan {}: lines {}, but the servo set point was not applied: {}", action,
                 pause ? "paused" : "used again", servo_error);
    return control_error("scan " + action + ": lines are " + (pause ? "paused" : "used again") +
                         ", but the servo set point was not applied: " + servo_error);
  }
  spdlog::info("scan {}: {}", action,
               pause ? "set point 0, LMS lines paused" : "scanning speed, LMS lines used");
  return scan_state();
}

nlohmann::json Daemon::save_command(const nlohmann::json& request) {
  config::CloudsConfig clouds;
  {
    std::lock_guard lock(state_mutex_);
    clouds = config_.clouds;
  }
  const auto r = save_request(request, clouds);
  if (!r) return control_error(r.error().message);
  std::shared_lock devices_lock(devices_mutex_);
  if (!devices_.writer) return control_error("save: the pipeline is not running");
  auto saved = devices_.writer->save_latest(r->dir, r->formats);
  if (!saved) return control_error("save: " + saved.error().message);
  spdlog::info("save: scan {} ({} points) written to {}", saved->index, saved->points, r->dir);
  nlohmann::json formats = nlohmann::json::array();
  for (const auto f : r->formats) formats.push_back(std::string(core::formats::to_string(f)));
  return {{"ok", true},
          {"dir", r->dir},
          {"formats", formats},
          {"files", saved->files},
          {"index", saved->index},
          {"points", saved->points}};
}

nlohmann::json Daemon::config_command(const nlohmann::json& request) {
  const auto action_it = request.find("action");
  if (action_it == request.end() || !action_it->is_string()) {
    return control_error("config: needs a string \"action\": get, set or reload");
  }
  const std::string action = action_it->get<std::string>();
  if (action == "set") {
    auto assignments = config_assignments(request);
    if (!assignments) return control_error(assignments.error().message);
    return change_config(config_change(false, *assignments, "config set"));
  }
  if (action == "reload") return change_config(config_change(true, {}, "config reload"));
  if (action != "get") {
    return control_error("config: unknown action \"" + action + "\"; use get, set or reload");
  }
  const auto key = request.find("key");
  if (key != request.end() && !key->is_null() && !key->is_string()) {
    return control_error("config get: \"key\" must be a dotted key path such as \"stream.port\"");
  }
  config::YawscanConfig running;
  nlohmann::json j = {{"ok", true}};
  {
    std::lock_guard lock(state_mutex_);
    running = config_;
    j["generation"] = generation_;
    j["unsaved"] = unsaved_;
  }
  const std::string yaml = config::to_yaml(running);
  const nlohmann::json tree = yaml_to_json(yaml);
  if (key != request.end() && key->is_string()) {
    auto value = config_value(tree, key->get<std::string>());
    if (!value) return control_error(value.error().message);
    j["key"] = *key;
    j["value"] = *value;
    return j;
  }
  j["file"] = config_path_;
  j["yaml"] = yaml;
  j["config"] = tree;
  return j;
}

nlohmann::json Daemon::counters_command(const nlohmann::json& request) {
  const auto prefix = request.find("prefix");
  if (prefix != request.end() && !prefix->is_null() && !prefix->is_string()) {
    return control_error("counters: \"prefix\" must be a string such as \"rings.\"");
  }
  const std::string p =
      prefix != request.end() && prefix->is_string() ? prefix->get<std::string>() : std::string();
  return {{"ok", true}, {"counters", flatten_counters(status_json(), p)}};
}

nlohmann::json Daemon::change_config(ConfigChange change) {
  auto c = std::make_shared<ConfigChange>(std::move(change));
  std::chrono::milliseconds wait{};
  {
    std::lock_guard lock(state_mutex_);
    // Stopping the pipeline may take the stop timeout, restarting it a few seconds more.
    wait = std::chrono::milliseconds(config_.daemon.stop_timeout_ms) + std::chrono::seconds(15);
  }
  {
    std::lock_guard lock(changes_mutex_);
    if (changes_closed_) return control_error(c->what + ": refused, the daemon is stopping");
    changes_.push_back(c);
  }
  const std::uint64_t one = 1;
  // It fails only when the counter is full (EAGAIN): then the main loop is woken already.
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
  std::unique_lock lock(changes_mutex_);
  if (changes_cv_.wait_for(lock, wait, [&] { return c->done; })) return c->reply;
  if (!c->started) {  // the main loop never got to it: withdrawn, so it never applies late
    changes_.erase(std::remove(changes_.begin(), changes_.end(), c), changes_.end());
    return control_error(c->what + ": not applied: the main loop was busy for " +
                         std::to_string(wait.count()) + " ms; try again");
  }
  return control_error(c->what + ": still being applied after " + std::to_string(wait.count()) +
                       " ms; its outcome shows in `yawscanctl status` (config.generation)");
}

void Daemon::run_config_changes() {
  while (true) {
    std::shared_ptr<ConfigChange> c;
    {
      std::lock_guard lock(changes_mutex_);
      if (changes_.empty()) return;
      c = changes_.front();
      changes_.pop_front();
      c->started = true;
    }
    nlohmann::json reply =
        c->reload ? reload(c->what.c_str()) : assign_config(c->assignments, c->what);
    {
      std::lock_guard lock(changes_mutex_);
      c->reply = std::move(reply);
      c->done = true;
    }
    changes_cv_.notify_all();
  }
}

void Daemon::close_config_changes() {
  {
    std::lock_guard lock(changes_mutex_);
    changes_closed_ = true;
    for (const auto& c : changes_) {
      c->reply = control_error(c->what + ": not applied, the daemon is stopping");
      c->done = true;
    }
    changes_.clear();
  }
  changes_cv_.notify_all();
}

nlohmann::json Daemon::assign_config(const std::vector<std::string>& assignments,
                                     const std::string& what) {
  // On the main loop: config_ is read without the lock here (only this thread writes it).
  const std::string place = "running configuration";
  auto edited = config::apply_assignments(config::to_yaml(config_), place, assignments);
  if (!edited) return config_refusal(what, edited.error());
  auto next = config::load_config_text(edited->text, place);
  if (!next) return config_refusal(what, next.error());
  const std::vector<std::string> later = next_start_keys(assignments);
  std::vector<std::string> applied;
  for (const std::string& a : assignments) {
    if (next_start_keys({a}).empty()) applied.push_back(a);
  }
  notifier_.reloading();
  spdlog::info("{}: {} (not written to {})", what, joined(assignments, ", "), config_path_);
  const Applied a = apply_config(std::move(*next), &applied, what);
  nlohmann::json reply = {
      {"ok", true},         {"generation", a.generation}, {"restarted", a.restarted},
      {"applied", applied}, {"written_to_file", false},   {"note", not_written(config_path_)}};
  if (!later.empty()) {
    reply["not_applied"] = later;
    reply["warning"] = joined(later, ", ") +
                       ": the daemon and stream sections take effect only at the next start, "
                       "which reads the file, so this has no effect; use `yawscanctl config set " +
                       config_path_ + " ...` and restart yawscand";
  }
  return reply;
}

}  // namespace yawscan::daemon
