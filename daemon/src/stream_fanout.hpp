// The stream server's fan-out (private to stream_server.cpp): encoded messages shared between
// clients, a client's bounded queue (drop-oldest, with a gap message before the next data
// message), its non-blocking writev, and the cutting of points into one block per view.
#pragma once

#include <sys/uio.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "yawscan/core/time.hpp"
#include "yawscan/daemon/stream_item.hpp"
#include "yawscan/drivers/stream/stream_messages.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::daemon::stream_detail {

namespace ws = drivers::stream;

// One encoded message, shared by every client it is queued to.
struct Message {
  bool data = false;  // points or a scan marker: counted, droppable, has a sequence number
  std::uint64_t seq = 0;
  bool gap = false;  // a gap message: what it tells, so that a later drop can extend it
  std::uint64_t gap_first = 0, gap_missed = 0;
  std::vector<std::uint8_t> bytes;
};
using MessageRef = std::shared_ptr<const Message>;

template <class M>
MessageRef control_message(const M& m) {
  auto msg = std::make_shared<Message>();
  ws::encode(msg->bytes, m);
  return msg;
}

struct View {
  ws::Frame frame = ws::Frame::kSensor;
  std::uint16_t decimation = 1;
  bool operator==(const View&) const = default;
};

struct Client {
  std::uint64_t id = 0;
  drivers::UniqueFd fd;
  std::string peer;
  core::MonoTime connected{};
  core::MonoTime progress{};  // last time it took bytes (or had nothing waiting)
  core::MonoTime next_status{};
  ws::MessageFramer framer{ws::kMaxClientMessage};
  bool subscribed = false;
  ws::Subscribe sub;
  std::deque<MessageRef> out;  // in order; out.front() may be partly sent
  std::size_t offset = 0;      // bytes of out.front() already sent
  std::size_t data_queued = 0;
  bool writable_wanted = false;
  bool closing = false;  // an error was queued: close once it is sent
  core::MonoTime close_by{};
  std::uint64_t sent = 0, dropped = 0, bytes = 0, gaps = 0;
};

// Sends what the socket takes now (never blocks). Returns the bytes sent; `alive` false when
// the peer is gone.
std::size_t flush(Client& c, core::MonoTime now, bool& alive, std::vector<iovec>& scratch);

// Queues a data message. A full queue (`capacity` data messages) first offers the socket what it
// holds, then drops its oldest data message not yet begun, and puts a gap message in its place
// (or extends the one already there) so the client learns of it before the next data. Returns
// whether one was dropped; adds the bytes its flush sent to `sent_bytes`.
bool queue_data(Client& c, const MessageRef& m, std::size_t capacity, core::MonoTime now,
                std::vector<iovec>& scratch, std::uint64_t& sent_bytes);

// Drops what is queued but not begun and queues an error; the client closes once it is out.
void queue_error(Client& c, ws::ErrorCode code, const std::string& text, core::MonoTime now);

// The block being cut from the ring: its points, then its message once per view.
class BlockCutter {
 public:
  BlockCutter() { points_.reserve(ws::kMaxBlockPoints); }
  void add(const StreamPoint& p) { points_.push_back(p); }
  bool empty() const { return points_.empty(); }
  bool full() const { return points_.size() >= ws::kMaxBlockPoints; }
  std::int64_t base_time_ns() const { return points_.front().time_ns; }
  // The block in view `v` (encoded on first use); `header` gives seq, times, scan, line.
  MessageRef message(const View& v, const ws::PointsHeader& header);
  void clear();  // the next block begins
  std::uint64_t encodings() const { return encodings_; }

 private:
  std::vector<StreamPoint> points_;
  std::vector<std::pair<View, MessageRef>> views_;
  std::uint64_t encodings_ = 0;
};

}  // namespace yawscan::daemon::stream_detail
