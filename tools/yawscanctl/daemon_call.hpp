// What every yawscanctl subcommand that talks to the running daemon shares: the --socket,
// --timeout-ms and --json options, and one request with its failure printed as
// "yawscanctl WHAT: reason".
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace yawscan::tools {

struct DaemonCallOptions {
  std::string socket = "/run/yawscand/control.sock";
  int timeout_ms = 3000;
  bool json = false;
};

void add_daemon_options(CLI::App* command, DaemonCallOptions& options);

// The daemon's reply when it says ok; otherwise prints why (unreachable, or its refusal).
std::optional<nlohmann::json> call_daemon(const DaemonCallOptions& options,
                                          const nlohmann::json& request, const std::string& what);

// The same, as an exit code: 0 with `reply` set; 3 when the daemon refused a configuration
// change with the loader's diagnostics (its reply has "diagnostics"); 1 otherwise.
int call_daemon(const DaemonCallOptions& options, const nlohmann::json& request,
                const std::string& what, nlohmann::json& reply);

}  // namespace yawscan::tools
