#include "yawscan/sim/reconstruct_files.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/file_io.hpp"
#include "yawscan/drivers/png_image.hpp"
#include "yawscan/sim/world/ground_truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"

namespace yawscan::sim {

namespace {

using core::reconstruct::GridCell;

struct Rgb {
  std::uint8_t r, g, b;
};

constexpr Rgb kUnseen{200, 200, 200}, kUnsure{255, 220, 150}, kFree{255, 255, 255},
    kBlocked{40, 40, 40}, kPath{30, 110, 230}, kNode{220, 30, 30}, kOpenTree{0, 160, 0},
    kErased{230, 120, 120};

void put(Picture& p, long x, long y, Rgb c) {
  if (x < 0 || y < 0 || x >= p.width || y >= p.height) return;
  std::uint8_t* px = &p.rgb[(std::size_t(y) * std::size_t(p.width) + std::size_t(x)) * 3];
  px[0] = c.r;
  px[1] = c.g;
  px[2] = c.b;
}

void segment(Picture& p, Eigen::Vector2d a, Eigen::Vector2d b, Rgb c) {
  const int n = std::max(1, int(std::ceil((b - a).lpNorm<Eigen::Infinity>())));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d q = a + (b - a) * (double(i) / n);
    put(p, std::lround(q.x()), std::lround(q.y()), c);
  }
}

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

nlohmann::json pose_json(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d p = t.translation();
  return {p.x(), p.y(), p.z(), yaw_of(t)};
}

// Horizontal and vertical (m), heading and tilt (rad).
nlohmann::json bounds_json(const core::registration::OdometryBounds& b) {
  return {b.horizontal_m, b.vertical_m, b.yaw_rad, b.tilt_rad};
}

}  // namespace

Picture grid_picture(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run,
                     int scale) {
  const auto& g = loop.grid();
  Picture p;
  p.width = g.width() * scale;
  p.height = g.height() * scale;
  p.rgb.assign(std::size_t(p.width) * std::size_t(p.height) * 3, 0);
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const GridCell s = g.at(x, y);
      const Rgb c = s == GridCell::kFree      ? kFree
                    : s == GridCell::kBlocked ? kBlocked
                    : s == GridCell::kUnsure  ? kUnsure
                                              : kUnseen;
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx)
          put(p, x * scale + dx, (g.height() - 1 - y) * scale + dy, c);
    }
  auto px = [&](const Eigen::Vector2d& w) {
    const Eigen::Vector2d c = (w - g.origin()) / g.cell_m() * scale;
    return Eigen::Vector2d(c.x(), p.height - 1 - c.y());
  };
  for (std::size_t i = 0; i < run.scans.size(); ++i) {
    const auto& path = run.scans[i].step.path;
    for (std::size_t k = 1; k < path.size(); ++k) segment(p, px(path[k - 1]), px(path[k]), kPath);
  }
  const double tree_px = 0.8 / g.cell_m() * scale;
  for (const auto& node : loop.topology().nodes()) {
    const Eigen::Vector2d c = px(node.position);
    for (int t = 0; t < 8; ++t) {
      const double a = t * M_PI / 4.0;
      segment(p, c, c + tree_px * Eigen::Vector2d(std::cos(a), -std::sin(a)),
              node.open[std::size_t(t)] ? kOpenTree : kErased);
    }
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        put(p, std::lround(c.x()) + dx, std::lround(c.y()) + dy, kNode);
  }
  return p;
}

Picture hex_map_picture(const core::reconstruct::HexMap& m) {
  Picture p;
  p.width = p.height = m.size;
  p.rgb.assign(std::size_t(m.size) * std::size_t(m.size) * 3, 0);
  float s_max = 0.0f;
  for (float s : m.coverage) s_max = std::max(s_max, s);
  for (int y = 0; y < m.size; ++y)
    for (int x = 0; x < m.size; ++x) {
      const std::size_t c = std::size_t(y * m.size + x);
      Rgb col = kUnseen;
      bool occupied = false;
      for (int l = 0; l < m.layers; ++l)
        occupied |= m.at(l, int(c)) == core::reconstruct::VoxelState::kOccupied;
      if (occupied) {
        col = kBlocked;
      } else if (m.motion[c] == core::reconstruct::Motion::kMovable) {
        // White to green with the scanning coverage S.
        const double f = s_max > 0.0f ? double(m.coverage[c] / s_max) : 0.0;
        col = {std::uint8_t(255 * (1 - f)), 255, std::uint8_t(255 * (1 - f))};
      } else if (m.motion[c] == core::reconstruct::Motion::kPossiblyMovable) {
        col = kUnsure;
      } else if (m.conflicted[c]) {
        col = {180, 150, 220};
      }
      put(p, x, m.size - 1 - y, col);
    }
  const int s = m.scanner_cell;
  for (int d = -2; d <= 2 && s >= 0; ++d) {
    put(p, s % m.size + d, m.size - 1 - s / m.size, kNode);
    put(p, s % m.size, m.size - 1 - s / m.size + d, kNode);
  }
  return p;
}

std::string grid_svg(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run) {
  const auto& g = loop.grid();
  const double w = g.width() * g.cell_m(), h = g.height() * g.cell_m();
  const Eigen::Vector2d o = g.origin();
  char buf[256];
  std::string s;
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"%.2f %.2f %.2f %.2f\" "
                "width=\"%.0f\" height=\"%.0f\">\n<g transform=\"scale(1,-1)\">\n",
                o.x(), -(o.y() + h), w, h, w * 20, h * 20);
  s += buf;
  // Blocked cells as squares, merged along rows.
  s += "<path fill=\"#282828\" d=\"";
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width();) {
      if (g.at(x, y) != GridCell::kBlocked) {
        ++x;
        continue;
      }
      int e = x;
      while (e < g.width() && g.at(e, y) == GridCell::kBlocked) ++e;
      std::snprintf(buf, sizeof buf, "M%.2f %.2fh%.2fv%.2fh%.2fz", o.x() + x * g.cell_m(),
                    o.y() + y * g.cell_m(), (e - x) * g.cell_m(), g.cell_m(),
                    -(e - x) * g.cell_m());
      s += buf;
      x = e;
    }
  s += "\"/>\n";
  for (const auto& rec : run.scans) {
    const auto& path = rec.step.path;
    if (path.size() < 2) continue;
    s += "<polyline fill=\"none\" stroke=\"#1e6ee6\" stroke-width=\"0.05\" points=\"";
    for (const auto& q : path) {
      std::snprintf(buf, sizeof buf, "%.3f,%.3f ", q.x(), q.y());
      s += buf;
    }
    s += "\"/>\n";
  }
  int k = 0;
  for (const auto& node : loop.topology().nodes()) {
    for (int t = 0; t < 8; ++t) {
      const double a = t * M_PI / 4.0;
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.3f\" y1=\"%.3f\" x2=\"%.3f\" y2=\"%.3f\" stroke=\"%s\" "
                    "stroke-width=\"0.04\"/>\n",
                    node.position.x(), node.position.y(), node.position.x() + 0.8 * std::cos(a),
                    node.position.y() + 0.8 * std::sin(a),
                    node.open[std::size_t(t)] ? "#00a000" : "#e67878");
      s += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<circle cx=\"%.3f\" cy=\"%.3f\" r=\"0.15\" fill=\"#dc1e1e\"><title>scan %d"
                  "</title></circle>\n",
                  node.position.x(), node.position.y(), k++);
    s += buf;
  }
  s += "</g>\n</svg>\n";
  return s;
}

nlohmann::json run_json(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run,
                        const std::string& world, double wall_time_s) {
  nlohmann::json scans = nlohmann::json::array();
  for (const ScanRecord& r : run.scans) {
    const auto& s = r.step;
    nlohmann::json j = {
        {"scan", s.scan},
        {"t_s", r.time_s},
        {"path_before_m", r.path_before_m},
        {"truth", pose_json(r.truth)},
        {"odometry", pose_json(r.odometry)},
        {"guess", pose_json(s.guess)},
        {"registered", pose_json(r.registered)},
        {"masked_points", s.masked},
        {"decision", s.done ? "stop" : core::reconstruct::to_string(s.plan.decision)},
        {"rejected_targets", s.rejected}};
    if (s.scan > 0)
      j["registration"] = {{"iterations", s.registration.icp.iterations},
                           {"rmse_m", s.registration.icp.rmse_m},
                           {"converged", s.registration.icp.converged},
                           {"accepted", s.registered},
                           {"within_bounds", s.within_bounds},
                           {"relocalised", s.relocalised},
                           {"drive_reference", s.drive_reference},
                           {"plausible", bounds_json(s.plausible)},
                           {"drift", bounds_json(s.drift)},
                           {"found", pose_json(s.registration.reading_pose)},
                           {"correspondences", s.registration.icp.correspondences}};
    if (!s.done) {
      j["target"] = {s.plan.target.x(), s.plan.target.y()};
      j["gain"] = s.plan.gain;
      j["from_node"] = s.plan.node;
      j["tree"] = s.plan.tree;
      j["exploring"] = s.plan.exploring;
      nlohmann::json path = nlohmann::json::array();
      for (const auto& q : s.path) path.push_back({q.x(), q.y()});
      j["path"] = path;
    }
    scans.push_back(std::move(j));
  }
  nlohmann::json localisations = nlohmann::json::array();
  for (const LocalisationRecord& r : run.localisations) {
    const auto& l = r.localisation;
    localisations.push_back({{"after_scan", r.after_scan},
                             {"t_s", r.time_s},
                             {"truth", pose_json(r.truth)},
                             {"odometry", pose_json(r.odometry)},
                             {"found", pose_json(l.registration.reading_pose)},
                             {"accepted", l.registered},
                             {"within_bounds", l.within_bounds},
                             {"relocalised", l.relocalised},
                             {"drive_reference", l.drive_reference},
                             {"plausible", bounds_json(l.plausible)},
                             {"drift", bounds_json(l.drift)},
                             {"rmse_m", l.registration.icp.rmse_m},
                             {"iterations", l.registration.icp.iterations},
                             {"correspondences", l.registration.icp.correspondences}});
  }
  const auto& cfg = loop.config();
  return {{"format", "yawscan-reconstruction"},
          {"version", 1},
          {"world", world},
          {"strategy", cfg.strategy == core::reconstruct::Strategy::kPaper ? "paper" : "frontier"},
          {"beta", cfg.hex_map.beta},
          {"scans", run.scans.size()},
          {"path_m", run.path_m},
          {"sim_time_s", run.time_s},
          {"wall_time_s", wall_time_s},
          {"stopped_by_itself", run.stopped_by_itself},
          {"stop_reason", core::reconstruct::to_string(run.stop_reason)},
          {"open_trees_left", loop.topology().open_trees()},
          {"drive_scans", run.drive_scans},
          {"sonar",
           {{"stops", run.sonar_stops},
            {"blocked_s", run.blocked_s},
            {"replans", run.replans},
            {"legs_cut", run.legs_cut},
            {"retreats", run.retreats},
            {"closest_person_m", std::isfinite(run.closest_person_m)
                                     ? nlohmann::json(run.closest_person_m)
                                     : nlohmann::json(nullptr)}}},
          {"per_scan", scans},
          {"localisations", localisations}};
}

std::string scan_poses_csv(const ReconstructRun& run) {
  std::string s = "scan,t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad\n";
  char buf[256];
  for (std::size_t i = 0; i < run.scans.size(); ++i) {
    const Eigen::Isometry3d& t = run.scans[i].truth;
    const Eigen::Vector3d p = t.translation();
    const Eigen::Matrix3d r = t.linear();
    const double yaw = std::atan2(r(1, 0), r(0, 0)),
                 pitch = -std::asin(std::clamp(r(2, 0), -1.0, 1.0)),
                 roll = std::atan2(r(2, 1), r(2, 2));
    std::snprintf(buf, sizeof buf, "%zu,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n", i,
                  run.scans[i].time_s, p.x(), p.y(), p.z(), roll, pitch, yaw);
    s += buf;
  }
  return s;
}

core::Expected<void> write_reconstruction(const std::string& dir,
                                          const core::reconstruct::Reconstruction& loop,
                                          const ReconstructRun& run, const world::World& world,
                                          const std::vector<Picture>& hex_maps,
                                          double wall_time_s) {
  namespace fs = std::filesystem;
  for (const char* sub : {"clouds", "maps", "ground_truth"}) {
    std::error_code ec;
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec)
      return core::make_error(core::ErrorCode::kIo,
                              (fs::path(dir) / sub).string() + ": " + ec.message());
  }
  const std::string clouds = (fs::path(dir) / "clouds").string();
  char stem[32];
  for (std::size_t i = 0; i < loop.model().size(); ++i) {
    std::snprintf(stem, sizeof stem, "scan%03zu", i);
    for (auto f : {core::formats::CloudFormat::kPly, core::formats::CloudFormat::k3dtk})
      if (auto ok = drivers::write_cloud(loop.model()[i], f, clouds, stem); !ok)
        return tl::unexpected(ok.error());
  }
  const fs::path maps = fs::path(dir) / "maps";
  auto png = [](const Picture& p) {
    const auto bytes = drivers::encode_png_rgb(p.width, p.height, p.rgb);
    return std::string(bytes.begin(), bytes.end());
  };
  std::vector<std::pair<fs::path, std::string>> files = {
      {maps / "grid.png", png(grid_picture(loop, run))},
      {maps / "grid.svg", grid_svg(loop, run)},
      {fs::path(dir) / "run.json", run_json(loop, run, world.name, wall_time_s).dump(1) + "\n"},
      {fs::path(dir) / "ground_truth" / "world_mesh.ply", world::world_mesh_ply(world)},
      {fs::path(dir) / "ground_truth" / "scan_poses.csv", scan_poses_csv(run)},
  };
  for (std::size_t i = 0; i < hex_maps.size(); ++i) {
    std::snprintf(stem, sizeof stem, "hex_map%03zu.png", i);
    files.push_back({maps / stem, png(hex_maps[i])});
  }
  for (const auto& [path, text] : files) {
    if (text.empty())
      return core::make_error(core::ErrorCode::kIo, path.string() +
                                                        ": nothing to write (libpng "
                                                        "could not encode the picture)");
    if (auto ok = drivers::write_file_atomic(path.string(), text); !ok) return ok;
  }
  return {};
}

}  // namespace yawscan::sim
