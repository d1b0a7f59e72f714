// The status reply's numbers as one flat object for the `counters` control command: every
// number under its dotted path ("rings.lms_rx.scans.dropped", "threads.assembler.overruns"),
// array elements named by their "name" member (by their index when they have none).
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

namespace yawscan::daemon {

// Every number in `status` (integers and reals; booleans, strings and nulls are left out) whose
// flat key starts with `prefix` (a plain string prefix; empty: all), sorted by key. A name
// containing dots stays as it is ("rings.lms_rx.scans.pushed" is ring "lms_rx.scans").
nlohmann::json flatten_counters(const nlohmann::json& status, std::string_view prefix = {});

}  // namespace yawscan::daemon
