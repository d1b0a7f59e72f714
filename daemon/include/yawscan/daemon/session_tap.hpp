// What the assembler consumed, as it consumed it: the session recorder implements this tap
// (pushing into its own rings, never blocking) so that `yawscanctl replay` can feed the very same
// inputs, step by step, through the same assembler. Called on the assembler thread only.
#pragma once

#include "yawscan/daemon/can_samples.hpp"
#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/lms_link.hpp"

namespace yawscan::daemon {

class SessionTap {
 public:
  virtual ~SessionTap() = default;
  virtual void drive(const DriveSample& s) = 0;
  virtual void index(const IndexEdge& e) = 0;
  virtual void wheels(const WheelSample& s) = 0;
  virtual void gyro(const GyroSample& s) = 0;
  virtual void incline(const InclineSample& s) = 0;
  virtual void line(const LmsLine& l) = 0;
  // The end of a step that consumed something (or had lines waiting): its `now`.
  virtual void step(core::MonoTime now) = 0;
};

}  // namespace yawscan::daemon
