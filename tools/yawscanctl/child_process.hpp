// A child process for yawscanctl demo: spawned with its stdout and stderr in files, a clean
// signal mask, signalled and reaped (killed if still running when destroyed).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "yawscan/core/error.hpp"

namespace yawscan::tools {

class ChildProcess {
 public:
  static core::Expected<ChildProcess> spawn(const std::vector<std::string>& argv,
                                            const std::string& stdout_path,
                                            const std::string& stderr_path);
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ~ChildProcess();

  void signal(int sig) const;
  // The exit status (code, or 128 + signal) if it has exited; waits up to `timeout`.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  bool running() { return !wait_exit(std::chrono::milliseconds(0)).has_value(); }
  int pid() const { return pid_; }

 private:
  explicit ChildProcess(int pid) : pid_(pid) {}
  int pid_ = -1;
  std::optional<int> status_;
};

// The directory of the running executable (to find its sibling programs).
std::string executable_dir();

}  // namespace yawscan::tools
