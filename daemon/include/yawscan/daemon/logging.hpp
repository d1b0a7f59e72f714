// spdlog set-up for the daemon and tools: stderr, with syslog-style "<N>" level prefixes and no
// timestamps when stderr is the journal (JOURNAL_STREAM), timestamps otherwise.
#pragma once

#include <spdlog/common.h>

#include "yawscan/config/sections.hpp"

namespace yawscan::daemon {

spdlog::level::level_enum to_spdlog(config::LogLevel level);
void setup_logging(config::LogLevel level);
void set_log_level(config::LogLevel level);

}  // namespace yawscan::daemon
