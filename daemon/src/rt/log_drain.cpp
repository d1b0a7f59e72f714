// LogDrain: formats RtLog records into spdlog on a normal thread (see header).
#include "yawscan/daemon/rt/log_drain.hpp"

#include <fmt/args.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "yawscan/daemon/logging.hpp"

namespace yawscan::daemon {

std::string format_record(const LogRecord& record) {
  fmt::dynamic_format_arg_store<fmt::format_context> store;
  for (std::size_t i = 0; i < record.arg_count && i < LogRecord::kMaxArgs; ++i) {
    const LogArg& a = record.args[i];
    switch (a.kind) {
      case LogArg::Kind::kInt:
        store.push_back(a.i);
        break;
      case LogArg::Kind::kUint:
        store.push_back(a.u);
        break;
      case LogArg::Kind::kDouble:
        store.push_back(a.d);
        break;
      case LogArg::Kind::kText:
        store.push_back(a.text ? a.text : "(null)");
        break;
    }
  }
  try {
    return fmt::vformat(record.format, store);
  } catch (const fmt::format_error& e) {
    return std::string("(bad log format \"") + record.format + "\": " + e.what() + ")";
  }
}

void LogDrain::add(std::string thread_name, RtLog* log) {
  std::lock_guard lock(mutex_);
  sources_.push_back({std::move(thread_name), log});
}

void LogDrain::remove(RtLog* log) {
  std::lock_guard lock(mutex_);
  auto it =
      std::find_if(sources_.begin(), sources_.end(), [&](const Source& s) { return s.log == log; });
  if (it == sources_.end()) return;
  drain_source(*it);
  sources_.erase(it);
}

void LogDrain::drain_source(const Source& s) {
  LogRecord r;
  while (s.log->ring().try_pop(r)) {
    spdlog::log(to_spdlog(r.level), "[{}] {}", s.name, format_record(r));
  }
}

void LogDrain::drain_once() {
  std::lock_guard lock(mutex_);
  for (const auto& s : sources_) drain_source(s);
}

void LogDrain::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    while (running_.load(std::memory_order_acquire)) {
      drain_once();
      std::this_thread::sleep_for(period_);
    }
  });
}

void LogDrain::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  drain_once();
}

}  // namespace yawscan::daemon
