// What the simulated LMS 291 sees: a scene answers the range (metres) for each beam of a scan.
// Pluggable: a fixed room now, the world simulator later. Pure; time comes in as an argument.
#pragma once

#include <cstdint>
#include <optional>

namespace yawscan::sim {

// One beam's echo: its range and how bright it came back (0..1).
struct LmsEcho {
  double range_m = 0.0;
  double intensity = 0.5;
};

class LmsScene {
 public:
  virtual ~LmsScene() = default;
  // Range in metres along the beam at `angle_deg` (0..180, 90 straight ahead) of the scan taken
  // at `time_s`; nullopt when nothing returns within `max_range_m`.
  virtual std::optional<double> range(double time_s, double angle_deg,
                                      double max_range_m) const = 0;
  // The echo with its intensity (sent in the measuring modes that carry reflectivity bits).
  // Scenes without a reflectivity model answer range() at a mid intensity.
  virtual std::optional<LmsEcho> echo(double time_s, double angle_deg, double max_range_m) const {
    const auto r = range(time_s, angle_deg, max_range_m);
    return r ? std::optional<LmsEcho>(LmsEcho{*r, 0.5}) : std::nullopt;
  }
};

// A rectangular room around the scanner: walls at `left_m`, `right_m` (sideways, angle 0 is to
// the right) and `front_m`, open behind; a pillar of `pillar_radius_m` at `pillar_x_m`,
// `pillar_y_m` (x right, y ahead). Deterministic, no noise.
class FixedRoom : public LmsScene {
 public:
  double right_m = 3.0;
  double left_m = 2.5;
  double front_m = 6.0;
  double pillar_x_m = 0.8;
  double pillar_y_m = 2.0;
  double pillar_radius_m = 0.25;

  std::optional<double> range(double time_s, double angle_deg, double max_range_m) const override;
};

}  // namespace yawscan::sim
