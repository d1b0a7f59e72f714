// The hello's description (docs/protocols.md "Point stream"): the JSON object a server sends with
// its hello, read into what a client needs to interpret the points: the sensor, the scan
// pattern and the calibrated scanner mount. Read defensively: missing keys keep their defaults.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::drivers::stream {

struct StreamDescription {
  std::string daemon;               // the server's version
  std::string model, variant;       // "LMS291", "180x1"
  double fov_deg = 180.0;           // the fan's opening; it is centred on 90 deg
  double resolution_deg = 1.0;      // between neighbouring beams
  double line_rate_hz = 0.0;        // 0: not given
  std::string pattern = "yawing";   // "yawing" or "yawing_top"
  double drive_step_deg = 0.0;      // drive turn per line; 0: not given
  core::ScannerMount mount;         // as the daemon's scanner_mount() makes it from the config
  double zero_offset_deg = 0.0;     // the drive's encoder zero (informative: theta is calibrated)
  std::vector<std::string> frames;  // what a subscription may ask for
};

// kParse when the text is not a JSON object or a known key has the wrong type.
core::Expected<StreamDescription> parse_description(std::string_view json);

// A beam angle's index in the fan at the sensor's resolution: round((phi - (90 deg - fov / 2)) /
// resolution), clamped to 0..65535.
std::uint16_t beam_index(const StreamDescription& d, double phi_rad);

}  // namespace yawscan::drivers::stream
