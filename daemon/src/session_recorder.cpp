// SessionRecorder (see header).
#include "yawscan/daemon/session_recorder.hpp"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include <unistd.h>

#include <spdlog/spdlog.h>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::daemon {

core::Expected<std::unique_ptr<SessionRecorder>> SessionRecorder::open(
    const config::RecordingConfig& c, const std::string& name, const std::string& config_yaml) {
  std::error_code ec;
  std::filesystem::create_directories(c.dir, ec);
  // A new directory for every session (a reload within the same second gets NAME-2, ...).
  std::string dir = c.dir + "/" + name;
  for (int k = 2; !ec && !std::filesystem::create_directory(dir, ec); ++k) {
    dir = c.dir + "/" + name + "-" + std::to_string(k);
  }
  if (ec) {
    return core::make_error(core::ErrorCode::kIo,
                            "cannot create the session directory " + dir + ": " + ec.message());
  }
  const std::string path = dir + "/session.yss";
  std::FILE* f = std::fopen((path + ".partial").c_str(), "wb");
  if (f == nullptr) {
    return core::make_error(core::ErrorCode::kIo,
                            drivers::errno_message("cannot create", path + ".partial", errno));
  }
  const std::string header = encode_session_header(config_yaml);
  std::fwrite(header.data(), 1, header.size(), f);
  auto r = std::unique_ptr<SessionRecorder>(new SessionRecorder(c, path, f));
  r->bytes_ = header.size();
  return r;
}

SessionRecorder::SessionRecorder(const config::RecordingConfig& c, std::string path,
                                 std::FILE* file)
    : path_(std::move(path)),
      file_(file),
      small_(static_cast<std::size_t>(c.ring_capacity)),
      lines_(static_cast<std::size_t>(c.ring_capacity) / 16 + 16) {}

SessionRecorder::~SessionRecorder() { stop(); }

void SessionRecorder::line(const LmsLine& l) {
  if (lines_.try_push(l)) {
    ++step_lines_;
  } else {
    lost_.fetch_add(1, std::memory_order_relaxed);
  }
}

void SessionRecorder::step(core::MonoTime now) {
  if (!small_.try_push(Item{Small{StepMark{now}}, step_lines_})) {
    lost_.fetch_add(1, std::memory_order_relaxed);
    return;  // its lines go with the next step mark
  }
  step_lines_ = 0;
}

void SessionRecorder::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void SessionRecorder::run() {
  while (running_.load(std::memory_order_acquire)) {
    Item item;
    if (!small_.wait_pop_for(item, std::chrono::milliseconds(50))) continue;
    std::lock_guard lock(write_mutex_);
    buffer_.clear();
    append(item);
    write_available();
  }
}

void SessionRecorder::append(const Item& item) {
  if (const auto* mark = std::get_if<StepMark>(&item.record)) {
    // The step's lines first (pushed before its mark), then the mark.
    for (std::uint32_t i = 0; i < item.lines; ++i) {
      if (lines_.try_pop(line_)) encode_session_record(line_, buffer_);
    }
    encode_session_record(*mark, buffer_);
  } else {
    std::visit([&](const auto& r) { encode_session_record(r, buffer_); }, item.record);
  }
  records_.fetch_add(1 + item.lines, std::memory_order_relaxed);
}

// Appends what is queued (up to about 1 MiB) to buffer_ and writes it out.
void SessionRecorder::write_available() {
  Item item;
  while (buffer_.size() < (1u << 20) && small_.try_pop(item)) append(item);
  if (buffer_.empty()) return;
  std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  bytes_.fetch_add(buffer_.size(), std::memory_order_relaxed);
  buffer_.clear();
}

void SessionRecorder::stop() {
  if (running_.exchange(false)) thread_.join();
  std::lock_guard lock(write_mutex_);
  if (closed_) return;
  closed_ = true;
  buffer_.clear();
  while (small_.size_approx() > 0) write_available();
  if (const std::uint64_t lost = lost_.load(); lost > 0) {
    buffer_.clear();
    encode_session_record(LostMark{lost}, buffer_);
    std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  }
  const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  std::fclose(file_);
  if (!ok || std::rename((path_ + ".partial").c_str(), path_.c_str()) != 0) {
    spdlog::error("recording: {}", drivers::errno_message("cannot finish", path_, errno));
  }
}

nlohmann::json SessionRecorder::status() const {
  return {{"path", path_},
          {"records", records_.load()},
          {"bytes", bytes_.load()},
          {"lost", lost_.load()},
          {"queued", small_.size_approx()}};
}

}  // namespace yawscan::daemon
