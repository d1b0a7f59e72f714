// The session recorder (recording.enabled): the assembler's SessionTap pushes every input it
// consumes into two bounded rings (lines; everything else with the step marks), and a normal
// priority thread encodes them (session_format.hpp) into RECORDING_DIR/SESSION/session.yss —
// written as session.yss.partial and renamed when the recording stops, so a finished file is
// always complete. A full ring drops the record and counts it (the file then ends with a lost
// mark, and replay says it cannot be identical).
#pragma once

#include <atomic>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/session_format.hpp"
#include "yawscan/daemon/session_tap.hpp"

namespace yawscan::daemon {

class SessionRecorder : public SessionTap {
 public:
  // Creates RECORDING_DIR/NAME/ and opens the file; `config_yaml` goes into its header.
  static core::Expected<std::unique_ptr<SessionRecorder>> open(const config::RecordingConfig& c,
                                                               const std::string& name,
                                                               const std::string& config_yaml);
  ~SessionRecorder() override;

  void start();
  void stop();  // writes what is queued, closes and renames the file

  // SessionTap (assembler thread).
  void drive(const DriveSample& s) override { push(s); }
  void index(const IndexEdge& e) override { push(e); }
  void wheels(const WheelSample& s) override { push(s); }
  void gyro(const GyroSample& s) override { push(s); }
  void incline(const InclineSample& s) override { push(s); }
  void line(const LmsLine& l) override;
  void step(core::MonoTime now) override;

  const std::string& path() const { return path_; }  // the finished file's
  nlohmann::json status() const;

 private:
  using Small =
      std::variant<DriveSample, IndexEdge, WheelSample, GyroSample, InclineSample, StepMark>;
  SessionRecorder(const config::RecordingConfig& c, std::string path, std::FILE* file);
  template <class T>
  void push(const T& item) {
    if (!small_.try_push(Item{Small{item}, 0})) lost_.fetch_add(1, std::memory_order_relaxed);
  }
  struct Item {
    Small record;
    std::uint32_t lines = 0;  // for a StepMark: lines pushed in its step
  };
  void run();
  void append(const Item& item);  // writer side: encodes into buffer_
  void write_available();
  std::string path_;
  std::FILE* file_;
  SpscRing<Item> small_;
  SpscRing<LmsLine> lines_;
  std::uint32_t step_lines_ = 0;  // assembler side
  std::atomic<std::uint64_t> lost_{0}, records_{0}, bytes_{0};
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::mutex write_mutex_;
  std::string buffer_;
  LmsLine line_;
  bool closed_ = false;
};

}  // namespace yawscan::daemon
