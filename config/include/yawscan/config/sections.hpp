// The daemon's own configuration sections, as typed structs with defaults. Each struct lists its
// keys once in visit(); the YAML reader, writer and key lister all walk that one list.
// docs/config.md documents every key (a test checks that it does).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "yawscan/config/rules.hpp"

namespace yawscan::config {

// Octal permission bits written as a string ("0660").
struct FileMode {
  Reason operator()(const std::string& s) const;
};
std::uint32_t parse_file_mode(const std::string& s);  // assumes FileMode accepted it
// A numeric IPv4 or IPv6 address ("127.0.0.1", "0.0.0.0", "::1", "::").
struct IpAddress {
  Reason operator()(const std::string& s) const;
};

struct DaemonConfig {
  std::string control_socket = "/run/yawscand/control.sock";
  std::string control_socket_mode = "0660";
  std::string control_socket_group;  // empty: the daemon's own group
  int stop_timeout_ms = 1000;

  template <class V>
  void visit(V& v) {
    v.field("control_socket", control_socket, AbsolutePath{});
    v.field("control_socket_mode", control_socket_mode, FileMode{});
    v.field("control_socket_group", control_socket_group);
    v.field("stop_timeout_ms", stop_timeout_ms, Range<int>{100, 60000});
  }
};

enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kCritical, kOff };
inline constexpr EnumNames<LogLevel, 7> kLogLevelNames{{{"trace", LogLevel::kTrace},
                                                        {"debug", LogLevel::kDebug},
                                                        {"info", LogLevel::kInfo},
                                                        {"warn", LogLevel::kWarn},
                                                        {"error", LogLevel::kError},
                                                        {"critical", LogLevel::kCritical},
                                                        {"off", LogLevel::kOff}}};
constexpr const auto& enum_names(LogLevel) { return kLogLevelNames; }

struct LogConfig {
  LogLevel level = LogLevel::kInfo;
  int rt_ring_capacity = 256;  // records per hard-timed thread
  int drain_period_ms = 20;

  template <class V>
  void visit(V& v) {
    v.field("level", level);
    v.field("rt_ring_capacity", rt_ring_capacity, Range<int>{16, 65536});
    v.field("drain_period_ms", drain_period_ms, Range<int>{1, 1000});
  }
};

struct MemoryConfig {
  bool lock = true;              // mlockall(MCL_CURRENT | MCL_FUTURE)
  int prefault_stack_kib = 256;  // touched on every hard-timed thread's stack
  int prefault_heap_mib = 16;    // touched once at start and kept by malloc
  int thread_stack_kib = 512;    // every thread's stack (locked memory is resident: not 8 MiB)

  template <class V>
  void visit(V& v) {
    v.field("lock", lock);
    v.field("prefault_stack_kib", prefault_stack_kib, Range<int>{0, 8192});
    v.field("prefault_heap_mib", prefault_heap_mib, Range<int>{0, 4096});
    v.field("thread_stack_kib", thread_stack_kib, Range<int>{512, 65536});
  }
};

struct SupervisorConfig {
  int check_period_ms = 100;   // how often heartbeats are compared
  int stall_timeout_ms = 500;  // a hard-timed thread silent this long is stalled

  template <class V>
  void visit(V& v) {
    v.field("check_period_ms", check_period_ms, Range<int>{10, 10000});
    v.field("stall_timeout_ms", stall_timeout_ms, Range<int>{20, 60000});
  }
};

enum class SchedPolicy { kFifo, kOther };
inline constexpr EnumNames<SchedPolicy, 2> kSchedPolicyNames{
    {{"fifo", SchedPolicy::kFifo}, {"other", SchedPolicy::kOther}}};
constexpr const auto& enum_names(SchedPolicy) { return kSchedPolicyNames; }

// How one thread is scheduled. Priority applies to SCHED_FIFO only.
struct ThreadSpec {
  bool enabled = true;
  SchedPolicy policy = SchedPolicy::kFifo;
  int priority = 50;
  std::vector<int> cpus;  // empty: any CPU
  int period_us = 1000;   // the thread's loop period

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("policy", policy);
    v.field("priority", priority, Range<int>{1, 99});
    v.field("cpus", cpus, Range<int>{0, 1023});
    v.field("period_us", period_us, Range<int>{50, 1000000});
  }
};

inline ThreadSpec fifo_thread(int priority, int period_us = 1000) {
  ThreadSpec t;
  t.priority = priority;
  t.period_us = period_us;
  return t;
}

// The hard-timed threads of the pipeline (docs/architecture.md).
struct ThreadsConfig {
  ThreadSpec lms_rx = fifo_thread(80);
  ThreadSpec can_rx = fifo_thread(80);
  ThreadSpec gpio_rx = fifo_thread(75);
  ThreadSpec assembler = fifo_thread(70);  // also woken by every LMS line (rt/doorbell.hpp)

  template <class V>
  void visit(V& v) {
    v.field("lms_rx", lms_rx);
    v.field("can_rx", can_rx);
    v.field("gpio_rx", gpio_rx);
    v.field("assembler", assembler);
  }
};

enum class LmsVariant { k180x1, k180x05, k100x1, k100x05, k100x025 };
inline constexpr EnumNames<LmsVariant, 5> kLmsVariantNames{{{"180x1", LmsVariant::k180x1},
                                                            {"180x0.5", LmsVariant::k180x05},
                                                            {"100x1", LmsVariant::k100x1},
                                                            {"100x0.5", LmsVariant::k100x05},
                                                            {"100x0.25", LmsVariant::k100x025}}};
constexpr const auto& enum_names(LmsVariant) { return kLmsVariantNames; }

enum class LmsUnits { kMm, kCm };
inline constexpr EnumNames<LmsUnits, 2> kLmsUnitsNames{
    {{"mm", LmsUnits::kMm}, {"cm", LmsUnits::kCm}}};
constexpr const auto& enum_names(LmsUnits) { return kLmsUnitsNames; }

// The SICK LMS 291 on its serial port (docs/config.md "lms").
struct LmsConfig {
  bool enabled = true;
  std::string device = "/dev/lms291";
  int baud = 500000;  // streaming baud; the unit is found at any baud first
  LmsVariant variant = LmsVariant::k180x1;
  LmsUnits units = LmsUnits::kMm;
  int measuring_mode = 0;  // configuration byte 5: value layout (docs/protocols.md)
  int internal_delay_us = 6667;
  int stall_periods = 3;
  int reconnect_ms = 1000;
  int ring_capacity = 64;  // scans buffered for the assembler
  bool any_status_family = false;

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("device", device, AbsolutePath{});
    v.field("baud", baud, OneOf<int>{{9600, 19200, 38400, 500000}});
    v.field("variant", variant);
    v.field("units", units);
    v.field("measuring_mode", measuring_mode, OneOf<int>{{0, 1, 2, 3, 4, 5, 6, 15}});
    v.field("internal_delay_us", internal_delay_us, Range<int>{0, 100000});
    v.field("stall_periods", stall_periods, Range<int>{2, 100});
    v.field("reconnect_ms", reconnect_ms, Range<int>{50, 60000});
    v.field("ring_capacity", ring_capacity, Range<int>{4, 4096});
    v.field("any_status_family", any_status_family);
  }
};

// A CAN identifier (11-bit standard, or 29-bit extended when written above 0x7FF).
inline Range<int> can_id() { return Range<int>{0, 0x1FFFFFFF}; }

enum class CanBackend { kSocketcan, kUser };
inline constexpr EnumNames<CanBackend, 2> kCanBackendNames{
    {{"socketcan", CanBackend::kSocketcan}, {"user", CanBackend::kUser}}};
constexpr const auto& enum_names(CanBackend) { return kCanBackendNames; }

// The CAN bus that carries the scanDrive encoder and the robot base (docs/protocols.md "CAN").
struct CanConfig {
  bool enabled = true;
  CanBackend backend = CanBackend::kSocketcan;
  std::string interface = "can0";  // SocketCAN interface, or the user-space bus's name
  int reconnect_ms = 500;          // retry period while the bus is missing
  int silent_ms = 200;             // no frame for this long: the bus is reported silent
  int ring_capacity = 4096;        // samples buffered per kind for the assembler

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("backend", backend);
    v.field("interface", interface, NonEmpty{});
    v.field("reconnect_ms", reconnect_ms, Range<int>{50, 60000});
    v.field("silent_ms", silent_ms, Range<int>{5, 60000});
    v.field("ring_capacity", ring_capacity, Range<int>{16, 65536});
  }
};

enum class ModbusTransport { kTcp, kRtu };
inline constexpr EnumNames<ModbusTransport, 2> kModbusTransportNames{
    {{"tcp", ModbusTransport::kTcp}, {"rtu", ModbusTransport::kRtu}}};
constexpr const auto& enum_names(ModbusTransport) { return kModbusTransportNames; }

enum class Parity { kNone, kEven, kOdd };
inline constexpr EnumNames<Parity, 3> kParityNames{
    {{"none", Parity::kNone}, {"even", Parity::kEven}, {"odd", Parity::kOdd}}};
constexpr const auto& enum_names(Parity) { return kParityNames; }

// The scanDrive's servo amplifier on Modbus (docs/protocols.md "Modbus register map").
struct ServoConfig {
  bool enabled = true;
  ModbusTransport transport = ModbusTransport::kRtu;
  std::string host = "127.0.0.1";         // tcp
  int port = 502;                         // tcp
  std::string device = "/dev/scandrive";  // rtu: the RS-485 adapter
  int baud = 115200;                      // rtu
  Parity parity = Parity::kEven;          // rtu, 8 data bits, 1 stop bit
  int slave_id = 1;
  int poll_ms = 100;        // status poll period
  int timeout_ms = 100;     // per request
  int retries = 2;          // extra tries per request before the amplifier counts as lost
  int reconnect_ms = 1000;  // retry period while it is lost
  bool enable_on_start = true;
  double speed_deg_s = 90.0;  // set point written at start (the scanning speed)
  double max_speed_deg_s = 360.0;

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("transport", transport);
    v.field("host", host, NonEmpty{});
    v.field("port", port, Range<int>{1, 65535});
    v.field("device", device, AbsolutePath{});
    v.field("baud", baud, OneOf<int>{{9600, 19200, 38400, 57600, 115200}});
    v.field("parity", parity);
    v.field("slave_id", slave_id, Range<int>{1, 247});
    v.field("poll_ms", poll_ms, Range<int>{10, 10000});
    v.field("timeout_ms", timeout_ms, Range<int>{5, 10000});
    v.field("retries", retries, Range<int>{0, 10});
    v.field("reconnect_ms", reconnect_ms, Range<int>{50, 60000});
    v.field("enable_on_start", enable_on_start);
    v.field("speed_deg_s", speed_deg_s, Range<double>{-720.0, 720.0});
    v.field("max_speed_deg_s", max_speed_deg_s, Range<double>{1.0, 720.0});
  }
};

// The scanDrive: its encoder frames on CAN and the alignment of its clock.
struct ScanDriveConfig {
  int encoder_id = 0x181;
  int ticks_per_rev = 16384;         // encoder counts per drive revolution
  double zero_offset_deg = 0.0;      // drive angle at encoder count 0
  int rate_hz = 1000;                // nominal encoder frame rate
  int clock_window = 2000;           // encoder frames in the clock fit (2 s at 1 kHz)
  int clock_reset_ms = 200;          // drive time jumping by more than this restarts the fit
  int clock_min_delay_us = 150;      // shortest latch-to-reception delay (frame on the bus + drive)
  double index_tolerance_deg = 1.0;  // index pulse vs. encoder zero, beyond: counted, logged

  template <class V>
  void visit(V& v) {
    v.field("encoder_id", encoder_id, can_id());
    v.field("ticks_per_rev", ticks_per_rev, Range<int>{16, 65536});
    v.field("zero_offset_deg", zero_offset_deg, Range<double>{-360.0, 360.0});
    v.field("rate_hz", rate_hz, Range<int>{10, 10000});
    v.field("clock_window", clock_window, Range<int>{16, 65536});
    v.field("clock_reset_ms", clock_reset_ms, Range<int>{1, 60000});
    v.field("clock_min_delay_us", clock_min_delay_us, Range<int>{0, 100000});
    v.field("index_tolerance_deg", index_tolerance_deg, Range<double>{0.01, 180.0});
  }
};

// The robot base on CAN: odometry in, velocity commands out (docs/protocols.md "CAN").
struct BaseConfig {
  int wheels_id = 0x201;
  int gyro_id = 0x202;
  int incline_id = 0x203;
  int sonar_id = 0x204;
  int command_id = 0x101;
  int estop_id = 0x080;
  int wheels_rate_hz = 100;
  int gyro_rate_hz = 200;
  double ticks_per_metre = 10000.0;  // wheel encoder counts per metre of travel
  double track_m = 0.6;              // effective skid-steer track width
  int command_period_ms = 50;        // velocity command (heartbeat) period
  int command_timeout_ms = 250;      // the base stops when commands stop for this long
  double max_speed_m_s = 1.0;
  double max_turn_rad_s = 1.5;
  // Where the base starts in the world frame (dead reckoning integrates from here).
  double initial_x_m = 0.0;
  double initial_y_m = 0.0;
  double initial_z_m = 0.0;
  double initial_yaw_deg = 0.0;

  template <class V>
  void visit(V& v) {
    v.field("wheels_id", wheels_id, can_id());
    v.field("gyro_id", gyro_id, can_id());
    v.field("incline_id", incline_id, can_id());
    v.field("sonar_id", sonar_id, can_id());
    v.field("command_id", command_id, can_id());
    v.field("estop_id", estop_id, can_id());
    v.field("wheels_rate_hz", wheels_rate_hz, Range<int>{1, 10000});
    v.field("gyro_rate_hz", gyro_rate_hz, Range<int>{1, 10000});
    v.field("ticks_per_metre", ticks_per_metre, Range<double>{1.0, 1e7});
    v.field("track_m", track_m, Range<double>{0.05, 10.0});
    v.field("command_period_ms", command_period_ms, Range<int>{5, 1000});
    v.field("command_timeout_ms", command_timeout_ms, Range<int>{10, 10000});
    v.field("max_speed_m_s", max_speed_m_s, Range<double>{0.01, 10.0});
    v.field("max_turn_rad_s", max_turn_rad_s, Range<double>{0.01, 20.0});
    v.field("initial_x_m", initial_x_m, Range<double>{-1e6, 1e6});
    v.field("initial_y_m", initial_y_m, Range<double>{-1e6, 1e6});
    v.field("initial_z_m", initial_z_m, Range<double>{-1e4, 1e4});
    v.field("initial_yaw_deg", initial_yaw_deg, Range<double>{-360.0, 360.0});
  }
};

enum class GpioBackend { kGpiod, kUser };
inline constexpr EnumNames<GpioBackend, 2> kGpioBackendNames{
    {{"gpiod", GpioBackend::kGpiod}, {"user", GpioBackend::kUser}}};
constexpr const auto& enum_names(GpioBackend) { return kGpioBackendNames; }

enum class Edge { kRising, kFalling };
inline constexpr EnumNames<Edge, 2> kEdgeNames{
    {{"rising", Edge::kRising}, {"falling", Edge::kFalling}}};
constexpr const auto& enum_names(Edge) { return kEdgeNames; }

// The scanDrive's GPIO lines (docs/protocols.md "GPIO lines").
struct GpioConfig {
  bool enabled = true;
  GpioBackend backend = GpioBackend::kGpiod;
  std::string chip = "gpiochip0";  // libgpiod chip name, or the user-space chip's name
  std::string index_line = "SCANDRIVE_INDEX";
  Edge index_edge = Edge::kRising;
  std::string enable_line = "SCANDRIVE_ENABLE";
  std::string lamp_line = "STATUS_LAMP";
  int reconnect_ms = 1000;
  int ring_capacity = 256;  // index edges buffered for the assembler

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("backend", backend);
    v.field("chip", chip, NonEmpty{});
    v.field("index_line", index_line, NonEmpty{});
    v.field("index_edge", index_edge);
    v.field("enable_line", enable_line);
    v.field("lamp_line", lamp_line);
    v.field("reconnect_ms", reconnect_ms, Range<int>{50, 60000});
    v.field("ring_capacity", ring_capacity, Range<int>{4, 65536});
  }
};

enum class ScanPatternName { kYawing, kYawingTop };
inline constexpr EnumNames<ScanPatternName, 2> kScanPatternNames{
    {{"yawing", ScanPatternName::kYawing}, {"yawing_top", ScanPatternName::kYawingTop}}};
constexpr const auto& enum_names(ScanPatternName) { return kScanPatternNames; }

// The 3D scanner: pattern, drive speed, and the calibrated mount (paper 001's systematic errors;
// docs/config.md "scanner"). The encoder zero is scan_drive.zero_offset_deg.
struct ScannerConfig {
  ScanPatternName pattern = ScanPatternName::kYawing;
  double drive_step_deg = 1.0;    // drive turn per LMS line: 1 deg lines at 75 Hz -> 75 deg/s
  bool match_drive_speed = true;  // the servo's set point follows drive_step_deg and the line rate
  double drive_x_m = 0.1;         // the drive frame's origin (its flange on the axis) in the base
  double drive_y_m = 0.0;
  double drive_z_m = 0.55;
  double drive_yaw_deg = 0.0;   // drive angle 0 against the base's x axis
  double axis_roll_deg = 0.0;   // tilt of the turning axis about the base's x axis
  double axis_pitch_deg = 0.0;  // ... and about its y axis
  double lms_x_m = 0.0;         // the LMS's optical centre in the drive frame at angle 0
  double lms_y_m = 0.0;
  double lms_z_m = 0.1;
  double range_bias_m = 0.0;  // measured minus true range
  double min_range_m = 0.1;   // nearer returns are dropped (the robot, the window)
  double max_range_m = 80.0;
  double shadow_filter_deg = 10.0;  // mixed pixels / grazing returns dropped below this; 0: off
  int max_extrapolation_ms = 50;    // how far past the newest odometry a beam's pose may be
  int line_wait_ms = 40;            // a line waits this long for its poses and drive angles
  template <class V>
  void visit(V& v) {
    v.field("pattern", pattern);
    v.field("drive_step_deg", drive_step_deg, Range<double>{0.05, 10.0});
    v.field("match_drive_speed", match_drive_speed);
    v.field("drive_x_m", drive_x_m, Range<double>{-10.0, 10.0});
    v.field("drive_y_m", drive_y_m, Range<double>{-10.0, 10.0});
    v.field("drive_z_m", drive_z_m, Range<double>{-10.0, 10.0});
    v.field("drive_yaw_deg", drive_yaw_deg, Range<double>{-360.0, 360.0});
    v.field("axis_roll_deg", axis_roll_deg, Range<double>{-10.0, 10.0});
    v.field("axis_pitch_deg", axis_pitch_deg, Range<double>{-10.0, 10.0});
    v.field("lms_x_m", lms_x_m, Range<double>{-1.0, 1.0});
    v.field("lms_y_m", lms_y_m, Range<double>{-1.0, 1.0});
    v.field("lms_z_m", lms_z_m, Range<double>{-1.0, 1.0});
    v.field("range_bias_m", range_bias_m, Range<double>{-1.0, 1.0});
    v.field("min_range_m", min_range_m, Range<double>{0.0, 80.0});
    v.field("max_range_m", max_range_m, Range<double>{0.1, 200.0});
    v.field("shadow_filter_deg", shadow_filter_deg, Range<double>{0.0, 45.0});
    v.field("max_extrapolation_ms", max_extrapolation_ms, Range<int>{0, 1000});
    v.field("line_wait_ms", line_wait_ms, Range<int>{1, 1000});
  }
};

enum class CloudFormatName { kPly, kPlyAscii, kPcd, kPcdAscii, k3dtk, k3dtkReflectance, kCsv };
inline constexpr EnumNames<CloudFormatName, 7> kCloudFormatNames{
    {{"ply", CloudFormatName::kPly},
     {"ply_ascii", CloudFormatName::kPlyAscii},
     {"pcd", CloudFormatName::kPcd},
     {"pcd_ascii", CloudFormatName::kPcdAscii},
     {"3dtk", CloudFormatName::k3dtk},
     {"3dtk_reflectance", CloudFormatName::k3dtkReflectance},
     {"csv", CloudFormatName::kCsv}}};
constexpr const auto& enum_names(CloudFormatName) { return kCloudFormatNames; }

// Finished 3D clouds: their pool, and where they are written (docs/formats.md).
struct CloudsConfig {
  int pool = 3;               // clouds allocated at start (assembling, queued, being written)
  int max_points = 131072;    // per cloud (a 0.5 deg yawing scan has 130,320)
  int max_lines = 4096;       // per cloud (its pose track)
  bool keep_partial = false;  // also hand on the partial scans at start, stop and after gaps
  std::string out_dir;        // empty: clouds are not written
  std::vector<CloudFormatName> formats{CloudFormatName::kPly};
  int keep = 0;  // 0: keep every file; n: only the newest n scans
  template <class V>
  void visit(V& v) {
    v.field("pool", pool, Range<int>{2, 64});
    v.field("max_points", max_points, Range<int>{1000, 16777216});
    v.field("max_lines", max_lines, Range<int>{16, 65536});
    v.field("keep_partial", keep_partial);
    v.field("out_dir", out_dir, OptionalAbsolutePath{});
    v.field("formats", formats);
    v.field("keep", keep, Range<int>{0, 1000000});
  }
};

// The live point stream over TCP (docs/protocols.md "Point stream"): read-only for clients.
struct StreamConfig {
  bool enabled = true;
  std::string bind = "127.0.0.1";   // "0.0.0.0" or "::" to serve every interface
  int port = 5417;                  // 0: any free port (the log line `stream: HOST:PORT` names it)
  int max_clients = 32;             // more are refused with an error message
  int client_queue_blocks = 512;    // data messages queued per client; full: its oldest dropped
  int subscribe_timeout_ms = 5000;  // a client must subscribe within this
  int idle_timeout_s = 30;          // closed when it reads nothing this long while data waits
  int status_period_ms = 1000;      // status messages to clients that asked for them
  int send_buffer_kib = 0;          // SO_SNDBUF per client; 0: the kernel's default
  int ring_capacity = 65536;        // points and markers from the assembler (~4.8 s)
  int priority = 20;                // SCHED_FIFO below the hard-timed threads; 0: normal scheduling
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("bind", bind, IpAddress{});
    v.field("port", port, Range<int>{0, 65535});
    v.field("max_clients", max_clients, Range<int>{1, 1024});
    v.field("client_queue_blocks", client_queue_blocks, Range<int>{8, 65536});
    v.field("subscribe_timeout_ms", subscribe_timeout_ms, Range<int>{100, 600000});
    v.field("idle_timeout_s", idle_timeout_s, Range<int>{0, 86400});
    v.field("status_period_ms", status_period_ms, Range<int>{100, 60000});
    v.field("send_buffer_kib", send_buffer_kib, Range<int>{0, 65536});
    v.field("ring_capacity", ring_capacity, Range<int>{1024, 16777216});
    v.field("priority", priority, Range<int>{0, 98});
  }
};

// The session recording: everything the assembler consumed, for `yawscanctl replay`.
struct RecordingConfig {
  bool enabled = false;
  std::string dir = "/var/lib/yawscand/sessions";  // a session directory per daemon start
  int ring_capacity = 16384;                       // records buffered for the writer
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("dir", dir, AbsolutePath{});
    v.field("ring_capacity", ring_capacity, Range<int>{256, 1048576});
  }
};

enum class VirtualScanName { kFarthest, kNearest, kSlice };
inline constexpr EnumNames<VirtualScanName, 3> kVirtualScanNames{
    {{"farthest", VirtualScanName::kFarthest},
     {"nearest", VirtualScanName::kNearest},
     {"slice", VirtualScanName::kSlice}}};
constexpr const auto& enum_names(VirtualScanName) { return kVirtualScanNames; }

// 2D mapping while driving (paper 001; docs/map2d.md): a virtual 2D scan from every finished 3D
// scan, line segments, the line-feature EKF SLAM, and the map on disk.
struct Map2dConfig {
  bool enabled = false;
  std::string out_dir;  // empty: the map is kept in memory only (`yawscanctl status`)
  VirtualScanName virtual_scan = VirtualScanName::kFarthest;  // nearest, slice: the baselines
  double min_z_m = 0.3;      // height band above the base origin the virtual scan keeps: above
  double max_z_m = 2.2;      // steps between rooms, below ceilings seen through doors
  double min_range_m = 0.4;  // horizontal range window
  double max_range_m = 25.0;
  double sigma_range_m = 0.015;         // point noise: along the ray,
  double sigma_bearing_deg = 0.25;      // across it,
  double sigma_motion_m = 0.01;         // and the move compensation's residual
  double farthest_band_sigmas = 3.0;    // farthest: the mean of the points within this many
                                        // sigma_range_m of the farthest (0: the farthest alone)
  double farthest_min_top_m = 2.5;      // farthest: a surface ending lower, something beyond
                                        // it: an object (landmark, not a published wall)
  bool farthest_drop_overhangs = true;  // farthest: no point from a surface over open space
  double max_tilt_change_deg = 1.0;     // lines before the tilt last moved this far: none (a step)
  double segment_heading_sigma_deg = 0.115;  // a segment's angle is no better (the scan's drift)
  bool faces_have_sides = true;  // a feature is one face of a wall: not matched from behind
  int min_observations = 2;      // a feature is published once seen this often
  double wheelbase_m = 0.0;      // the odometry model's; 0: base.track_m
  double wheel_noise_m2_per_m = 0.00025;  // variance of each wheel's travel per metre travelled
  double step_noise_m2_per_rad = 0.03;    // and per radian the base's tilt changes (steps)
  double tilt_deadband_deg = 0.2;         // tilt changes within this are the inclinometer's noise
  int write_period_s = 10;  // the map files are rewritten this often while it grows; 0: at the end
  bool overlay_scans = true;  // the virtual scans drawn in map.svg / map.png
  int queue = 8;              // virtual scans waiting for the SLAM; full: the oldest dropped
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("out_dir", out_dir, OptionalAbsolutePath{});
    v.field("virtual_scan", virtual_scan);
    v.field("min_z_m", min_z_m, Range<double>{-5.0, 20.0});
    v.field("max_z_m", max_z_m, Range<double>{-5.0, 20.0});
    v.field("min_range_m", min_range_m, Range<double>{0.0, 80.0});
    v.field("max_range_m", max_range_m, Range<double>{0.1, 200.0});
    v.field("sigma_range_m", sigma_range_m, Range<double>{1e-4, 1.0});
    v.field("sigma_bearing_deg", sigma_bearing_deg, Range<double>{1e-3, 10.0});
    v.field("sigma_motion_m", sigma_motion_m, Range<double>{0.0, 1.0});
    v.field("farthest_band_sigmas", farthest_band_sigmas, Range<double>{0.0, 50.0});
    v.field("farthest_min_top_m", farthest_min_top_m, Range<double>{0.0, 20.0});
    v.field("farthest_drop_overhangs", farthest_drop_overhangs);
    v.field("max_tilt_change_deg", max_tilt_change_deg, Range<double>{0.0, 90.0});
    v.field("segment_heading_sigma_deg", segment_heading_sigma_deg, Range<double>{0.0, 10.0});
    v.field("faces_have_sides", faces_have_sides);
    v.field("min_observations", min_observations, Range<int>{1, 1000});
    v.field("wheelbase_m", wheelbase_m, Range<double>{0.0, 10.0});
    v.field("wheel_noise_m2_per_m", wheel_noise_m2_per_m, Range<double>{1e-8, 1.0});
    v.field("step_noise_m2_per_rad", step_noise_m2_per_rad, Range<double>{0.0, 1.0});
    v.field("tilt_deadband_deg", tilt_deadband_deg, Range<double>{0.0, 10.0});
    v.field("write_period_s", write_period_s, Range<int>{0, 86400});
    v.field("overlay_scans", overlay_scans);
    v.field("queue", queue, Range<int>{1, 1024});
  }
};

struct YawscanConfig {
  DaemonConfig daemon;
  LogConfig log;
  MemoryConfig memory;
  SupervisorConfig supervisor;
  ThreadsConfig threads;
  LmsConfig lms;
  CanConfig can;
  ScanDriveConfig scan_drive;
  BaseConfig base;
  ServoConfig servo;
  GpioConfig gpio;
  ScannerConfig scanner;
  CloudsConfig clouds;
  RecordingConfig recording;
  StreamConfig stream;
  Map2dConfig map2d;

  template <class V>
  void visit(V& v) {
    v.field("daemon", daemon);
    v.field("log", log);
    v.field("memory", memory);
    v.field("supervisor", supervisor);
    v.field("threads", threads);
    v.field("lms", lms);
    v.field("can", can);
    v.field("scan_drive", scan_drive);
    v.field("base", base);
    v.field("servo", servo);
    v.field("gpio", gpio);
    v.field("scanner", scanner);
    v.field("clouds", clouds);
    v.field("recording", recording);
    v.field("stream", stream);
    v.field("map2d", map2d);
  }
};

}  // namespace yawscan::config
