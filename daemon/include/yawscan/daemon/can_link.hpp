// The daemon's link to the CAN bus of the scanDrive encoder and the robot base. Two sides:
//  * rx_step() runs on the hard-timed can_rx thread: a non-blocking read of every pending frame,
//    decoding by identifier into per-kind SPSC rings (can_samples.hpp) with the host reception
//    time, sequence-gap and wrap handling, per-kind rates, and silent-bus detection. It never
//    allocates, locks or blocks.
//  * a normal-priority session thread opens the bus (SocketCAN or the user-space bus), reopens it
//    when it vanishes, and sends the base its velocity command every command_period_ms (the
//    heartbeat that keeps the base moving). The emergency stop is sent at once by the caller.
// The two meet only through atomics.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/can_samples.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/drivers/can/sequence.hpp"

namespace yawscan::daemon {

// Frames per second over windows of at least a second (bursts, such as the sonar's three frames
// per cycle, count as what they are). Written by one thread, read lock-free by any.
class RateMeter {
 public:
  void update(core::MonoTime t);
  double hz(core::MonoTime now) const;  // 0 until a window has passed, or when long silent
  core::MonoTime last() const {
    return core::mono_from_ns(last_ns_.load(std::memory_order_relaxed));
  }

 private:
  std::atomic<std::int64_t> last_ns_{0};
  std::atomic<double> hz_{0.0};
  std::int64_t window_start_ns_ = 0;  // writer only
  std::uint64_t window_count_ = 0;
};

class CanLink {
 public:
  CanLink(const config::CanConfig& can, const config::ScanDriveConfig& drive,
          const config::BaseConfig& base);
  ~CanLink();

  void start();
  void stop();  // brakes the base (a last zero command), then closes the bus

  void rx_step(core::MonoTime now, RtLog& log);  // the can_rx thread's step

  // Non-real-time callers (control socket). Clamped to base.max_*; sent with the next heartbeat.
  void set_velocity(double v_m_s, double omega_rad_s);
  core::Expected<void> emergency_stop(bool engage);

  SpscRing<DriveSample>& drive_ring() { return drive_ring_; }
  SpscRing<WheelSample>& wheel_ring() { return wheel_ring_; }
  SpscRing<GyroSample>& gyro_ring() { return gyro_ring_; }
  SpscRing<InclineSample>& incline_ring() { return incline_ring_; }
  SpscRing<SonarSample>& sonar_ring() { return sonar_ring_; }

  nlohmann::json status() const;
  nlohmann::json handle(const nlohmann::json& request);  // {"cmd":"base", "action": ...}

 private:
  enum State : int { kClosed, kOpen, kLost };
  enum Kind : std::size_t { kDrive, kWheels, kGyro, kIncline, kSonar, kKinds };
  struct KindStats {
    std::atomic<std::uint64_t> frames{0};
    std::atomic<std::uint64_t> malformed{0};
    std::atomic<std::uint64_t> lost{0};
    std::atomic<std::uint64_t> repeated{0};
    std::atomic<std::uint64_t> restarts{0};
    RateMeter rate;
  };

  void session();
  bool open_bus();
  void close_bus();  // waits until rx_step is out of the bus
  void send_command();
  void dispatch(const drivers::can::CanRx& rx);
  void count_sequence(Kind kind, drivers::can::SequenceTracker& tracker, std::uint8_t seq,
                      std::uint32_t& lost_before);
  void set_error(const std::string& e);

  config::CanConfig can_;
  config::ScanDriveConfig drive_;
  config::BaseConfig base_;

  SpscRing<DriveSample> drive_ring_;
  SpscRing<WheelSample> wheel_ring_;
  SpscRing<GyroSample> gyro_ring_;
  SpscRing<InclineSample> incline_ring_;
  SpscRing<SonarSample> sonar_ring_;
  std::array<KindStats, kKinds> kinds_;
  std::atomic<std::uint64_t> unknown_ids_{0};
  std::atomic<std::uint64_t> silences_{0};
  std::atomic<std::uint64_t> reopens_{0};
  std::atomic<bool> silent_{false};
  std::atomic<std::int64_t> last_frame_ns_{0};
  std::atomic<double> last_angle_rad_{0.0};
  std::atomic<double> last_left_m_{0.0}, last_right_m_{0.0}, last_yaw_rate_{0.0};
  std::atomic<std::uint8_t> last_wheel_flags_{0};

  // Shared: the bus as lent to rx_step.
  std::atomic<int> state_{kClosed};
  std::atomic<drivers::can::CanBus*> rx_bus_{nullptr};
  std::atomic<bool> rx_busy_{false};
  std::atomic<std::uint64_t> generation_{0};

  // can_rx side only.
  std::uint64_t rx_generation_ = 0;
  std::array<drivers::can::CanRx, 64> rx_buf_{};
  drivers::can::SequenceTracker drive_seq_, wheels_seq_, gyro_seq_, incline_seq_, sonar_seq_;
  bool wheels_started_ = false;
  bool drive_seen_ = false;
  bool drive_booted_ = false;  // the last encoder frame's kBooted bit
  std::uint32_t wheel_raw_left_ = 0, wheel_raw_right_ = 0;
  std::int64_t wheel_left_ticks_ = 0, wheel_right_ticks_ = 0;

  // Commands (any thread) and the session.
  std::atomic<double> cmd_v_{0.0}, cmd_omega_{0.0};
  std::atomic<std::uint64_t> commands_sent_{0}, command_failures_{0}, estops_{0};
  std::uint8_t command_seq_ = 0;  // session thread
  std::atomic<std::uint8_t> estop_seq_{0};
  std::mutex bus_mutex_;  // bus_ for the session and emergency_stop(); never taken by can_rx
  std::unique_ptr<drivers::can::CanBus> bus_;
  mutable std::mutex info_mutex_;
  std::string error_;
  std::string describe_;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
