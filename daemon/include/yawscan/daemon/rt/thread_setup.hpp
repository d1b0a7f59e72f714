// One knob per function for real-time set-up; none throws, each reports what it could not do so
// the caller can warn once and run on (no CAP_SYS_NICE or CAP_IPC_LOCK, a container, CI).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::daemon {

// Each of these acts on the calling thread.
core::Expected<void> set_thread_name(std::string_view name);  // truncated to 15 bytes
core::Expected<void> set_fifo_priority(int priority);
// SCHED_FIFO for a thread outside the hard-timed set (the streamer): refused in a sanitizer build,
// for the reason apply_thread_spec gives.
core::Expected<void> set_fifo_priority_if_permitted(int priority);
core::Expected<void> set_normal_scheduling();
core::Expected<void> set_cpu_affinity(const std::vector<int>& cpus);
void prefault_stack(std::size_t bytes);

// What apply_thread_spec achieved; refusals are in the messages, never fatal.
struct ThreadSetupResult {
  bool realtime = false;       // SCHED_FIFO is in force
  bool pinned = false;         // the affinity asked for is in force
  std::string sched_error;     // empty when scheduling was applied
  std::string affinity_error;  // empty when affinity was applied (or none asked)
};

ThreadSetupResult apply_thread_spec(std::string_view name, const config::ThreadSpec& spec,
                                    std::size_t prefault_stack_bytes);

// Process-wide memory set-up: mlockall and a pre-faulted heap malloc keeps.
struct MemorySetupResult {
  bool locked = false;
  std::string lock_error;
  std::size_t heap_prefaulted_bytes = 0;
};

MemorySetupResult setup_memory(const config::MemoryConfig& memory);

}  // namespace yawscan::daemon
