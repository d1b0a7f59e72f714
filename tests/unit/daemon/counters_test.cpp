// The `counters` command's flattening of the status reply: dotted paths, arrays keyed by their
// members' names, only numbers, and the prefix filter.
#include "yawscan/daemon/counters.hpp"

#include <gtest/gtest.h>

namespace yawscan::daemon {
namespace {

const nlohmann::json kStatus = nlohmann::json::parse(R"({
  "ok": true, "version": "1.2.3", "pid": 42, "uptime_s": 1.5,
  "config": {"file": "/etc/y.yaml", "generation": 3, "unsaved": ["log.level=debug"]},
  "threads": [
    {"name": "lms_rx", "running": true, "cycles": 100, "overruns": 0,
     "latency_us": {"last": 2.5, "max": 10.0}, "cpus": [1]},
    {"name": "assembler", "running": true, "cycles": 50, "overruns": 2}
  ],
  "devices": {"can": {"state": "open", "frames": {"drive": {"frames": 7, "lost": 1}}},
              "lms": null},
  "assembler": {"scans": {"lines_used": 900, "paused": false}, "odometry": {"sonar_m": [1.5, null]}},
  "rings": [{"name": "lms_rx.scans", "capacity": 64, "pushed": 9, "dropped": 0,
             "full_policy": "drop-newest"}]
})");

TEST(Counters, EveryNumberUnderItsDottedPathWithArraysKeyedByName) {
  const nlohmann::json c = flatten_counters(kStatus);
  EXPECT_EQ(c["pid"], 42);
  EXPECT_DOUBLE_EQ(c["uptime_s"].get<double>(), 1.5);
  EXPECT_EQ(c["config.generation"], 3);
  EXPECT_EQ(c["threads.lms_rx.cycles"], 100);
  EXPECT_EQ(c["threads.assembler.overruns"], 2);
  EXPECT_DOUBLE_EQ(c["threads.lms_rx.latency_us.max"].get<double>(), 10.0);
  EXPECT_EQ(c["devices.can.frames.drive.lost"], 1);
  EXPECT_EQ(c["assembler.scans.lines_used"], 900);
  // A ring's name keeps its dot; unnamed array elements are keyed by their index.
  EXPECT_EQ(c["rings.lms_rx.scans.dropped"], 0);
  EXPECT_EQ(c["rings.lms_rx.scans.capacity"], 64);
  EXPECT_EQ(c["threads.lms_rx.cpus.0"], 1);
  EXPECT_DOUBLE_EQ(c["assembler.odometry.sonar_m.0"].get<double>(), 1.5);
}

TEST(Counters, LeavesOutWhatIsNotANumber) {
  const nlohmann::json c = flatten_counters(kStatus);
  for (const char* k : {"ok", "version", "config.file", "config.unsaved.0",
                        "threads.lms_rx.running", "threads.lms_rx.name", "devices.can.state",
                        "devices.lms", "assembler.scans.paused", "assembler.odometry.sonar_m.1",
                        "rings.lms_rx.scans.full_policy", "rings.lms_rx.scans.name"}) {
    EXPECT_FALSE(c.contains(k)) << k;
  }
  for (const auto& [key, value] : c.items()) EXPECT_TRUE(value.is_number()) << key;
  EXPECT_EQ(c.size(), 17u);
}

TEST(Counters, ThePrefixKeepsOnlyTheKeysStartingWithIt) {
  const nlohmann::json rings = flatten_counters(kStatus, "rings.");
  EXPECT_EQ(rings.size(), 3u);  // capacity, pushed, dropped
  for (const auto& [key, value] : rings.items()) EXPECT_EQ(key.rfind("rings.", 0), 0u) << key;
  const nlohmann::json one = flatten_counters(kStatus, "threads.assembler.overruns");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one["threads.assembler.overruns"], 2);
  EXPECT_TRUE(flatten_counters(kStatus, "nothing.").empty());
  EXPECT_TRUE(flatten_counters(kStatus, "").size() == flatten_counters(kStatus).size());
}

TEST(Counters, ANonObjectStatusGivesAnEmptyObject) {
  EXPECT_TRUE(flatten_counters(nlohmann::json()).is_object());
  EXPECT_TRUE(flatten_counters(nlohmann::json()).empty());
  EXPECT_TRUE(flatten_counters(nlohmann::json("text")).empty());
}

}  // namespace
}  // namespace yawscan::daemon
