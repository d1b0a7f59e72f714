// The daemon's own configuration sections, as typed structs with defaults. Each struct lists its
// keys once in visit(); the YAML reader, writer and key lister all walk that one list.
// docs/config.md documents every key (a test checks that it does).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "yawscan/config/rules.hpp"

namespace yawscan::config {

// Octal permission bits written as a string ("0660").
struct FileMode {
  Reason operator()(const std::string& s) const;
};
std::uint32_t parse_file_mode(const std::string& s);  // assumes FileMode accepted it

struct DaemonConfig {
  std::string control_socket = "/run/yawscand/control.sock";
  std::string control_socket_mode = "0660";
  std::string control_socket_group;  // empty: the daemon's own group
  int stop_timeout_ms = 1000;

  template <class V>
  void visit(V& v) {
    v.field("control_socket", control_socket, AbsolutePath{});
    v.field("control_socket_mode", control_socket_mode, FileMode{});
    v.field("control_socket_group", control_socket_group);
    v.field("stop_timeout_ms", stop_timeout_ms, Range<int>{100, 60000});
  }
};

enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kCritical, kOff };
inline constexpr EnumNames<LogLevel, 7> kLogLevelNames{{{"trace", LogLevel::kTrace},
                                                        {"debug", LogLevel::kDebug},
                                                        {"info", LogLevel::kInfo},
                                                        {"warn", LogLevel::kWarn},
                                                        {"error", LogLevel::kError},
                                                        {"critical", LogLevel::kCritical},
                                                        {"off", LogLevel::kOff}}};
constexpr const auto& enum_names(LogLevel) { return kLogLevelNames; }

struct LogConfig {
  LogLevel level = LogLevel::kInfo;
  int rt_ring_capacity = 256;  // records per hard-timed thread
  int drain_period_ms = 20;

  template <class V>
  void visit(V& v) {
    v.field("level", level);
    v.field("rt_ring_capacity", rt_ring_capacity, Range<int>{16, 65536});
    v.field("drain_period_ms", drain_period_ms, Range<int>{1, 1000});
  }
};

struct MemoryConfig {
  bool lock = true;              // mlockall(MCL_CURRENT | MCL_FUTURE)
  int prefault_stack_kib = 256;  // touched on every hard-timed thread's stack
  int prefault_heap_mib = 16;    // touched once at start and kept by malloc

  template <class V>
  void visit(V& v) {
    v.field("lock", lock);
    v.field("prefault_stack_kib", prefault_stack_kib, Range<int>{0, 8192});
    v.field("prefault_heap_mib", prefault_heap_mib, Range<int>{0, 4096});
  }
};

struct SupervisorConfig {
  int check_period_ms = 100;   // how often heartbeats are compared
  int stall_timeout_ms = 500;  // a hard-timed thread silent this long is stalled

  template <class V>
  void visit(V& v) {
    v.field("check_period_ms", check_period_ms, Range<int>{10, 10000});
    v.field("stall_timeout_ms", stall_timeout_ms, Range<int>{20, 60000});
  }
};

enum class SchedPolicy { kFifo, kOther };
inline constexpr EnumNames<SchedPolicy, 2> kSchedPolicyNames{
    {{"fifo", SchedPolicy::kFifo}, {"other", SchedPolicy::kOther}}};
constexpr const auto& enum_names(SchedPolicy) { return kSchedPolicyNames; }

// How one thread is scheduled. Priority applies to SCHED_FIFO only.
struct ThreadSpec {
  bool enabled = true;
  SchedPolicy policy = SchedPolicy::kFifo;
  int priority = 50;
  std::vector<int> cpus;  // empty: any CPU
  int period_us = 1000;   // the thread's loop period

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("policy", policy);
    v.field("priority", priority, Range<int>{1, 99});
    v.field("cpus", cpus, Range<int>{0, 1023});
    v.field("period_us", period_us, Range<int>{50, 1000000});
  }
};

inline ThreadSpec fifo_thread(int priority) {
  ThreadSpec t;
  t.priority = priority;
  return t;
}

// The hard-timed threads of the pipeline (docs/architecture.md).
struct ThreadsConfig {
  ThreadSpec lms_rx = fifo_thread(80);
  ThreadSpec can_rx = fifo_thread(80);
  ThreadSpec gpio_rx = fifo_thread(75);
  ThreadSpec assembler = fifo_thread(70);

  template <class V>
  void visit(V& v) {
    v.field("lms_rx", lms_rx);
    v.field("can_rx", can_rx);
    v.field("gpio_rx", gpio_rx);
    v.field("assembler", assembler);
  }
};

enum class LmsVariant { k180x1, k180x05, k100x1, k100x05, k100x025 };
inline constexpr EnumNames<LmsVariant, 5> kLmsVariantNames{{{"180x1", LmsVariant::k180x1},
                                                            {"180x0.5", LmsVariant::k180x05},
                                                            {"100x1", LmsVariant::k100x1},
                                                            {"100x0.5", LmsVariant::k100x05},
                                                            {"100x0.25", LmsVariant::k100x025}}};
constexpr const auto& enum_names(LmsVariant) { return kLmsVariantNames; }

enum class LmsUnits { kMm, kCm };
inline constexpr EnumNames<LmsUnits, 2> kLmsUnitsNames{
    {{"mm", LmsUnits::kMm}, {"cm", LmsUnits::kCm}}};
constexpr const auto& enum_names(LmsUnits) { return kLmsUnitsNames; }

// The SICK LMS 291 on its serial port (docs/config.md "lms").
struct LmsConfig {
  bool enabled = true;
  std::string device = "/dev/lms291";
  int baud = 500000;  // streaming baud; the unit is found at any baud first
  LmsVariant variant = LmsVariant::k180x1;
  LmsUnits units = LmsUnits::kMm;
  int measuring_mode = 0;  // configuration byte 5: value layout (docs/protocols.md)
  int internal_delay_us = 6667;
  int stall_periods = 3;
  int reconnect_ms = 1000;
  int ring_capacity = 64;  // scans buffered for the assembler
  bool any_status_family = false;

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("device", device, AbsolutePath{});
    v.field("baud", baud, OneOf<int>{{9600, 19200, 38400, 500000}});
    v.field("variant", variant);
    v.field("units", units);
    v.field("measuring_mode", measuring_mode, OneOf<int>{{0, 1, 2, 3, 4, 5, 6, 15}});
    v.field("internal_delay_us", internal_delay_us, Range<int>{0, 100000});
    v.field("stall_periods", stall_periods, Range<int>{2, 100});
    v.field("reconnect_ms", reconnect_ms, Range<int>{50, 60000});
    v.field("ring_capacity", ring_capacity, Range<int>{4, 4096});
    v.field("any_status_family", any_status_family);
  }
};

struct YawscanConfig {
  DaemonConfig daemon;
  LogConfig log;
  MemoryConfig memory;
  SupervisorConfig supervisor;
  ThreadsConfig threads;
  LmsConfig lms;

  template <class V>
  void visit(V& v) {
    v.field("daemon", daemon);
    v.field("log", log);
    v.field("memory", memory);
    v.field("supervisor", supervisor);
    v.field("threads", threads);
    v.field("lms", lms);
  }
};

}  // namespace yawscan::config
