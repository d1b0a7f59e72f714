// The simulated LMS 291 (see header).
#include "yawscan/sim/lms_device.hpp"

#include <algorithm>
#include <cmath>

namespace yawscan::sim {

using namespace drivers::lms;

namespace {

constexpr std::uint8_t kStatusOk = 0x10;  // LMS xx6, no error
constexpr std::size_t kKeptScans = 64;

std::uint8_t mode_byte(OperatingMode m) { return static_cast<std::uint8_t>(m); }

}  // namespace

LmsDevice::LmsDevice(LmsDeviceConfig config, const LmsScene& scene)
    : config_(std::move(config)),
      scene_(scene),
      baud_(config_.power_on_baud),
      variant_(config_.variant),
      units_(config_.units) {
  // A plausible factory configuration: blanking 0, thresholds, mode and units from config.
  config_block_.bytes[2] = 0x46;
  config_block_.set_measuring_mode(config_.measuring_mode);
  config_block_.set_units(units_);
  config_block_.bytes[9] = 2;
  config_block_.bytes[10] = 2;
  config_block_.bytes[32] = 2;
}

void LmsDevice::set_faults(const LmsFaults& faults) {
  faults_ = faults;
  rng_.seed(faults.seed);
}

void LmsDevice::power_on(std::vector<Output>& out) {
  framer_.reset();
  restart(out);
}

void LmsDevice::restart(std::vector<Output>& out) {
  baud_ = config_.power_on_baud;
  mode_ = OperatingMode::kOnRequest;
  installation_ = false;
  variant_ = config_.variant;
  if (config_.power_on_text) {
    const std::string text = config_.type_text + " " + config_.software_version;
    reply(out, kPowerOn, Bytes(text.begin(), text.end()));
  }
}

void LmsDevice::reply(std::vector<Output>& out, std::uint8_t code,
                      std::span<const std::uint8_t> data, std::optional<Baud> switch_after) {
  out.push_back(Output{encode_reply(code, data, kStatusOk), switch_after});
}

void LmsDevice::receive(std::span<const std::uint8_t> bytes, double now_s,
                        std::vector<Output>& out) {
  for (const std::uint8_t b : bytes) {
    const std::uint64_t bad_before = framer_.counters().checksum_errors;
    framer_.push(b, [&](Framer::Event e, const Frame& f) {
      if (e == Framer::Event::kTelegram) handle(f, now_s, out);
    });
    // A complete telegram whose checksum failed is answered with a NAK, in stream order.
    for (auto n = framer_.counters().checksum_errors - bad_before; n > 0; --n) {
      out.push_back(Output{{kNak}, std::nullopt});
    }
  }
}

StatusBlock LmsDevice::status_block() const {
  StatusBlock s;
  s.software_version = config_.software_version;
  s.operating_mode = installation_ ? mode_byte(OperatingMode::kInstallation) : mode_byte(mode_);
  s.device_status = 0;
  s.measuring_mode = config_block_.measuring_mode();
  s.variant = variant_;
  s.baud_code = status_code_for(baud_);
  s.baud = baud_;
  s.address = 0;
  s.units = units_;
  s.boot_prom_version = config_.boot_prom_version;
  return s;
}

int LmsDevice::revolutions_per_scan() const {
  return variant_.resolution_cdeg == 100 ? 1 : variant_.resolution_cdeg == 50 ? 2 : 4;
}

void LmsDevice::start_streaming(double now_s) {
  const double period = 1.0 / config_.mirror_hz;
  const double span =
      period * (mode_ == OperatingMode::kContinuousPartial ? 1 : revolutions_per_scan());
  next_scan_s_ = (std::floor(now_s / span) + 1.0) * span;
}

void LmsDevice::handle(const Frame& f, double now_s, std::vector<Output>& out) {
  const auto data = f.body;  // host telegrams have no status byte
  out.push_back(Output{{kAck}, std::nullopt});
  switch (f.command) {
    case kReset:
      reply(out, kResetConfirm, {}, config_.power_on_baud);  // at the old speed, then restart
      restart(out);  // the unit restarts and announces itself at its power-on baud
      return;
    case kOperatingMode: {
      if (data.empty()) break;
      const std::uint8_t code = data[0];
      const std::uint8_t ok[] = {0x00};
      const std::uint8_t refused[] = {0x01};
      switch (code) {
        case 0x00: {
          const std::string given(data.begin() + 1, data.end());
          const bool good = given == config_.password;
          if (good) installation_ = true;
          reply(out, kModeReply,
                good ? std::span<const std::uint8_t>(ok) : std::span<const std::uint8_t>(refused));
          return;
        }
        case 0x10:
        case 0x25:
          installation_ = false;
          mode_ = OperatingMode::kOnRequest;
          reply(out, kModeReply, ok);
          return;
        case 0x24:
        case 0x2A:
          installation_ = false;
          mode_ = static_cast<OperatingMode>(code);
          revolution_ = 0;
          reply(out, kModeReply, ok);
          start_streaming(now_s);
          return;
        case 0x40:
        case 0x41:
        case 0x42:
        case 0x48: {
          const Baud b = code == 0x40   ? Baud::k38400
                         : code == 0x41 ? Baud::k19200
                         : code == 0x42 ? Baud::k9600
                                        : Baud::k500000;
          reply(out, kModeReply, ok, b);  // answered at the old speed, then switched
          baud_ = b;
          return;
        }
        default:
          break;
      }
      break;
    }
    case kScanRequest:
      if (mode_ != OperatingMode::kOnRequest || data.size() != 1 || data[0] != 0x01) break;
      out.push_back(Output{build_scan(now_s, false, 0), std::nullopt});
      return;
    case kStatus: {
      const auto block = encode_status_block(status_block());
      reply(out, kStatusReply, block);
      return;
    }
    case kErrors:
      reply(out, kErrorsReply, {});
      return;
    case kType:
      reply(out, kTypeReply, Bytes(config_.type_text.begin(), config_.type_text.end()));
      return;
    case kVariant: {
      if (mode_ != OperatingMode::kOnRequest || data.size() != 4) break;
      const Variant want{static_cast<std::uint16_t>(data[0] | (data[1] << 8)),
                         static_cast<std::uint16_t>(data[2] | (data[3] << 8))};
      const bool accepted = want.valid();
      if (accepted) variant_ = want;
      const std::uint8_t r[] = {static_cast<std::uint8_t>(accepted ? 1 : 0),
                                static_cast<std::uint8_t>(variant_.angle_deg & 0xFF),
                                static_cast<std::uint8_t>(variant_.angle_deg >> 8),
                                static_cast<std::uint8_t>(variant_.resolution_cdeg & 0xFF),
                                static_cast<std::uint8_t>(variant_.resolution_cdeg >> 8)};
      reply(out, kVariantReply, r);
      return;
    }
    case kReadConfig:
      reply(out, kConfigReply, config_block_.bytes);
      return;
    case kWriteConfig: {
      if (!installation_) break;
      // A block that is not 34 bytes (some drivers send 32) is answered "not accepted".
      ConfigBlock wanted;
      const bool whole = data.size() == wanted.bytes.size();
      if (whole) std::copy(data.begin(), data.end(), wanted.bytes.begin());
      const bool accepted =
          whole && known_measuring_mode(wanted.measuring_mode()) && wanted.units() <= 1;
      if (accepted) {
        config_block_ = wanted;
        units_ = static_cast<Units>(wanted.units());
      }
      Bytes r{static_cast<std::uint8_t>(accepted ? 1 : 0)};
      r.insert(r.end(), config_block_.bytes.begin(), config_block_.bytes.end());
      reply(out, kWriteConfigReply, r);
      return;
    }
    default:
      break;
  }
  const std::uint8_t nak_data[] = {0x00};
  reply(out, kNotAcknowledged, nak_data);  // well-formed, but not now / not known
}

std::optional<double> LmsDevice::next_scan_time() const {
  if (mode_ != OperatingMode::kContinuous && mode_ != OperatingMode::kContinuousPartial)
    return std::nullopt;
  return next_scan_s_;
}

std::optional<Bytes> LmsDevice::scan_due(double now_s, double line_free_s) {
  const auto due = next_scan_time();
  if (!due || now_s < *due) return std::nullopt;
  const double period = 1.0 / config_.mirror_hz;
  const bool partial = mode_ == OperatingMode::kContinuousPartial;
  const double span = period * (partial ? 1 : revolutions_per_scan());
  // The newest scan that has completed by now; the ones before it were missed.
  const double completed = *due + std::floor((now_s - *due) / span) * span;
  const auto missed = static_cast<std::uint64_t>(std::llround((completed - *due) / span));
  scans_dropped_ += missed;
  next_scan_s_ = completed + span;
  if (!epoch_s_) epoch_s_ = completed;
  if (faults_.stall_every_s > 0 && std::fmod(completed - *epoch_s_, faults_.stall_every_s) >=
                                       faults_.stall_every_s - faults_.stall_for_s) {
    ++scans_stalled_;  // a stall fault: the unit keeps answering commands but sends no scans
    return std::nullopt;
  }
  if (line_free_s > completed + 1e-9) {  // the line was busy when it completed: dropped
    ++scans_dropped_;
    return std::nullopt;
  }
  std::uint8_t index = 0;
  if (partial) {
    const int k = revolutions_per_scan();
    const std::uint32_t r = revolution_++ % static_cast<std::uint32_t>(k);
    index = static_cast<std::uint8_t>(k == 1 ? 0 : k == 2 ? 2 * r : r);  // offset r x (1/k) deg
  }
  return build_scan(completed - span, partial, index);
}

Bytes LmsDevice::build_scan(double start_s, bool partial, std::uint8_t partial_index) {
  const double period = 1.0 / config_.mirror_hz;
  const double step = variant_.resolution_cdeg / 100.0;
  const int k = revolutions_per_scan();
  ScanRecord rec;
  rec.time_s = start_s;
  rec.variant = variant_;
  rec.units = units_;
  rec.partial = partial;
  rec.partial_index = partial_index;
  std::vector<double> angles;
  if (partial) {
    // One revolution's raster: 1 deg steps from the partial offset.
    const double offset = partial_index * 0.25;
    for (double a = offset; a <= variant_.angle_deg + 1e-9; a += 1.0)
      angles.push_back(variant_.start_deg() + a);
  } else {
    for (std::size_t i = 0; i < variant_.values(); ++i)
      angles.push_back(variant_.start_deg() + static_cast<double>(i) * step);
  }
  const MeasuringMode mode = static_cast<MeasuringMode>(config_block_.measuring_mode());
  const double unit = unit_metres(units_);
  const double encodable = static_cast<double>((1u << distance_bits(mode)) - 10u) * unit;
  Bytes data(2 + 2 * angles.size());
  const std::uint16_t count =
      encode_count({static_cast<std::uint16_t>(angles.size()), partial, partial_index, units_});
  data[0] = static_cast<std::uint8_t>(count & 0xFF);
  data[1] = static_cast<std::uint8_t>(count >> 8);
  for (std::size_t i = 0; i < angles.size(); ++i) {
    // The beam's own time: the revolution that measured it, and its place in the sweep.
    const double local = angles[i] - variant_.start_deg();
    const int rev = partial ? 0 : static_cast<int>(std::lround(std::fmod(local, 1.0) * k)) % k;
    const double t = start_s + rev * period + (angles[i] / 360.0) * period;
    const auto echo = scene_.echo(t, angles[i], config_.max_range_m);
    const double range_m = echo ? echo->range_m : 0.0;
    Value v;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double roll =
        (faults_.dazzle_fraction > 0 || faults_.no_return_fraction > 0) ? u(rng_) : 1.0;
    if (roll < faults_.dazzle_fraction) {
      v.invalid = Invalid::kDazzled;
    } else if (roll < faults_.dazzle_fraction + faults_.no_return_fraction || !echo) {
      v.invalid = Invalid::kNoReturn;
    } else if (range_m > encodable) {
      v.invalid = Invalid::kBeyondMax;
    } else {
      v.distance = static_cast<std::uint16_t>(std::lround(range_m / unit));
      // Reflectivity levels where the mode has them (8, 4 or 2); encode_value keeps the bits.
      const int levels = mode == MeasuringMode::k8mReflectivity8    ? 8
                         : mode == MeasuringMode::k16mReflectivity4 ? 4
                                                                    : 2;
      v.reflectivity = static_cast<std::uint8_t>(
          std::clamp(static_cast<int>(echo->intensity * levels), 0, levels - 1));
    }
    const std::uint16_t word = encode_value(v, mode);
    data[2 + 2 * i] = static_cast<std::uint8_t>(word & 0xFF);
    data[3 + 2 * i] = static_cast<std::uint8_t>(word >> 8);
    rec.ranges_m.push_back(v.valid() ? std::optional<double>(v.distance * unit) : std::nullopt);
    rec.raw.push_back(word);
  }
  scans_.push_back(std::move(rec));
  if (scans_.size() > kKeptScans) scans_.pop_front();
  ++scans_sent_;
  return encode_reply(kScanData, data, kStatusOk);
}

}  // namespace yawscan::sim
