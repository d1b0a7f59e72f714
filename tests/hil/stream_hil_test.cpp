// The live point stream end to end: yawscan-sim drives the robot, yawscand streams; real TCP
// clients — two `yawscanctl record` processes (sensor frame to PLY, world frame to PCD), one in
// this test comparing every streamed point with the daemon's own clouds, and one that never
// reads — while the daemon keeps writing clouds.
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "sim_robot.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace ws = drivers::stream;

struct Seen {
  float a, b, c, intensity;
};

// One whole scan as a client sees it: scan_start .. scan_end, the points by their time.
struct ScanSeen {
  std::uint32_t scan = 0;
  std::uint32_t announced = 0;               // the scan_end's point count
  std::multimap<std::int64_t, Seen> points;  // by time (lines read together may share times)
  std::size_t received = 0;
  std::uint64_t gaps = 0;
};

ScanSeen receive_one_scan(ws::StreamClient& c, std::chrono::seconds patience) {
  ScanSeen s;
  bool in_scan = false;
  const auto until = std::chrono::steady_clock::now() + patience;
  while (std::chrono::steady_clock::now() < until) {
    auto m = c.next(1s);
    if (!m) {
      ADD_FAILURE() << m.error().message;
      break;
    }
    if (!*m) continue;
    if (const auto* marker = std::get_if<ws::ScanMarker>(&(*m)->message)) {
      if ((*m)->type == ws::MsgType::kScanStart) {
        in_scan = true;
        s.scan = marker->scan;
        s.points.clear();
        s.received = 0;
      } else if (in_scan && marker->scan == s.scan) {
        s.announced = marker->points;
        return s;
      }
    } else if (const auto* p = std::get_if<ws::Points>(&(*m)->message)) {
      if (!in_scan) continue;
      EXPECT_EQ(p->header.scan, s.scan);
      for (std::size_t i = 0; i < p->count(); ++i) {
        const ws::WirePoint w = p->point(i);
        s.points.emplace(p->header.base_time_ns + w.dt_ns, Seen{w.a, w.b, w.c, w.intensity});
        ++s.received;
      }
    } else if (std::holds_alternative<ws::Gap>((*m)->message)) {
      ++s.gaps;
    }
  }
  ADD_FAILURE() << "no whole scan within " << patience.count() << " s";
  return s;
}

class Stream : public DaemonFixture {};

TEST_F(Stream, ClientsGetTheLiveScansInBothFramesAndAStalledOneHurtsNobody) {
  const std::string clouds = (dir_ / "clouds").string();
  SimRobot sim(dir_, "stream", "--world box --seed 7 --route-delay 2 --route-speed 0.3");
  ASSERT_TRUE(sim.started());
  std::ostringstream y;
  y << sim.daemon_yaml(socket_) << "clouds: {out_dir: " << clouds
    << ", formats: [ply]}\n"
    // A short queue and a small socket buffer: the stalled client must lose blocks here.
    << "stream: {port: 0, client_queue_blocks: 32, send_buffer_kib: 8, idle_timeout_s: 0}\n";
  write(y.str());
  start();
  const nlohmann::json s0 = status();
  ASSERT_TRUE(s0.contains("stream") && s0["stream"].contains("address")) << s0.dump(1);
  const std::string address = s0["stream"]["address"];
  EXPECT_THAT(log(), ::testing::HasSubstr("stream: " + address));

  // A client that subscribes and then never reads.
  auto endpoint = ws::parse_endpoint(address);
  ASSERT_TRUE(endpoint) << endpoint.error().message;
  ws::ClientOptions stalled_options;
  stalled_options.server = *endpoint;
  stalled_options.receive_buffer_bytes = 4096;
  auto stalled = ws::StreamClient::connect(stalled_options);
  ASSERT_TRUE(stalled) << stalled.error().message;

  // Two recording clients, as users run them.
  const std::string sensor_ply = (dir_ / "sensor.ply").string();
  const std::string world_pcd = (dir_ / "world.pcd").string();
  Process rec_sensor({kCtl, "record", "--stream", address, "--frame", "sensor", "--scans", "1",
                      "--out", sensor_ply, "--json"},
                     {}, (dir_ / "record_sensor.log").string());
  Process rec_world({kCtl, "record", "--stream", address, "--frame", "world", "--scans", "1",
                     "--out", world_pcd, "--json"},
                    {}, (dir_ / "record_world.log").string());

  // This test's own client in the world frame: one whole scan, point by point; then it leaves
  // (a client that stops reading would be a stalled one).
  ScanSeen seen;
  {
    ws::ClientOptions world_options;
    world_options.server = *endpoint;
    world_options.subscribe.frame = ws::Frame::kWorld;
    auto world = ws::StreamClient::connect(world_options);
    ASSERT_TRUE(world) << world.error().message;
    seen = receive_one_scan(*world, 3 * kPatience);
  }
  EXPECT_EQ(seen.gaps, 0u);
  EXPECT_GT(seen.points.size(), 10000u);
  EXPECT_EQ(seen.announced, seen.received);

  ASSERT_EQ(rec_sensor.wait_exit(3 * kPatience), 0);
  ASSERT_EQ(rec_world.wait_exit(3 * kPatience), 0);
  // The daemon's clouds are the same points: every streamed point of the scan is in a cloud
  // (once it is written), at the same time (to the ns a double in seconds keeps), with the same
  // world coordinates.
  std::size_t found = 0, same = 0;
  std::string unreadable;
  ASSERT_TRUE(eventually(
      [&] {
        std::multimap<std::int64_t, Seen> written;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(clouds, ec)) {
          auto c = drivers::read_cloud(e.path().string());
          if (!c) {  // being replaced, perhaps
            unreadable = c.error().message;
            continue;
          }
          for (std::size_t i = 0; i < c->size(); ++i)
            written.emplace(c->time_ns[i], Seen{c->x[i], c->y[i], c->z[i], c->intensity[i]});
        }
        found = same = 0;
        for (const auto& [t, p] : seen.points) {
          // The files hold times as seconds (a double): within 2 ns.
          bool in_cloud = false, equal = false;
          for (auto it = written.lower_bound(t - 2); it != written.end() && it->first <= t + 2;
               ++it) {
            in_cloud = true;
            equal = equal || (it->second.a == p.a && it->second.b == p.b && it->second.c == p.c);
          }
          found += in_cloud;
          same += equal;
        }
        return found == seen.points.size();
      },
      3 * kPatience))
      << found << " of " << seen.points.size() << " streamed points in the clouds " << unreadable;
  EXPECT_EQ(same, found);
  // The recordings open and hold a whole scan each.
  for (const std::string& f : {sensor_ply, world_pcd}) {
    auto c = drivers::read_cloud(f);
    ASSERT_TRUE(c) << f << ": " << c.error().message;
    EXPECT_GT(c->size(), 10000u) << f;
  }
  auto sensor = drivers::read_cloud(sensor_ply);
  ASSERT_TRUE(sensor);
  for (std::size_t i = 0; i < sensor->size(); i += 97) {
    EXPECT_GE(sensor->range_m[i], 0.1f);
    EXPECT_LE(sensor->range_m[i], 80.0f);
  }

  // The stalled client lost blocks; the others none.
  sockaddr_in local{};
  socklen_t len = sizeof local;
  ASSERT_EQ(::getsockname(stalled->fd(), reinterpret_cast<sockaddr*>(&local), &len), 0);
  const std::string stalled_peer = ":" + std::to_string(ntohs(local.sin_port));
  const nlohmann::json s = status();
  std::uint64_t stalled_dropped = 0, others_dropped = 0;
  for (const auto& c : s["stream"]["client_list"]) {
    const std::string peer = c["peer"];
    const bool is_stalled =
        peer.size() > stalled_peer.size() &&
        peer.compare(peer.size() - stalled_peer.size(), stalled_peer.size(), stalled_peer) == 0;
    (is_stalled ? stalled_dropped : others_dropped) += c["dropped"].get<std::uint64_t>();
  }
  EXPECT_GT(stalled_dropped, 0u) << s["stream"].dump(1);
  EXPECT_EQ(others_dropped, 0u) << s["stream"].dump(1);
  EXPECT_EQ(s["assembler"]["scans"]["stream_dropped"], 0) << s.dump(1);

  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait_exit(kPatience), 0) << log();
  sim.process().signal(SIGTERM);
  EXPECT_EQ(sim.process().wait_exit(kPatience), 0);
}

}  // namespace
}  // namespace yawscan::test
