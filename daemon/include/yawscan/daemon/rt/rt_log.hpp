// Logging from hard-timed threads without formatting, allocating or locking: a fixed-size
// record (format string of static storage, up to four numeric or static-string arguments) is
// pushed into the thread's own SPSC ring; LogDrain formats it into spdlog on a normal thread.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <type_traits>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"

namespace yawscan::daemon {

struct LogArg {
  enum class Kind : std::uint8_t { kInt, kUint, kDouble, kText } kind = Kind::kInt;
  union {
    std::int64_t i;
    std::uint64_t u;
    double d;
    const char* text;  // static storage only
  };
  LogArg() : i(0) {}
};

struct LogRecord {
  static constexpr std::size_t kMaxArgs = 4;
  core::MonoTime time{};
  config::LogLevel level = config::LogLevel::kInfo;
  const char* format = "";  // fmt syntax ("{}"), static storage only
  std::uint8_t arg_count = 0;
  std::array<LogArg, kMaxArgs> args{};
};

// A hard-timed thread's logger. Cheap to call; drops (and counts) when its ring is full.
class RtLog {
 public:
  explicit RtLog(std::size_t capacity) : ring_(capacity) {}

  template <class... Args>
  void log(core::MonoTime now, config::LogLevel level, const char* format, Args... args) {
    static_assert(sizeof...(Args) <= LogRecord::kMaxArgs, "at most four log arguments");
    LogRecord r;
    r.time = now;
    r.level = level;
    r.format = format;
    r.arg_count = static_cast<std::uint8_t>(sizeof...(Args));
    std::size_t i = 0;
    ((r.args[i++] = pack(args)), ...);
    ring_.try_push(r);
  }

  SpscRing<LogRecord>& ring() { return ring_; }

 private:
  template <class T>
  static LogArg pack(T v) {
    LogArg a;
    if constexpr (std::is_floating_point_v<T>) {
      a.kind = LogArg::Kind::kDouble;
      a.d = static_cast<double>(v);
    } else if constexpr (std::is_same_v<T, const char*> || std::is_same_v<T, char*>) {
      a.kind = LogArg::Kind::kText;
      a.text = v;
    } else if constexpr (std::is_signed_v<T>) {
      a.kind = LogArg::Kind::kInt;
      a.i = static_cast<std::int64_t>(v);
    } else {
      static_assert(std::is_unsigned_v<T>, "log arguments: numbers or static C strings");
      a.kind = LogArg::Kind::kUint;
      a.u = static_cast<std::uint64_t>(v);
    }
    return a;
  }

  SpscRing<LogRecord> ring_;
};

}  // namespace yawscan::daemon
