// Test helpers for running the real binaries: a child process with its own environment, a
// systemd-style notify socket to receive what the daemon sends, and condition waits with
// generous deadlines (never fixed sleeps as synchronisation).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace yawscan::test {

class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::map<std::string, std::string>& extra_env,
          const std::string& stderr_path = "");
  ~Process();  // kills the child if it still runs
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  int pid() const { return pid_; }
  void signal(int sig) const;
  // The exit status (exit code, or 128+signal) once the child has exited within `timeout`.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  bool running();

 private:
  int pid_ = -1;
  int pidfd_ = -1;
  std::optional<int> status_;
};

// A datagram socket that plays systemd's NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(std::string path);
  ~NotifySocket();
  const std::string& path() const { return path_; }
  // Waits for a datagram containing `needle`; every datagram received is kept in messages().
  bool wait_for(const std::string& needle, std::chrono::milliseconds timeout);
  std::size_t count(const std::string& needle) const;
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  bool receive(std::chrono::milliseconds timeout);
  std::string path_;
  int fd_ = -1;
  std::vector<std::string> messages_;
};

// Runs a shell command, returns its exit code and stdout (stderr goes to stdout too).
struct CommandResult {
  int code = -1;
  std::string output;
};
CommandResult run_command(const std::string& command);

// Polls `condition` every few milliseconds until it holds or `timeout` passes.
bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

}  // namespace yawscan::test
