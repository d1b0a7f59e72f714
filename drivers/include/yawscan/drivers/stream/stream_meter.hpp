// What a point-stream client sees, counted (yawscanctl stream stats, record, the load tool):
// messages, blocks and points, scans, the data sequence's gaps (told by the server's gap
// messages, or jumps nothing explained), and each block's latency from its telegram's last byte
// (received_ns) to its receipt here. Pure: the receipt time comes in; no per-point work.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "yawscan/core/latency_histogram.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/stream/stream_messages.hpp"

namespace yawscan::drivers::stream {

struct MeterCounts {
  std::uint64_t messages = 0;
  std::uint64_t blocks = 0, points = 0;  // points messages, and the points in them
  std::uint64_t scan_starts = 0, scan_ends = 0;
  std::uint64_t gap_messages = 0, missed = 0;    // the server's gap messages, the blocks they name
  std::uint64_t seq_jumps = 0, jump_missed = 0;  // sequence jumps no gap message explained
  std::uint64_t seq_backwards = 0;               // a data message older than the one before
  std::uint64_t statuses = 0, errors = 0;
  std::uint64_t gaps() const { return gap_messages + seq_jumps; }
  std::uint64_t all_missed() const { return missed + jump_missed; }
};

class StreamMeter {
 public:
  // Latency bins (2 us up to 1 s by default: 4 MB); beyond counts in the summary's overflow.
  explicit StreamMeter(core::Nanos bin_width = core::Nanos{2000}, std::size_t bins = 500000);

  void add(const Decoded& m, core::MonoTime receipt);
  void reset();

  const MeterCounts& counts() const { return counts_; }
  core::LatencySummary latency() const { return latency_.summary(); }  // of points blocks
  const std::optional<Status>& last_status() const { return status_; }
  const std::string& last_error() const { return error_; }  // an error message's text

 private:
  void data(std::uint64_t seq);

  MeterCounts counts_;
  core::LatencyHistogram latency_;
  std::optional<std::uint64_t> expected_;  // the next data message's sequence number
  std::optional<Status> status_;
  std::string error_;
};

}  // namespace yawscan::drivers::stream
