// Daemon calls for yawscanctl (see header).
#include "daemon_call.hpp"

#include <chrono>
#include <cstdio>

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
  auto reply =
      daemon::control_call(options.socket, request, std::chrono::milliseconds(options.timeout_ms));
  if (!reply) {
    std::fprintf(stderr, "yawscanctl %s: %s\n", what.c_str(), reply.error().message.c_str());
    return std::nullopt;
  }
  if (!reply->value("ok", false)) {
    std::fprintf(stderr, "yawscanctl %s: %s\n", what.c_str(),
                 reply->value("error", "refused").c_str());
    return std::nullopt;
  }
  return *reply;
}

}  // namespace yawscan::tools
