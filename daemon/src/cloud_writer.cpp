// CloudWriter (see header).
#include "yawscan/daemon/cloud_writer.hpp"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::daemon {

std::vector<core::formats::CloudFormat> cloud_formats(const config::CloudsConfig& clouds) {
  std::vector<core::formats::CloudFormat> out;
  for (const config::CloudFormatName f : clouds.formats) {
    const auto parsed =
        core::formats::parse_cloud_format(config::name_of(config::kCloudFormatNames, f));
    if (parsed) out.push_back(*parsed);
  }
  return out;
}

core::Expected<std::vector<std::string>> write_cloud_files(
    const core::Cloud& cloud, const std::vector<core::formats::CloudFormat>& formats,
    const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return core::make_error(core::ErrorCode::kIo,
                            "cannot create the cloud directory " + dir + ": " + ec.message());
  }
  const std::string stem = fmt::format("{}/scan{:03d}", dir, cloud.index);
  std::vector<std::string> paths;
  for (const core::formats::CloudFormat format : formats) {
    for (const core::formats::EncodedFile& f : core::formats::encode_cloud(cloud, format)) {
      const std::string path = stem + f.extension;
      if (auto w = drivers::write_file_atomic(path, f.bytes); !w) return tl::unexpected(w.error());
      paths.push_back(path);
    }
  }
  return paths;
}

CloudWriter::CloudWriter(const config::CloudsConfig& config, CloudPool& pool)
    : config_(config), formats_(cloud_formats(config)), pool_(pool) {
  latest_.reserve(static_cast<std::size_t>(config.max_points),
                  static_cast<std::size_t>(config.max_lines));
}

CloudWriter::~CloudWriter() { stop(); }

void CloudWriter::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void CloudWriter::stop() {
  if (running_.exchange(false)) thread_.join();
  drain();
}

void CloudWriter::run() {
  while (running_.load(std::memory_order_acquire)) {
    core::Cloud* cloud = pool_.wait_finished(std::chrono::milliseconds(20));
    if (cloud != nullptr) write(cloud);
  }
}

void CloudWriter::drain() {
  while (core::Cloud* cloud = pool_.next_finished()) write(cloud);
}

void CloudWriter::write(core::Cloud* cloud) {
  std::lock_guard lock(write_mutex_);
  if (!config_.out_dir.empty() && !formats_.empty()) {
    const core::MonoTime t0 = drivers::mono_now();
    auto paths = write_cloud_files(*cloud, formats_, config_.out_dir);
    last_write_s_.store(core::to_seconds(drivers::mono_now() - t0), std::memory_order_relaxed);
    std::lock_guard status_lock(status_mutex_);
    if (paths) {
      written_.fetch_add(1, std::memory_order_relaxed);
      points_.fetch_add(cloud->size(), std::memory_order_relaxed);
      last_files_ = *paths;
      last_error_.clear();
      if (config_.keep > 0) {
        kept_.push_back(*paths);
        while (kept_.size() > static_cast<std::size_t>(config_.keep)) {
          for (const std::string& old : kept_.front()) {
            std::error_code ec;
            if (std::filesystem::remove(old, ec)) removed_.fetch_add(1, std::memory_order_relaxed);
          }
          kept_.pop_front();
        }
      }
    } else {
      failed_.fetch_add(1, std::memory_order_relaxed);
      last_error_ = paths.error().message;
    }
  }
  {
    // Copy-assigning vectors within their capacity reuses the storage: no allocation.
    std::lock_guard latest_lock(latest_mutex_);
    latest_ = *cloud;
    has_latest_ = true;
  }
  if (observer_) observer_(*cloud);
  pool_.release(cloud);
}

core::Expected<CloudWriter::Saved> CloudWriter::save_latest(
    const std::string& dir, const std::vector<core::formats::CloudFormat>& formats) {
  std::lock_guard lock(latest_mutex_);
  if (!has_latest_) {
    return core::make_error(core::ErrorCode::kNotFound,
                            "no 3D scan has finished since the pipeline started (one takes a "
                            "drive turn: scanner.pattern, the servo's speed); try again later");
  }
  auto files = write_cloud_files(latest_, formats, dir);
  if (!files) return tl::unexpected(files.error());
  return Saved{std::move(*files), latest_.index, latest_.size()};
}

nlohmann::json CloudWriter::status() const {
  std::lock_guard lock(status_mutex_);
  nlohmann::json formats = nlohmann::json::array();
  for (const auto f : formats_) formats.push_back(std::string(core::formats::to_string(f)));
  return {
      {"out_dir", config_.out_dir},
      {"formats", formats},
      {"written", written_.load()},
      {"failed", failed_.load()},
      {"points", points_.load()},
      {"removed", removed_.load()},
      {"last_files", last_files_},
      {"last_write_s", last_write_s_.load()},
      {"last_error", last_error_.empty() ? nlohmann::json(nullptr) : nlohmann::json(last_error_)}};
}

}  // namespace yawscan::daemon
