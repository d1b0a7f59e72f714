// Real-time thread and memory set-up (see header).
#include "yawscan/daemon/rt/thread_setup.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define YAWSCAN_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define YAWSCAN_SANITIZED 1
#endif
#endif

namespace yawscan::daemon {

using core::ErrorCode;

namespace {

tl::unexpected<core::Error> os_error(const char* what, int err) {
  const ErrorCode code = (err == EPERM || err == EACCES) ? ErrorCode::kPermission : ErrorCode::kIo;
  return core::make_error(code, std::string(what) + ": " + std::strerror(err));
}

}  // namespace

core::Expected<void> set_thread_name(std::string_view name) {
  std::string n(name.substr(0, 15));
  if (int rc = pthread_setname_np(pthread_self(), n.c_str()); rc != 0) {
    return os_error("pthread_setname_np", rc);
  }
  return {};
}

core::Expected<void> set_fifo_priority(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  if (int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); rc != 0) {
    return os_error("SCHED_FIFO", rc);
  }
  return {};
}

core::Expected<void> set_normal_scheduling() {
  sched_param p{};
  if (int rc = pthread_setschedparam(pthread_self(), SCHED_OTHER, &p); rc != 0) {
    return os_error("SCHED_OTHER", rc);
  }
  return {};
}

core::Expected<void> set_cpu_affinity(const std::vector<int>& cpus) {
  if (cpus.empty()) return {};
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "CPU " + std::to_string(cpu) + " is out of range");
    }
    CPU_SET(static_cast<std::size_t>(cpu), &set);
  }
  if (int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set); rc != 0) {
    return os_error("CPU affinity", rc);
  }
  return {};
}

// Touches `bytes` of stack below the caller's frame so later growth cannot fault.
void prefault_stack(std::size_t bytes) {
  if (bytes == 0) return;
  // A VLA-free way to grow the stack: alloca is exactly right here.
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
}

core::Expected<void> set_fifo_priority_if_permitted(int priority) {
#ifdef YAWSCAN_SANITIZED
  (void)priority;
  return core::make_error(core::ErrorCode::kRefused, "SCHED_FIFO skipped in a sanitizer build");
#else
  return set_fifo_priority(priority);
#endif
}

ThreadSetupResult apply_thread_spec(std::string_view name, const config::ThreadSpec& spec,
                                    std::size_t prefault_stack_bytes) {
  ThreadSetupResult r;
  (void)set_thread_name(name);
  if (spec.policy == config::SchedPolicy::kFifo) {
#ifdef YAWSCAN_SANITIZED
    // The sanitizer runtimes guard their state with spin locks that back off with sched_yield,
    // which never lets a SCHED_OTHER holder run on a CPU owned by a spinning SCHED_FIFO thread:
    // shutdown could livelock for as long as RT throttling allows (seen under TSan).
    r.sched_error = "SCHED_FIFO skipped in a sanitizer build";
#else
    if (auto ok = set_fifo_priority(spec.priority); ok) {
      r.realtime = true;
    } else {
      r.sched_error = ok.error().message;
    }
#endif
  } else if (auto ok = set_normal_scheduling(); !ok) {
    r.sched_error = ok.error().message;
  }
  if (!spec.cpus.empty()) {
    if (auto ok = set_cpu_affinity(spec.cpus); ok) {
      r.pinned = true;
    } else {
      r.affinity_error = ok.error().message;
    }
  }
  prefault_stack(prefault_stack_bytes);
  return r;
}

MemorySetupResult setup_memory(const config::MemoryConfig& memory) {
  MemorySetupResult r;
#ifndef YAWSCAN_SANITIZED
  // Threads started from now on get this stack, not glibc's 8 MiB: with mlockall every page of
  // every stack is resident. (Not in a sanitizer build: nothing is locked there, and TSan's
  // thread creation refuses the changed default.)
  pthread_attr_t attr;
  if (::pthread_attr_init(&attr) == 0) {
    if (::pthread_attr_setstacksize(
            &attr, static_cast<std::size_t>(memory.thread_stack_kib) * 1024) == 0) {
      ::pthread_setattr_default_np(&attr);
    }
    ::pthread_attr_destroy(&attr);
  }
#endif
  if (memory.lock) {
#ifdef YAWSCAN_SANITIZED
    // Sanitizer runtimes map terabytes of shadow memory; locking it would exhaust the machine.
    r.lock_error = "mlockall skipped in a sanitizer build";
#else
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.locked = true;
    } else {
      r.lock_error = std::string("mlockall: ") + std::strerror(errno);
    }
#endif
  }
  // One malloc arena: per-thread arenas would each lock (and so make resident) what they grow to.
  ::mallopt(M_ARENA_MAX, 1);
  if (memory.prefault_heap_mib > 0) {
    // Keep freed memory in the process: no trimming and no mmap'd chunks given back.
    ::mallopt(M_TRIM_THRESHOLD, -1);
    ::mallopt(M_MMAP_MAX, 0);
    const std::size_t bytes = static_cast<std::size_t>(memory.prefault_heap_mib) << 20;
    auto* block = static_cast<volatile unsigned char*>(std::malloc(bytes));
    if (block != nullptr) {
      const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
      for (std::size_t i = 0; i < bytes; i += page) block[i] = 0;
      std::free(const_cast<unsigned char*>(block));
      r.heap_prefaulted_bytes = bytes;
    }
  }
  return r;
}

}  // namespace yawscan::daemon
