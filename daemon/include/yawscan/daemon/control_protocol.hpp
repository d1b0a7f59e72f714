// The control socket's protocol (docs/protocols.md): one JSON object per line each way.
// Request {"cmd": "status"}; reply {"ok": true, ...} or {"ok": false, "error": "..."}.
// Shared by the daemon's server and yawscanctl's client.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "yawscan/core/error.hpp"

namespace yawscan::daemon {

inline constexpr int kControlProtocolVersion = 1;
inline constexpr std::size_t kMaxControlLine = 64 * 1024;

// Parses and checks one request line (without its newline): an object with a string "cmd".
core::Expected<nlohmann::json> parse_control_request(std::string_view line);

nlohmann::json control_error(const std::string& message);

// Accumulates bytes from a stream and yields complete lines; refuses over-long lines.
class LineFramer {
 public:
  // Appends bytes; false if a line grew past kMaxControlLine (the connection should close).
  bool feed(std::string_view bytes);
  // Moves the next complete line (without "\n") into `line`; false when none is complete.
  bool next(std::string& line);

 private:
  std::string buffer_;
};

// Client side: connects to the Unix socket, sends one request, waits for one reply.
core::Expected<nlohmann::json> control_call(const std::string& socket_path,
                                            const nlohmann::json& request,
                                            std::chrono::milliseconds timeout);

}  // namespace yawscan::daemon
