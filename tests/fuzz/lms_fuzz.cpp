// libFuzzer target: the LMS 2xx framer (both directions) and every reply decoder on arbitrary
// bytes. Delivered frames must be well formed; decoders must refuse, never crash.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "yawscan/drivers/lms/lms_framer.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"

using namespace yawscan::drivers::lms;

namespace {

void decode_all(const Frame& f) {
  if (f.raw.size() < kOverhead + 1 || f.raw.size() > kMaxTelegram) std::abort();
  const std::size_t len = f.raw[2] | (std::size_t{f.raw[3]} << 8);
  if (len + kOverhead != f.raw.size()) std::abort();
  const std::uint16_t crc = checksum(f.raw.first(f.raw.size() - 2));
  if ((crc & 0xFF) != f.raw[f.raw.size() - 2] || (crc >> 8) != f.raw[f.raw.size() - 1])
    std::abort();
  Scan scan;
  if (decode_scan(f, scan)) {
    if (scan.count.values == 0 || scan.count.values > kMaxValues) std::abort();
    for (std::size_t i = 0; i < scan.count.values; ++i) {
      (void)decode_value(scan.raw[i], static_cast<MeasuringMode>(f.raw[5] % 7));
    }
  }
  (void)decode_mode_reply(f);
  (void)decode_status_reply(f);
  (void)decode_type_reply(f);
  (void)decode_variant_reply(f);
  (void)decode_config_reply(f);
  (void)decode_write_config_reply(f);
  (void)decode_power_on(f);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  Framer device(FrameSource::kDevice);
  Framer any_family(FrameSource::kDevice, true);
  Framer host(FrameSource::kHost);
  auto sink = [](Framer::Event e, const Frame& f) {
    if (e == Framer::Event::kTelegram) decode_all(f);
  };
  device.feed(bytes, sink);
  any_family.feed(bytes, sink);
  host.feed(bytes, sink);
  if (device.pending() > kMaxTelegram) std::abort();
  return 0;
}
