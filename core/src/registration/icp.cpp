#include "yawscan/core/registration/icp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <nanoflann.hpp>

namespace yawscan::core::registration {
namespace {

// Over the model's packed points by their buffer (which a move of the Icp keeps), not by the
// vector object (which a move relocates).
struct PackedAdaptor {
  const Eigen::Vector3f* points;
  std::size_t count;
  std::size_t kdtree_get_point_count() const { return count; }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PackedAdaptor>,
                                        PackedAdaptor, 3, std::uint32_t>;

// Inverse of a symmetric positive definite 3x3 matrix, upper triangle (xx xy xz yy yz zz).
void invert_upper(const Eigen::Matrix3d& s, float out[6]) {
  const Eigen::Matrix3d inv = s.inverse();
  out[0] = float(inv(0, 0));
  out[1] = float(inv(0, 1));
  out[2] = float(inv(0, 2));
  out[3] = float(inv(1, 1));
  out[4] = float(inv(1, 2));
  out[5] = float(inv(2, 2));
}

float mahalanobis_sq(const float info[6], const Eigen::Vector3f& e) {
  return info[0] * e.x() * e.x() + info[3] * e.y() * e.y() + info[5] * e.z() * e.z() +
         2.0f * (info[1] * e.x() * e.y() + info[2] * e.x() * e.z() + info[4] * e.y() * e.z());
}

}  // namespace

struct Icp::Tree {
  PackedAdaptor adaptor;
  KdTree index;
  explicit Tree(const std::vector<Eigen::Vector3f>& points)
      : adaptor{points.data(), points.size()},
        index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {
    index.buildIndex();
  }
};

void CorrespondenceSums::add(const Eigen::Vector3d& d, const Eigen::Vector3d& m) {
  ++n;
  sum_d += d;
  sum_m += m;
  sum_dm.noalias() += d * m.transpose();
  sum_sq += (m - d).squaredNorm();
}

Eigen::Isometry3d solve_rigid(const CorrespondenceSums& s) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (s.n < 3) return t;
  const double n = double(s.n);
  const Eigen::Vector3d mean_d = s.sum_d / n, mean_m = s.sum_m / n;
  const Eigen::Matrix3d h = s.sum_dm - n * mean_d * mean_m.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  t.linear() = svd.matrixV() * fix * svd.matrixU().transpose();
  t.translation() = mean_m - t.linear() * mean_d;
  return t;
}

void PlaneSums::add_plane(const Eigen::Vector3d& d, const Eigen::Vector3d& m,
                          const Eigen::Vector3d& n) {
  Vector6 j;
  j << (d - centre).cross(n), n;
  a.noalias() += j * j.transpose();
  b.noalias() += j * n.dot(d - m);
}

void PlaneSums::add_point(const Eigen::Vector3d& d, const Eigen::Vector3d& m) {
  // Three rows: r = (d - m) + w x q + t = (d - m) - [q]x w + t, q = d - c.
  const Eigen::Vector3d q = d - centre;
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>() << 0.0, q.z(), -q.y(), -q.z(), 0.0, q.x(), q.y(), -q.x(), 0.0;
  j.rightCols<3>().setIdentity();
  a.noalias() += j.transpose() * j;
  b.noalias() += j.transpose() * (d - m);
}

Eigen::Isometry3d solve_plane(const PlaneSums& s) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Directions without constraint: their eigenvalues (near) zero, the step's part in them zero.
  const Eigen::SelfAdjointEigenSolver<PlaneSums::Matrix6> eig(s.a);
  if (eig.info() != Eigen::Success) return t;
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(largest > 0.0)) return t;
  PlaneSums::Vector6 x = PlaneSums::Vector6::Zero();
  for (int k = 0; k < 6; ++k) {
    const double lambda = eig.eigenvalues()(k);
    if (lambda > 1e-9 * largest)
      x -= eig.eigenvectors().col(k) * (eig.eigenvectors().col(k).dot(s.b) / lambda);
  }
  const Eigen::Vector3d w = x.head<3>();
  if (w.norm() > 0.0) t.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  // d' = R (d - c) + c + t
  t.translation() = s.centre + x.tail<3>() - t.linear() * s.centre;
  return t;
}

Icp::Icp(const IcpConfig& config) : config_(config) {}
Icp::~Icp() = default;
Icp::Icp(Icp&&) noexcept = default;
Icp& Icp::operator=(Icp&&) noexcept = default;

std::size_t Icp::model_size() const { return model_.size(); }

void Icp::set_model(const PointsView& model, std::span<const std::uint32_t> selection,
                    std::span<const Eigen::Vector3f> views) {
  tree_.reset();
  model_facing_.clear();
  model_.clear();
  model_intensity_.clear();
  model_source_.clear();
  const std::size_t n = selection.empty() ? model.size : selection.size();
  model_.reserve(n);
  if (model.has_intensity()) model_intensity_.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = selection.empty() ? k : selection[k];
    const Eigen::Vector3f p = model.at(i);
    if (!p.allFinite()) continue;
    model_.push_back(p);
    model_source_.push_back(std::uint32_t(i));
    if (model.has_intensity()) model_intensity_.push_back(model.intensity[i]);
  }
  model_normal_.clear();
  if (model_.empty()) return;
  tree_ = std::make_unique<Tree>(model_);
  if (!config_.project_to_surface || config_.mode == IcpMode::kPlain) return;
  model_normal_.assign(model_.size(), Eigen::Vector3f::Zero());
  if (!model.organised() || !grid_normals(model)) tree_normals();
  if (!config_.same_side || views.size() != model.size) return;
  // Each normal turned to the scanner that saw the point; unoriented where it stood nearly in the
  // surface's plane.
  model_facing_.assign(model_.size(), 0);
  model_cos_.assign(model_.size(), 1.0f);
  model_view_.resize(model_.size());
  for (std::size_t k = 0; k < model_.size(); ++k) {
    Eigen::Vector3f& nrm = model_normal_[k];
    const Eigen::Vector3f to_scanner = views[model_source_[k]] - model_[k];
    model_view_[k] = to_scanner;
    const float c = nrm.dot(to_scanner), len = to_scanner.norm();
    if (nrm.isZero() || !(std::abs(c) > float(config_.same_side_cos) * len)) continue;
    if (c < 0.0f) nrm = -nrm;
    model_facing_[k] = 1;
    model_cos_[k] = std::abs(c) / len;
  }
}

// The PCA normal of `pts` (n >= 3), or zero where the plane is not determined: thin across
// compared with its narrower extent along the surface (a scan line's collinear samples, or two
// lines at grazing incidence, tilt the normal by the noise over that extent) — or, with
// `noisy` (a scan's window, only centimetres wide near the scanner), as thin as the range noise
// and still clearly wider than thick.
Eigen::Vector3f Icp::plane_normal(const Eigen::Vector3f* pts, std::size_t n, bool noisy) const {
  if (n < 3) return Eigen::Vector3f::Zero();
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (std::size_t q = 0; q < n; ++q) mean += pts[q];
  mean /= float(n);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (std::size_t q = 0; q < n; ++q) {
    const Eigen::Vector3f d = pts[q] - mean;
    cov.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3f lambda = eig.eigenvalues();  // ascending
  const float noise_sq = float(config_.plane_noise_m * config_.plane_noise_m);
  const bool thin = lambda[0] <= float(config_.max_thickness_ratio) * lambda[1] ||
                    (noisy && lambda[0] <= noise_sq * float(n) &&
                     lambda[0] <= float(config_.noisy_thickness_ratio) * lambda[1]);
  if (!(lambda.sum() > 0.0f) || !thin) return Eigen::Vector3f::Zero();
  return eig.eigenvectors().col(0).normalized();
}

// Unorganised models: the normal_neighbours nearest points in the KD-tree.
void Icp::tree_normals() {
  const std::size_t k = std::size_t(std::clamp(config_.normal_neighbours, 3, 64));
  std::vector<std::uint32_t> idx(k);
  std::vector<float> dist(k);
  std::vector<Eigen::Vector3f> pts(k);
  for (std::size_t i = 0; i < model_.size(); ++i) {
    const std::size_t found = tree_->index.knnSearch(model_[i].data(), k, idx.data(), dist.data());
    for (std::size_t q = 0; q < found; ++q) pts[q] = model_[idx[q]];
    model_normal_[i] = plane_normal(pts.data(), found, false);
  }
}

// Organised models: the 5 x 5 window of lines and beams around each point, those within three
// times the distance of the nearest of its 8 direct neighbours (not across a depth edge).
bool Icp::grid_normals(const PointsView& model) {
  std::uint64_t max_line = 0, max_beam = 0;
  for (std::size_t k = 0; k < model_source_.size(); ++k) {
    max_line = std::max<std::uint64_t>(max_line, model.line[model_source_[k]]);
    max_beam = std::max<std::uint64_t>(max_beam, model.beam[model_source_[k]]);
  }
  // Line numbers from a file can be anything: a grid far larger than the cloud is no scan.
  if ((max_line + 1) * (max_beam + 1) > 4 * std::uint64_t(model_.size()) + (1u << 20)) return false;
  const std::uint32_t lines = std::uint32_t(max_line + 1), beams = std::uint32_t(max_beam + 1);
  std::vector<std::int32_t> grid(std::size_t(lines) * beams, -1);
  for (std::size_t k = 0; k < model_source_.size(); ++k) {
    const std::size_t i = model_source_[k];
    grid[std::size_t(model.line[i]) * beams + model.beam[i]] = std::int32_t(k);
  }
  constexpr int kHalf = 2;
  Eigen::Vector3f pts[(2 * kHalf + 1) * (2 * kHalf + 1)];
  for (std::size_t k = 0; k < model_.size(); ++k) {
    const std::size_t i = model_source_[k];
    const int l0 = int(model.line[i]), b0 = int(model.beam[i]);
    float nearest_sq = std::numeric_limits<float>::infinity();
    for (int dl = -1; dl <= 1; ++dl)
      for (int db = -1; db <= 1; ++db) {
        const int l = l0 + dl, b = b0 + db;
        if ((dl == 0 && db == 0) || l < 0 || b < 0 || l >= int(lines) || b >= int(beams)) continue;
        const std::int32_t j = grid[std::size_t(l) * beams + std::size_t(b)];
        if (j >= 0)
          nearest_sq = std::min(nearest_sq, (model_[std::size_t(j)] - model_[k]).squaredNorm());
      }
    if (!std::isfinite(nearest_sq)) continue;
    const float limit_sq = 9.0f * nearest_sq;
    std::size_t n = 0;
    for (int dl = -kHalf; dl <= kHalf; ++dl)
      for (int db = -kHalf; db <= kHalf; ++db) {
        const int l = l0 + dl, b = b0 + db;
        if (l < 0 || b < 0 || l >= int(lines) || b >= int(beams)) continue;
        const std::int32_t j = grid[std::size_t(l) * beams + std::size_t(b)];
        if (j >= 0 && (model_[std::size_t(j)] - model_[k]).squaredNorm() <= limit_sq)
          pts[n++] = model_[std::size_t(j)];
      }
    if (n >= 5) model_normal_[k] = plane_normal(pts, n, true);
  }
  return true;
}

IcpResult Icp::align(const PointsView& reading, std::span<const std::uint32_t> selection,
                     const Eigen::Isometry3d& guess, const OdometryBounds& bounds,
                     const Eigen::Vector3d& pivot, std::span<const Eigen::Vector3f> views) {
  IcpResult result;
  result.transform = guess;
  if (!tree_) return result;
  const bool modified = config_.mode == IcpMode::kModified;
  const bool gate_side = modified && !model_facing_.empty() && views.size() == reading.size;
  const float side_cos = float(config_.same_side_cos);
  const bool gate_intensity = modified && config_.intensity_epsilon >= 0.0 &&
                              reading.has_intensity() && !model_intensity_.empty();
  const bool by_plane = config_.update == IcpUpdate::kPlane;
  const std::size_t n = selection.empty() ? reading.size : selection.size();
  auto index_of = [&](std::size_t k) { return selection.empty() ? k : std::size_t(selection[k]); };

  // The odometry's prediction of every reading point and what its bounds allow (modified only).
  priors_.resize(n);
  const Eigen::Isometry3f guess_f = guess.cast<float>();
  const Eigen::Vector3d pivot_model = guess * pivot;
  const double noise_sq = config_.noise_m * config_.noise_m;
  const double h = bounds.horizontal_m, v = bounds.vertical_m;
  for (std::size_t k = 0; k < n; ++k) {
    Prior& p = priors_[k];
    p.predicted = guess_f * reading.at(index_of(k));
    if (!modified) continue;
    const Eigen::Vector3d r = p.predicted.cast<double>() - pivot_model;
    // Generators of the displacements the bounds allow: x, y, z shifts and small turns about
    // the vertical (heading) and the two horizontal axes (tilt) through the robot.
    const Eigen::Vector3d g_yaw = bounds.yaw_rad * Eigen::Vector3d::UnitZ().cross(r);
    const Eigen::Vector3d g_roll = bounds.tilt_rad * Eigen::Vector3d::UnitX().cross(r);
    const Eigen::Vector3d g_pitch = bounds.tilt_rad * Eigen::Vector3d::UnitY().cross(r);
    Eigen::Matrix3d cov =
        (g_yaw * g_yaw.transpose() + g_roll * g_roll.transpose() + g_pitch * g_pitch.transpose()) /
        9.0;
    cov(0, 0) += h * h / 9.0 + noise_sq;
    cov(1, 1) += h * h / 9.0 + noise_sq;
    cov(2, 2) += v * v / 9.0 + noise_sq;
    invert_upper(cov, p.info);
    p.region_m = float(std::sqrt(2.0 * h * h + v * v) + g_yaw.norm() +
                       std::sqrt(g_roll.squaredNorm() + g_pitch.squaredNorm()) + config_.noise_m);
  }

  using Vector6 = Eigen::Matrix<double, 6, 1>;
  Vector6 last_step = Vector6::Zero();
  bool has_last_step = false;
  Eigen::Isometry3d t = guess;
  double gate_m = std::numeric_limits<double>::infinity();  // the adaptive size gate ...
  double floor_m = std::max(config_.min_gate_m, config_.start_gate_m);  // ... and its floor
  const float max_sq_plain = float(config_.max_distance_m * config_.max_distance_m);
  for (int it = 0; it < config_.max_iterations; ++it) {
    result.iterations = it + 1;
    result.rejected_intensity = result.rejected_region = result.rejected_direction =
        result.rejected_size = result.rejected_side = 0;
    const Eigen::Isometry3f tf = t.cast<float>();
    const float gate_sq = float(gate_m * gate_m);
    CorrespondenceSums sums;
    PlaneSums plane;
    plane.centre = t * pivot;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = index_of(k);
      const Eigen::Vector3f d = tf * reading.at(i);
      if (!d.allFinite()) continue;
      std::uint32_t j = 0;
      float dist_sq = 0.0f;
      nanoflann::KNNResultSet<float, std::uint32_t, std::uint32_t> found(1);
      found.init(&j, &dist_sq);
      tree_->index.findNeighbors(found, d.data(), nanoflann::SearchParams(32, 0.0f, false));
      const Eigen::Vector3f& m = model_[j];
      if (!modified) {
        if (dist_sq > max_sq_plain) {
          ++result.rejected_size;
          continue;
        }
      } else {
        const Prior& p = priors_[k];
        // The reading's scanner seen from the model's oriented surface (the intensity and
        // same-side gates).
        const bool facing = gate_side && model_facing_[j];
        const Eigen::Vector3f to_scanner =
            facing ? Eigen::Vector3f(tf * views[i] - m) : Eigen::Vector3f::Zero();
        if (gate_intensity) {
          float model_i = model_intensity_[j], reading_i = reading.intensity[i];
          if (facing) {
            // Both echoes as reflectivities: each divided by the cosine of its own incidence on
            // the model's surface (a surface seen from two directions echoes differently).
            const float c = model_normal_[j].dot(to_scanner) / to_scanner.norm();
            constexpr float kMinCos = 0.2f;  // beyond 78 deg the echo says little
            if (c > 0.0f) {                  // behind the surface: the same-side gate's to refuse
              model_i /= std::max(model_cos_[j], kMinCos);
              reading_i /= std::max(c, kMinCos);
            }
          }
          if (std::abs(model_i - reading_i) > float(config_.intensity_epsilon)) {
            ++result.rejected_intensity;
            continue;
          }
        }
        const Eigen::Vector3f e0 = m - p.predicted;  // the error vector against the odometry
        const float e0_sq = e0.squaredNorm();
        if (e0_sq > p.region_m * p.region_m) {
          ++result.rejected_region;
          continue;
        }
        if (dist_sq > gate_sq || dist_sq > p.region_m * p.region_m) {
          ++result.rejected_size;
          continue;
        }
        if (mahalanobis_sq(p.info, e0) > float(config_.direction_gate)) {
          ++result.rejected_direction;
          continue;
        }
        if (gate_side && config_.unknown_side_unpaired && !facing &&
            model_view_[j].dot(tf * views[i] - m) < 0.0f) {
          ++result.rejected_side;  // seen from the other side: no face of the same surface
          continue;
        }
        if (facing && model_normal_[j].dot(to_scanner) < -side_cos * to_scanner.norm()) {
          ++result.rejected_side;
          continue;
        }
      }
      if (!model_normal_.empty() && !model_normal_[j].isZero()) {
        const Eigen::Vector3f& nrm = model_normal_[j];
        sums.add(d.cast<double>(), (d - (d - m).dot(nrm) * nrm).cast<double>());
        if (by_plane) plane.add_plane(d.cast<double>(), m.cast<double>(), nrm.cast<double>());
      } else {
        sums.add(d.cast<double>(), m.cast<double>());
        if (by_plane) plane.add_point(d.cast<double>(), m.cast<double>());
      }
    }
    result.correspondences = sums.n;
    if (sums.n < std::max<std::size_t>(3, config_.min_correspondences)) {
      result.converged = false;
      break;
    }
    result.rmse_m = std::sqrt(sums.sum_sq / double(sums.n));
    const Eigen::Isometry3d step = by_plane ? solve_plane(plane) : solve_rigid(sums);
    t = step * t;
    // Converged on the update itself, before any extrapolation of it: at the gate's last floor
    // done, else on to the next (halved) floor.
    if (step.translation().norm() < config_.translation_epsilon_m &&
        Eigen::AngleAxisd(step.linear()).angle() < config_.rotation_epsilon_rad) {
      if (!modified || floor_m <= config_.min_gate_m) {
        result.converged = true;
        break;
      }
      floor_m = std::max(config_.min_gate_m, 0.5 * floor_m);
      gate_m = std::max(floor_m, config_.adaptive_sigmas * result.rmse_m);
      has_last_step = false;
      continue;
    }
    // The step as a 6-vector (translation; rotation vector) for the acceleration.
    Vector6 s;
    const Eigen::AngleAxisd aa(step.linear());
    s << step.translation(), aa.angle() * aa.axis();
    if (config_.accelerate && has_last_step) {
      const double cos_angle = s.dot(last_step) / (s.norm() * last_step.norm() + 1e-300);
      const double ratio = s.norm() / (last_step.norm() + 1e-300);
      if (cos_angle > std::cos(config_.accelerate_angle_rad) && ratio < 1.0) {
        const double k = std::min(ratio / (1.0 - ratio), config_.accelerate_max);
        Eigen::Isometry3d extra = Eigen::Isometry3d::Identity();
        const Eigen::Vector3d rv = k * s.tail<3>();
        if (rv.norm() > 0.0)
          extra.linear() = Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
        extra.translation() = k * s.head<3>();
        t = extra * t;
        ++result.accelerations;
        has_last_step = false;  // two fresh steps before the next extrapolation
      } else {
        last_step = s;
      }
    } else {
      last_step = s;
      has_last_step = true;
    }
    if (modified) gate_m = std::max(floor_m, config_.adaptive_sigmas * result.rmse_m);
  }
  result.used = n;
  result.transform = t;
  return result;
}

}  // namespace yawscan::core::registration
