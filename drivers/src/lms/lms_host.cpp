// LmsHost (see header).
#include "yawscan/drivers/lms/lms_host.hpp"

#include <algorithm>
#include <thread>

namespace yawscan::drivers::lms {

using core::ErrorCode;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

core::Expected<bool> LmsHost::read_frames(milliseconds timeout,
                                          const std::function<bool(const Frame&)>& on_frame) {
  const auto deadline = Clock::now() + timeout;
  std::uint8_t buf[1024];
  bool done = false;
  while (!done) {
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    if (cancelled()) return core::make_error(ErrorCode::kUnavailable, "cancelled");
    auto n = port_.read_some(buf, std::min(left, milliseconds(100)));
    if (!n) return tl::unexpected(n.error());
    framer_.feed(std::span<const std::uint8_t>(buf, *n), [&](Framer::Event e, const Frame& f) {
      if (!done && e == Framer::Event::kTelegram) done = on_frame(f);
    });
  }
  return true;
}

core::Expected<Bytes> LmsHost::transact(const Bytes& request, std::uint8_t reply_code,
                                        milliseconds timeout) {
  std::string last_problem = "no reply";
  for (int attempt = 0; attempt < timeouts_.tries; ++attempt) {
    framer_.reset();
    if (auto ok = port_.write_all(request, milliseconds(1000)); !ok)
      return tl::unexpected(ok.error());
    Bytes reply;
    bool refused = false;
    bool nak = false;
    const auto deadline = Clock::now() + timeout;
    std::uint8_t buf[1024];
    while (reply.empty() && !refused && !nak) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) break;
      if (cancelled()) return core::make_error(ErrorCode::kUnavailable, "cancelled");
      auto n = port_.read_some(buf, std::min(left, milliseconds(100)));
      if (!n) return tl::unexpected(n.error());
      framer_.feed(std::span<const std::uint8_t>(buf, *n), [&](Framer::Event e, const Frame& f) {
        if (!reply.empty() || refused || nak) return;
        if (e == Framer::Event::kNakByte) nak = true;
        if (e != Framer::Event::kTelegram) return;
        if (f.command == reply_code) reply.assign(f.raw.begin(), f.raw.end());
        if (is_not_acknowledged(f)) refused = true;
        // Anything else (a streamed B0, a late reply to an earlier command) is skipped.
      });
    }
    if (!reply.empty()) return reply;
    if (refused) {
      char msg[64];
      std::snprintf(msg, sizeof msg, "the LMS refused command %02Xh (92h: not allowed now)",
                    request[4]);
      return core::make_error(ErrorCode::kRefused, msg);
    }
    last_problem = nak ? "NAK (checksum error at the LMS)"
                       : "no reply within " + std::to_string(timeout.count()) + " ms";
  }
  char msg[96];
  std::snprintf(msg, sizeof msg, "command %02Xh at %u baud: %s after %d tries", request[4],
                port_.baud(), last_problem.c_str(), timeouts_.tries);
  return core::make_error(ErrorCode::kTimeout, msg);
}

core::Expected<void> LmsHost::switch_port(Baud baud) {
  if (auto ok = port_.set_baud(static_cast<std::uint32_t>(baud)); !ok) return ok;
  std::this_thread::sleep_for(timeouts_.settle);  // the unit needs a moment at its new speed
  port_.discard_input();
  framer_.reset();
  return {};
}

core::Expected<Baud> LmsHost::find_unit(std::span<const Baud> order) {
  auto probe = [&]() -> bool {
    // Short timeout: at the wrong baud nothing comes back.
    const HostTimeouts saved = timeouts_;
    timeouts_.tries = 2;
    auto r =
        transact(request_operating_mode(OperatingMode::kOnRequest), kModeReply, milliseconds(600));
    timeouts_ = saved;
    return r.has_value();
  };
  if (probe()) return static_cast<Baud>(port_.baud());
  for (const Baud b : order) {
    if (cancelled()) return core::make_error(ErrorCode::kUnavailable, "cancelled");
    if (static_cast<std::uint32_t>(b) == port_.baud()) continue;
    if (auto ok = switch_port(b); !ok) continue;  // the adapter cannot do this baud
    if (probe()) return b;
  }
  return core::make_error(ErrorCode::kNotFound,
                          "no LMS answers on " + port_.path() + " at any baud");
}

core::Expected<void> LmsHost::set_baud(Baud baud) {
  if (static_cast<std::uint32_t>(baud) == port_.baud()) return {};
  auto r = transact(request_baud(baud), kModeReply, timeouts_.reply);
  if (!r) return tl::unexpected(r.error());
  Framer f;
  core::Expected<void> result = core::make_error(ErrorCode::kParse, "bad A0");
  f.feed(*r, [&](Framer::Event, const Frame& fr) {
    auto m = decode_mode_reply(fr);
    if (!m) {
      result = tl::unexpected(m.error());
    } else if (m->result != ModeResult::kOk) {
      result = core::make_error(ErrorCode::kRefused, "the LMS refused the baud change");
    } else {
      result = {};
    }
  });
  if (!result) return result;
  return switch_port(baud);
}

namespace {

// Frames a copied reply again and decodes it.
template <class T, class Decode>
core::Expected<T> decode_copy(const Bytes& raw, Decode&& decode) {
  core::Expected<T> out = core::make_error(ErrorCode::kParse, "reply did not frame");
  Framer f;
  f.feed(raw, [&](Framer::Event e, const Frame& fr) {
    if (e == Framer::Event::kTelegram) out = decode(fr);
  });
  return out;
}

}  // namespace

core::Expected<std::string> LmsHost::read_type() {
  auto r = transact(request_type(), kTypeReply, timeouts_.reply);
  if (!r) return tl::unexpected(r.error());
  auto t = decode_copy<TypeReply>(*r, [](const Frame& f) { return decode_type_reply(f); });
  if (!t) return tl::unexpected(t.error());
  return t->text;
}

core::Expected<StatusBlock> LmsHost::read_status() {
  auto r = transact(request_status(), kStatusReply, timeouts_.reply);
  if (!r) return tl::unexpected(r.error());
  return decode_copy<StatusBlock>(*r, [](const Frame& f) { return decode_status_reply(f); });
}

core::Expected<ConfigBlock> LmsHost::read_config() {
  auto r = transact(request_read_config(), kConfigReply, timeouts_.reply);
  if (!r) return tl::unexpected(r.error());
  return decode_copy<ConfigBlock>(*r, [](const Frame& f) { return decode_config_reply(f); });
}

core::Expected<UnitInfo> LmsHost::read_info() {
  UnitInfo info;
  info.baud = static_cast<Baud>(port_.baud());
  auto type = read_type();
  if (!type) return tl::unexpected(type.error());
  info.type = *type;
  auto status = read_status();
  if (!status) return tl::unexpected(status.error());
  info.status = *status;
  auto config = read_config();
  if (!config) return tl::unexpected(config.error());
  info.config = *config;
  return info;
}

core::Expected<void> LmsHost::set_operating_mode(OperatingMode mode) {
  auto r = transact(request_operating_mode(mode), kModeReply, timeouts_.mode_change);
  if (!r) return tl::unexpected(r.error());
  auto m = decode_copy<ModeReply>(*r, [](const Frame& f) { return decode_mode_reply(f); });
  if (!m) return tl::unexpected(m.error());
  if (m->result != ModeResult::kOk) {
    return core::make_error(ErrorCode::kRefused, "the LMS refused operating mode " +
                                                     std::to_string(static_cast<int>(mode)));
  }
  return {};
}

core::Expected<Variant> LmsHost::set_variant(Variant v) {
  if (!v.valid()) return core::make_error(ErrorCode::kInvalidArgument, "no such LMS variant");
  if (auto ok = stop_stream(); !ok) return tl::unexpected(ok.error());  // 3Bh only in 25h mode
  auto r = transact(request_variant(v), kVariantReply, timeouts_.reply);
  if (!r) return tl::unexpected(r.error());
  auto reply =
      decode_copy<VariantReply>(*r, [](const Frame& f) { return decode_variant_reply(f); });
  if (!reply) return tl::unexpected(reply.error());
  if (!reply->accepted || !(reply->variant == v)) {
    return core::make_error(ErrorCode::kRefused, "the LMS refused variant " +
                                                     std::to_string(v.angle_deg) + "x" +
                                                     std::to_string(v.resolution_cdeg / 100.0));
  }
  return reply->variant;
}

core::Expected<bool> LmsHost::ensure_mode_and_units(MeasuringMode mode, Units units) {
  auto config = read_config();
  if (!config) return tl::unexpected(config.error());
  if (config->measuring_mode() == static_cast<std::uint8_t>(mode) &&
      config->units() == static_cast<std::uint8_t>(units)) {
    return false;
  }
  auto inst = transact(request_installation_mode(), kModeReply, timeouts_.mode_change);
  if (!inst) return tl::unexpected(inst.error());
  ConfigBlock wanted = *config;
  wanted.set_measuring_mode(mode);
  wanted.set_units(units);
  auto r = transact(request_write_config(wanted), kWriteConfigReply, timeouts_.config_write);
  if (!r) return tl::unexpected(r.error());
  auto w = decode_copy<WriteConfigReply>(
      *r, [](const Frame& f) { return decode_write_config_reply(f); });
  if (!w) return tl::unexpected(w.error());
  if (auto ok = stop_stream(); !ok) return tl::unexpected(ok.error());  // leave installation mode
  if (!w->accepted)
    return core::make_error(ErrorCode::kRefused, "the LMS refused the configuration");
  return true;
}

}  // namespace yawscan::drivers::lms
