// StreamMeter (see header).
#include "yawscan/drivers/stream/stream_meter.hpp"

namespace yawscan::drivers::stream {

StreamMeter::StreamMeter(core::Nanos bin_width, std::size_t bins) : latency_(bin_width, bins) {}

void StreamMeter::reset() {
  counts_ = {};
  latency_.reset();
  expected_.reset();
  status_.reset();
  error_.clear();
}

void StreamMeter::data(std::uint64_t seq) {
  if (expected_ && seq != *expected_) {
    if (seq > *expected_) {
      ++counts_.seq_jumps;
      counts_.jump_missed += seq - *expected_;
    } else {
      ++counts_.seq_backwards;
    }
  }
  expected_ = seq + 1;
}

void StreamMeter::add(const Decoded& m, core::MonoTime receipt) {
  ++counts_.messages;
  if (const auto* p = std::get_if<Points>(&m.message)) {
    ++counts_.blocks;
    counts_.points += p->count();
    data(p->header.seq);
    if (p->header.received_ns > 0) {
      latency_.record(receipt - core::mono_from_ns(p->header.received_ns));
    }
  } else if (const auto* s = std::get_if<ScanMarker>(&m.message)) {
    ++(m.type == MsgType::kScanStart ? counts_.scan_starts : counts_.scan_ends);
    data(s->seq);
  } else if (const auto* g = std::get_if<Gap>(&m.message)) {
    ++counts_.gap_messages;
    counts_.missed += g->missed;
    if (!expected_ || g->first_seq >= *expected_) {
      if (expected_) data(g->first_seq);  // a jump before the gap is still one
      expected_ = g->first_seq + g->missed;
    }
  } else if (const auto* st = std::get_if<Status>(&m.message)) {
    ++counts_.statuses;
    status_ = *st;
  } else if (const auto* e = std::get_if<ErrorMsg>(&m.message)) {
    ++counts_.errors;
    error_ = std::string(e->text);
  }
}

}  // namespace yawscan::drivers::stream
