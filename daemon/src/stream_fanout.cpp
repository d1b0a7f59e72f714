// The stream server's fan-out (see stream_fanout.hpp).
#include "stream_fanout.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <limits>

namespace yawscan::daemon::stream_detail {

std::size_t flush(Client& c, core::MonoTime now, bool& alive, std::vector<iovec>& iov) {
  std::size_t total = 0;
  alive = true;
  while (!c.out.empty()) {
    iov.clear();
    for (std::size_t i = 0; i < c.out.size() && iov.size() < 64; ++i) {
      const auto& b = c.out[i]->bytes;
      const std::size_t skip = i == 0 ? c.offset : 0;
      iov.push_back({const_cast<std::uint8_t*>(b.data()) + skip, b.size() - skip});
    }
    msghdr msg{};
    msg.msg_iov = iov.data();
    msg.msg_iovlen = iov.size();
    const ssize_t n = ::sendmsg(c.fd.get(), &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) alive = false;
      break;
    }
    auto left = static_cast<std::size_t>(n);
    total += left;
    c.progress = now;
    while (left > 0 && !c.out.empty()) {
      const std::size_t rest = c.out.front()->bytes.size() - c.offset;
      if (left < rest) {
        c.offset += left;
        break;
      }
      left -= rest;
      if (c.out.front()->data) {
        ++c.sent;
        --c.data_queued;
      }
      c.out.pop_front();
      c.offset = 0;
    }
    if (c.offset > 0) break;  // the socket took part of a message: it is full
  }
  if (c.out.empty()) c.progress = now;
  c.bytes += total;
  return total;
}

bool queue_data(Client& c, const MessageRef& m, std::size_t capacity, core::MonoTime now,
                std::vector<iovec>& scratch, std::uint64_t& sent_bytes) {
  if (c.data_queued >= capacity) {
    bool alive = true;
    sent_bytes += flush(c, now, alive, scratch);
  }
  bool dropped = false;
  if (c.data_queued >= capacity) {
    const std::size_t begun = c.offset > 0 ? 1 : 0;  // out.front() is being sent
    for (std::size_t i = begun; i < c.out.size(); ++i) {
      if (!c.out[i]->data) continue;
      const std::uint64_t lost = c.out[i]->seq;
      c.out.erase(c.out.begin() + static_cast<std::ptrdiff_t>(i));
      --c.data_queued;
      ++c.dropped;
      dropped = true;
      auto gap = std::make_shared<Message>();
      gap->gap = true;
      gap->gap_first = lost;
      gap->gap_missed = 1;
      if (i > begun && c.out[i - 1]->gap) {  // the gap told here grows by one
        gap->gap_first = c.out[i - 1]->gap_first;
        gap->gap_missed = c.out[i - 1]->gap_missed + 1;
        c.out.erase(c.out.begin() + static_cast<std::ptrdiff_t>(i - 1));
        --i;
      } else {
        ++c.gaps;
      }
      ws::encode(gap->bytes, ws::Gap{gap->gap_first, gap->gap_missed, c.dropped});
      c.out.insert(c.out.begin() + static_cast<std::ptrdiff_t>(i), std::move(gap));
      break;
    }
  }
  c.out.push_back(m);
  ++c.data_queued;
  return dropped;
}

void queue_error(Client& c, ws::ErrorCode code, const std::string& text, core::MonoTime now) {
  if (c.closing) return;
  c.out.erase(c.out.begin() + (c.offset > 0 ? 1 : 0), c.out.end());
  c.data_queued = c.offset > 0 && c.out.front()->data ? 1 : 0;
  c.out.push_back(control_message(ws::ErrorMsg{code, text}));
  c.closing = true;
  c.close_by = now + std::chrono::seconds(1);
}

MessageRef BlockCutter::message(const View& v, const ws::PointsHeader& header) {
  for (const auto& [view, m] : views_) {
    if (view == v) return m;
  }
  auto msg = std::make_shared<Message>();
  msg->data = true;
  msg->seq = header.seq;
  ws::PointsHeader h = header;
  h.frame = v.frame;
  h.decimation = v.decimation;
  const std::size_t kept = (points_.size() + v.decimation - 1) / v.decimation;
  msg->bytes.reserve(ws::kHeaderSize + ws::kPointsHeaderSize + kept * ws::kPointSize);
  ws::PointsWriter w(msg->bytes);
  w.begin(h);
  const bool world = v.frame == ws::Frame::kWorld;
  for (std::size_t i = 0; i < points_.size(); i += v.decimation) {
    const StreamPoint& p = points_[i];
    const auto dt = static_cast<std::uint32_t>(std::clamp<std::int64_t>(
        p.time_ns - h.base_time_ns, 0, std::numeric_limits<std::uint32_t>::max()));
    w.add(world ? ws::WirePoint{dt, p.x, p.y, p.z, p.intensity}
                : ws::WirePoint{dt, p.range_m, p.theta_rad, p.phi_rad, p.intensity});
  }
  w.finish();
  ++encodings_;
  views_.emplace_back(v, std::move(msg));
  return views_.back().second;
}

void BlockCutter::clear() {
  points_.clear();
  views_.clear();
}

}  // namespace yawscan::daemon::stream_detail
