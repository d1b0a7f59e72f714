// The session recording file (docs/formats.md "Session recording"): a header with the daemon's
// effective configuration, then every input the assembler consumed, in order, with a step mark
// after each assembler step that consumed something. Little-endian binary; a pure codec (the
// reader is fuzzed): any bytes give records or a clear error, never a crash.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "yawscan/core/error.hpp"
#include "yawscan/daemon/can_samples.hpp"
#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/lms_link.hpp"

namespace yawscan::daemon {

inline constexpr std::string_view kSessionMagic = "YAWSESS1";

struct StepMark {
  core::MonoTime now{};
};
struct LostMark {
  std::uint64_t records = 0;  // inputs the recorder could not keep (its rings were full)
};

using SessionRecord = std::variant<DriveSample, IndexEdge, WheelSample, GyroSample, InclineSample,
                                   LmsLine, StepMark, LostMark>;

// The file's first bytes: the magic and the configuration (YAML) the session ran with.
std::string encode_session_header(std::string_view config_yaml);
// Appends one record.
void encode_session_record(const SessionRecord& record, std::string& out);

class SessionReader {
 public:
  // Checks the magic and reads the header.
  static core::Expected<SessionReader> open(std::string_view bytes);

  const std::string& config_yaml() const { return config_yaml_; }
  // The next record; false at the end; an error for a truncated or malformed record.
  core::Expected<bool> next(SessionRecord& out);
  std::size_t offset() const { return offset_; }

 private:
  explicit SessionReader(std::string_view bytes) : bytes_(bytes) {}
  std::string_view bytes_;
  std::size_t offset_ = 0;
  std::string config_yaml_;
};

}  // namespace yawscan::daemon
