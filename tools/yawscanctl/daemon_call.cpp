// Daemon calls for yawscanctl (see header).
#include "daemon_call.hpp"

#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "yawscan/daemon/control_protocol.hpp"

namespace yawscan::tools {

void add_daemon_options(CLI::App* command, DaemonCallOptions& options) {
  command
      ->add_option("-s,--socket", options.socket,
                   "the daemon's control socket (daemon.control_socket)")
      ->capture_default_str();
  command->add_option("--timeout-ms", options.timeout_ms, "how long to wait for the reply")
      ->capture_default_str();
  command->add_flag("--json", options.json, "print the daemon's reply as JSON (docs/protocols.md)");
}

std::optional<nlohmann::json> call_daemon(const DaemonCallOptions& options,
                                          const nlohmann::json& request, const std::string& what) {
  nlohmann::json reply;
  if (call_daemon(options, request, what, reply) != kOk) return std::nullopt;
  return reply;
}

int call_daemon(const DaemonCallOptions& options, const nlohmann::json& request,
                const std::string& what, nlohmann::json& reply) {
  auto r =
      daemon::control_call(options.socket, request, std::chrono::milliseconds(options.timeout_ms));
  if (!r) {
    std::fprintf(stderr, "yawscanctl %s: %s\n", what.c_str(), r.error().message.c_str());
    return kFailure;
  }
  reply = std::move(*r);
  if (!reply.value("ok", false)) {
    std::fprintf(stderr, "yawscanctl %s: %s\n", what.c_str(),
                 reply.value("error", "refused").c_str());
    return reply.contains("diagnostics") ? kInvalidConfig : kFailure;
  }
  return kOk;
}

}  // namespace yawscan::tools
