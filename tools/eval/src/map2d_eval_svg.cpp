// The picture of a 2D map's evaluation (see map2d_eval.hpp, map2d_eval_svg).
#include <Eigen/Core>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include "yawscan/eval/map2d_eval.hpp"

namespace yawscan::eval {

namespace {

// Metres to pixels: x right, y up (SVG's y points down), a margin round the walls.
struct Frame {
  Eigen::Vector2d min, max;
  double scale;
  static constexpr double kMarginM = 1.0;
  Eigen::Vector2d px(const Eigen::Vector2d& p) const {
    return {(p.x() - min.x() + kMarginM) * scale, (max.y() - p.y() + kMarginM) * scale};
  }
  int width() const { return static_cast<int>((max.x() - min.x() + 2 * kMarginM) * scale) + 1; }
  int height() const { return static_cast<int>((max.y() - min.y() + 2 * kMarginM) * scale) + 1; }
};

void put_line(std::string& out, const Frame& f, const Eigen::Vector2d& a,
              const Eigen::Vector2d& b) {
  const Eigen::Vector2d pa = f.px(a), pb = f.px(b);
  char buf[128];
  std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n",
                pa.x(), pa.y(), pb.x(), pb.y());
  out += buf;
}

void put_dots(std::string& out, const Frame& f, const std::vector<Map2dEval::Sample>& samples,
              bool ok, const char* colour, double radius_px) {
  out += std::string("<g fill=\"") + colour + "\" stroke=\"none\">\n";
  for (const Map2dEval::Sample& s : samples) {
    if (s.ok != ok) continue;
    const Eigen::Vector2d p = f.px(s.p);
    char buf[96];
    std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\"/>\n", p.x(), p.y(),
                  radius_px);
    out += buf;
  }
  out += "</g>\n";
}

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string map2d_eval_svg(const Map2dEvaluator& evaluator, const Map2dEval& e, double px_per_m) {
  const auto& faces = evaluator.faces();
  const auto& path = evaluator.truth().trajectory.samples();
  Frame f{Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()),
          Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity()),
          std::clamp(px_per_m, 1.0, 1000.0)};
  const auto grow = [&f](const Eigen::Vector2d& p) {
    f.min = f.min.cwiseMin(p);
    f.max = f.max.cwiseMax(p);
  };
  for (const WallFace& w : faces) {
    grow(w.a);
    grow(w.b);
  }
  for (const auto& s : path) grow(s.base.translation.head<2>());
  if (!(f.min.x() <= f.max.x())) f.min = f.max = Eigen::Vector2d::Zero();

  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  char head[160];
  std::snprintf(head, sizeof head,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" "
                "height=\"%d\">\n<title>",
                f.width(), f.height());
  out += head;
  out += xml_escaped(e.world);
  std::snprintf(head, sizeof head, ": coverage %.3f, spurious %.3f</title>\n", e.coverage,
                e.spurious);
  out += head;
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";

  out += "<g stroke=\"#c8c8c8\" stroke-width=\"1\">\n";
  for (std::size_t i = 0; i < faces.size(); ++i) put_line(out, f, faces[i].a, faces[i].b);
  out += "</g>\n";

  if (!path.empty()) {
    out += "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"0.7\" points=\"";
    const std::size_t stride = std::max<std::size_t>(1, path.size() / 5000);
    for (std::size_t i = 0; i < path.size(); i += stride) {
      const Eigen::Vector2d p = f.px(path[i].base.translation.head<2>());
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", p.x(), p.y());
      out += buf;
    }
    out += "\"/>\n";
  }

  out += "<g stroke=\"#1f5fd0\" stroke-width=\"2\" stroke-linecap=\"round\">\n";
  for (const WallSegment& s : e.segments) put_line(out, f, s.from, s.to);
  out += "</g>\n";
  put_dots(out, f, e.map_samples, false, "#ff8c00", 2.0);
  put_dots(out, f, e.wall_samples, true, "#00a000", 1.2);
  put_dots(out, f, e.wall_samples, false, "#e00000", 1.6);
  out += "</svg>\n";
  return out;
}

}  // namespace yawscan::eval
