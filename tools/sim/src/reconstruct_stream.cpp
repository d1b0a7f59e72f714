#include "yawscan/sim/reconstruct_stream.hpp"

#include "yawscan/config/sections.hpp"

namespace yawscan::sim {

core::Expected<std::unique_ptr<ReconstructStream>> ReconstructStream::open(
    const std::string& serve, int wait_clients, std::chrono::seconds wait_timeout,
    const std::function<void(const std::string&)>& on_listening) {
  const config::YawscanConfig defaults;  // the LMS 291 and mount the simulated robot carries
  auto server = daemon::serve_offline(defaults.stream, serve, daemon::stream_description(defaults),
                                      wait_clients, wait_timeout, on_listening);
  if (!server) return tl::unexpected(server.error());
  return std::unique_ptr<ReconstructStream>(new ReconstructStream(std::move(*server)));
}

void ReconstructStream::push(const daemon::StreamItem& item) {
  // Backpressure instead of drops: the server empties the ring and the clients' queues.
  server_->wait_for_room();
  server_->ring().try_push(item);  // room for it: this thread is the ring's one producer
}

void ReconstructStream::publish(const core::Cloud& cloud) {
  using Kind = daemon::StreamItem::Kind;
  const std::uint32_t scan = next_scan_++;
  push(daemon::StreamItem::of(Kind::kScanStart, daemon::marker_at(cloud.origin, scan)));
  std::uint32_t in_line = 0;
  const auto line_end = [&](std::size_t last) {
    const std::uint32_t l = cloud.line[last];
    daemon::StreamMarker end =
        daemon::marker_at(l < cloud.track.size() ? cloud.track[l] : cloud.origin, scan);
    end.time_ns = cloud.time_ns[last];
    end.received_ns = cloud.time_ns[last];
    end.line = l;
    end.points = in_line;
    push(daemon::StreamItem::of(Kind::kLineEnd, end));
    server_->bell().ring();
    in_line = 0;
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i > 0 && cloud.line[i] != cloud.line[i - 1]) line_end(i - 1);
    push(daemon::StreamItem::of(daemon::StreamPoint{
        cloud.time_ns[i], cloud.range_m[i], cloud.theta_rad[i], cloud.phi_rad[i],
        cloud.intensity[i], cloud.x[i], cloud.y[i], cloud.z[i], cloud.beam[i]}));
    ++in_line;
  }
  if (!cloud.empty()) line_end(cloud.size() - 1);
  daemon::StreamMarker end =
      daemon::marker_at(cloud.track.empty() ? cloud.origin : cloud.track.back(), scan);
  end.points = std::uint32_t(cloud.size());
  if (!cloud.empty()) end.time_ns = cloud.time_ns.back();
  push(daemon::StreamItem::of(Kind::kScanEnd, end));
  server_->bell().ring();
}

void ReconstructStream::finish(std::chrono::milliseconds timeout) { server_->finish(timeout); }

}  // namespace yawscan::sim
