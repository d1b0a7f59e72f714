// yawscanctl lms probe|dump: talk to an LMS 291 (real or simulated) directly over its port.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <ctime>
#include <optional>
#include <string>

#include "commands.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/lms/lms_host.hpp"
#include "yawscan/drivers/lms/lms_timestamps.hpp"

namespace yawscan::tools {

namespace lms = drivers::lms;

namespace {

std::optional<lms::Baud> parse_baud(std::uint32_t b) {
  for (lms::Baud x : {lms::Baud::k9600, lms::Baud::k19200, lms::Baud::k38400, lms::Baud::k500000}) {
    if (static_cast<std::uint32_t>(x) == b) return x;
  }
  return std::nullopt;
}

std::optional<lms::Variant> parse_variant(const std::string& s) {
  if (s == "180x1") return lms::Variant{180, 100};
  if (s == "180x0.5") return lms::Variant{180, 50};
  if (s == "100x1") return lms::Variant{100, 100};
  if (s == "100x0.5") return lms::Variant{100, 50};
  if (s == "100x0.25") return lms::Variant{100, 25};
  return std::nullopt;
}

const char* units_name(std::optional<lms::Units> u) {
  if (!u) return "invalid";
  switch (*u) {
    case lms::Units::kCm:
      return "cm";
    case lms::Units::kMm:
      return "mm";
    case lms::Units::kDecimetre:
      return "10cm";
  }
  return "?";
}

int fail(const std::string& what, const core::Error& e) {
  std::fprintf(stderr, "yawscanctl lms %s: %s\n", what.c_str(), e.message.c_str());
  return kFailure;
}

// Opens the port and finds the unit at any baud, starting with `baud`.
core::Expected<lms::LmsHost> connect(const std::string& device, std::uint32_t baud) {
  auto port = drivers::SerialPort::open(device, baud);
  if (!port) return tl::unexpected(port.error());
  lms::LmsHost host(std::move(*port));
  const lms::Baud order[] = {lms::Baud::k9600, lms::Baud::k38400, lms::Baud::k19200,
                             lms::Baud::k500000};
  if (auto found = host.find_unit(order); !found) return tl::unexpected(found.error());
  return host;
}

struct LmsOptions {
  std::string device;
  std::uint32_t baud = 9600;
  std::string variant;
  int count = 10;
  bool json = false;
};

int probe(const LmsOptions& o) {
  auto host = connect(o.device, o.baud);
  if (!host) return fail("probe", host.error());
  auto info = host->read_info();
  if (!info) return fail("probe", info.error());
  const auto& s = info->status;
  if (o.json) {
    nlohmann::json j = {{"device", o.device},
                        {"baud", static_cast<std::uint32_t>(info->baud)},
                        {"type", info->type},
                        {"firmware", s.software_version},
                        {"boot_prom", s.boot_prom_version},
                        {"operating_mode", s.operating_mode},
                        {"variant",
                         {{"angle_deg", s.variant.angle_deg},
                          {"resolution_deg", s.variant.resolution_cdeg / 100.0}}},
                        {"units", units_name(s.units)},
                        {"measuring_mode", info->config.measuring_mode()},
                        {"status", s.status.raw}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("device:          %s\n", o.device.c_str());
    std::printf("type:            %s\n", info->type.c_str());
    std::printf("firmware:        %s (boot PROM %s)\n", s.software_version.c_str(),
                s.boot_prom_version.c_str());
    std::printf("baud:            %u\n", static_cast<std::uint32_t>(info->baud));
    std::printf("variant:         %u deg x %.2f deg\n", s.variant.angle_deg,
                s.variant.resolution_cdeg / 100.0);
    std::printf("units:           %s\n", units_name(s.units));
    std::printf("measuring mode:  %02Xh\n", info->config.measuring_mode());
    std::printf("operating mode:  %02Xh\n", s.operating_mode);
    std::printf("status byte:     %02Xh\n", s.status.raw);
  }
  return kOk;
}

int dump(const LmsOptions& o) {
  auto host = connect(o.device, 9600);
  if (!host) return fail("dump", host.error());
  const auto baud = parse_baud(o.baud);
  if (!baud) {
    std::fprintf(stderr,
                 "yawscanctl lms dump: --baud %u is not one of 9600, 19200, 38400, 500000\n",
                 o.baud);
    return kUsage;
  }
  if (auto ok = host->set_baud(*baud); !ok) return fail("dump", ok.error());
  auto status = host->read_status();
  if (!status) return fail("dump", status.error());
  lms::Variant variant = status->variant;
  if (!o.variant.empty()) {
    auto v = parse_variant(o.variant);
    if (!v) {
      std::fprintf(stderr,
                   "yawscanctl lms dump: --variant %s is not one of 180x1, 180x0.5, 100x1, "
                   "100x0.5, 100x0.25\n",
                   o.variant.c_str());
      return kUsage;
    }
    auto set = host->set_variant(*v);
    if (!set) return fail("dump", set.error());
    variant = *set;
  }
  auto config = host->read_config();
  if (!config) return fail("dump", config.error());
  const auto mode = static_cast<lms::MeasuringMode>(config->measuring_mode());
  if (auto ok = host->start_stream(); !ok) return fail("dump", ok.error());

  lms::LmsTimestamper stamper;
  int dumped = 0;
  core::Expected<bool> r =
      host->read_frames(std::chrono::milliseconds(5000 + 2000 * o.count), [&](const lms::Frame& f) {
        lms::Scan scan;
        if (f.command != lms::kScanData || !lms::decode_scan(f, scan)) return false;
        const lms::ScanTiming t = stamper.stamp(drivers::mono_now(), f.raw.size(),
                                                host->port().baud(), scan.count, variant);
        const double unit_mm = lms::unit_metres(*scan.count.units) * 1000.0;
        nlohmann::json ranges = nlohmann::json::array();
        nlohmann::json flags = nlohmann::json::array();
        for (std::size_t i = 0; i < scan.count.values; ++i) {
          const lms::Value v = lms::decode_value(scan.raw[i], mode);
          if (v.valid()) {
            ranges.push_back(static_cast<std::int64_t>(std::llround(v.distance * unit_mm)));
          } else {
            ranges.push_back(nullptr);
          }
          flags.push_back(v.flags);
        }
        if (o.json) {
          nlohmann::json j = {{"t_ns", core::to_ns(t.beam_time(0))},
                              {"sweep_end_ns", core::to_ns(t.sweep_end)},
                              {"count", scan.count.values},
                              {"resolution_deg", t.step_deg},
                              {"start_deg", t.start_deg},
                              {"partial", scan.count.partial},
                              {"units", units_name(scan.count.units)},
                              {"ranges_mm", ranges},
                              {"flags", flags},
                              {"status", scan.status.raw}};
          std::printf("%s\n", j.dump().c_str());
        } else {
          std::printf(
              "scan %d: %u values from %.2f deg by %.2f deg, %s, status %02Xh, ranges[0..4] mm:",
              dumped + 1, scan.count.values, t.start_deg, t.step_deg, units_name(scan.count.units),
              scan.status.raw);
          for (std::size_t i = 0; i < 5 && i < ranges.size(); ++i)
            std::printf(" %s", ranges[i].dump().c_str());
          std::printf("\n");
        }
        std::fflush(stdout);
        ++dumped;
        if (!o.json) std::fprintf(stderr, "\rdumped %d/%d", dumped, o.count);
        return dumped >= o.count;
      });
  if (!o.json) std::fprintf(stderr, "\n");
  // Leave the unit as found at power-up: values on request, 9600 baud.
  (void)host->stop_stream();
  (void)host->set_baud(lms::Baud::k9600);
  if (!r) return fail("dump", r.error());
  if (!*r) {
    std::fprintf(stderr, "yawscanctl lms dump: only %d of %d scans arrived\n", dumped, o.count);
    return kFailure;
  }
  return kOk;
}

}  // namespace

void add_lms_commands(CLI::App& app, Action& action) {
  static LmsOptions opts;
  CLI::App* lms_cmd =
      app.add_subcommand("lms", "talk to an LMS 291 (real or simulated) on its serial port");
  lms_cmd->require_subcommand(1);

  CLI::App* p = lms_cmd->add_subcommand(
      "probe", "find the unit at any baud and print type, firmware, variant, units, mode");
  p->add_option("--device", opts.device, "serial port (or the simulator's pty)")->required();
  p->add_option("--baud", opts.baud, "baud to try first")->capture_default_str();
  p->add_flag("--json", opts.json, "one JSON object");
  p->callback([&action] { action = [] { return probe(opts); }; });

  CLI::App* d = lms_cmd->add_subcommand(
      "dump", "stream scans and print them (one JSON object per line with --json)");
  d->add_option("--device", opts.device, "serial port (or the simulator's pty)")->required();
  d->add_option("--baud", opts.baud, "baud to stream at: 9600, 19200, 38400, 500000")
      ->capture_default_str();
  d->add_option("--variant", opts.variant,
                "180x1, 180x0.5, 100x1, 100x0.5 or 100x0.25 (default: as the unit is)");
  d->add_option("--count", opts.count, "scans to print")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  d->add_flag(
      "--json", opts.json,
      "t_ns, count, resolution_deg, start_deg, units, ranges_mm (null: invalid), flags, status");
  d->callback([&action] { action = [] { return dump(opts); }; });
}

}  // namespace yawscan::tools
