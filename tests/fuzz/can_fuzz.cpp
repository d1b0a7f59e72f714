// libFuzzer target: the user-space CAN bus's message decoder and every CAN frame decoder on
// arbitrary bytes. Decoders must refuse or decode, never crash; whatever decodes must survive a
// round trip unchanged; sequence tracking must account for every frame.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"
#include "yawscan/drivers/can/sequence.hpp"
#include "yawscan/drivers/can/user_can_wire.hpp"

using namespace yawscan::drivers::can;

namespace {

template <class T, class Decode>
void round_trip(const can_frame& f, Decode decode) {
  const auto d = decode(f);
  if (!d) return;
  const auto again = decode(encode(*d, frame_id(f)));
  if (!again || !(*again == *d)) std::abort();
}

void decode_all(const can_frame& f) {
  round_trip<EncoderFrame>(f, decode_encoder);
  round_trip<WheelsFrame>(f, decode_wheels);
  round_trip<GyroFrame>(f, decode_gyro);
  round_trip<InclineFrame>(f, decode_incline);
  round_trip<SonarFrame>(f, decode_sonar);
  round_trip<VelocityCommand>(f, decode_velocity);
  round_trip<EstopCommand>(f, decode_estop);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  // As hub messages: only exactly-sized ones with a valid length decode.
  for (std::size_t at = 0; at < size; at += kUserCanMessageSize) {
    const auto chunk = bytes.subspan(at, std::min(kUserCanMessageSize, size - at));
    if (const auto rx = unpack_user_can(chunk)) {
      if (rx->frame.len > CAN_MAX_DLEN) std::abort();
      decode_all(rx->frame);
    }
  }
  // As raw frames, and their sequence bytes through a tracker.
  SequenceTracker seq;
  std::uint64_t frames = 0;
  for (std::size_t at = 0; at + sizeof(can_frame) <= size; at += sizeof(can_frame)) {
    can_frame f;
    std::memcpy(&f, data + at, sizeof f);
    decode_all(f);
    seq.update(f.data[6]);
    ++frames;
  }
  const auto& c = seq.counts();
  if (c.frames != frames || c.lost > 254 * frames) std::abort();
  return 0;
}
