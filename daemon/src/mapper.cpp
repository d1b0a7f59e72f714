// Mapper (see header).
#include "yawscan/daemon/mapper.hpp"

#include "yawscan/drivers/map2d/line_map_files.hpp"

namespace yawscan::daemon {

namespace {

nlohmann::json pose_json(const core::map2d::Pose2& p) {
  return {{"x_m", p.x}, {"y_m", p.y}, {"yaw_rad", p.yaw}};
}

}  // namespace

Mapper::Mapper(const config::YawscanConfig& config)
    : config_(config.map2d),
      source_("yawscand"),
      builder_(map_builder_options(config)),
      virtual_scan_(builder_.options().virtual_scan) {}

Mapper::~Mapper() { stop(); }

void Mapper::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void Mapper::stop() {
  if (!running_.exchange(false)) return;
  queue_cv_.notify_all();
  thread_.join();
  for (;;) {  // what the thread left
    Item item;
    {
      std::lock_guard lock(queue_mutex_);
      if (queue_.empty()) break;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    process(item);
  }
  if (!config_.out_dir.empty() && dirty_) (void)write_files();
}

void Mapper::take(const core::Cloud& cloud) {
  Item item;
  core::map2d::make_virtual_scan(cloud, virtual_scan_, item.scan);
  slam_track(cloud, item.track, item.tilt);
  {
    std::lock_guard lock(queue_mutex_);
    queue_.push_back(std::move(item));
    while (queue_.size() > static_cast<std::size_t>(config_.queue)) {
      queue_.pop_front();
      ++dropped_;
    }
  }
  queue_cv_.notify_one();
}

void Mapper::run() {
  while (running_.load(std::memory_order_acquire)) {
    Item item;
    bool have = false;
    {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait_for(lock, std::chrono::milliseconds(200), [this] {
        return !queue_.empty() || !running_.load(std::memory_order_acquire);
      });
      if (!queue_.empty()) {
        item = std::move(queue_.front());
        queue_.pop_front();
        have = true;
      }
    }
    if (have) process(item);
    const auto now = std::chrono::steady_clock::now();
    if (!config_.out_dir.empty() && config_.write_period_s > 0 && dirty_ &&
        now - last_write_ >= std::chrono::seconds(config_.write_period_s)) {
      (void)write_files();
    }
  }
}

void Mapper::process(Item& item) {
  std::lock_guard lock(map_mutex_);
  last_step_ = builder_.add_scan(item.scan, item.track, item.tilt);
  dirty_ = true;
}

core::Expected<std::vector<std::string>> Mapper::write_files() {
  if (config_.out_dir.empty()) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "map2d.out_dir is not set: the map is not written");
  }
  std::lock_guard lock(map_mutex_);
  drivers::map2d::LineMapMeta meta;
  meta.source = source_;
  meta.virtual_scan = std::string(config::name_of(config::kVirtualScanNames, config_.virtual_scan));
  meta.scans = builder_.scans_added();
  const auto& path = builder_.map().path;
  if (path.size() > 1) {
    meta.duration_s = core::to_seconds(path.back().time - path.front().time);
  }
  auto files = drivers::map2d::write_line_map_files(config_.out_dir, builder_.published(),
                                                    builder_.scans(), meta, {});
  last_write_ = std::chrono::steady_clock::now();
  if (files) {
    ++writes_;
    last_files_ = *files;
    last_error_.clear();
    dirty_ = false;
  } else {
    ++write_failures_;
    last_error_ = files.error().message;
  }
  return files;
}

nlohmann::json Mapper::status() const {
  std::uint64_t queued = 0, dropped = 0;
  {
    std::lock_guard lock(queue_mutex_);
    queued = queue_.size();
    dropped = dropped_;
  }
  std::lock_guard lock(map_mutex_);
  const core::map2d::LineMap& map = builder_.map();
  const std::size_t tentative = builder_.tentative(), objects = builder_.objects();
  nlohmann::json pose = nullptr;
  if (!map.path.empty()) pose = pose_json(map.path.back().estimate);
  return {
      {"virtual_scan",
       std::string(config::name_of(config::kVirtualScanNames, config_.virtual_scan))},
      {"scans", builder_.scans_added()},
      {"queued", queued},
      {"dropped", dropped},
      {"features", map.features.size() - tentative - objects},  // published (confirmed walls)
      {"tentative", tentative},
      {"objects", objects},
      {"observations", map.observations},
      {"matched", map.matched},
      {"added", map.added},
      {"rejected", map.rejected},
      {"replaced", map.replaced},
      {"pose", pose},
      {"last_step",
       {{"scan", last_step_.scan},
        {"points", last_step_.points},
        {"segments", last_step_.segments},
        {"extract_ms", last_step_.extract_ms},
        {"slam_ms", last_step_.slam_ms}}},
      {"max_step_ms", builder_.max_step_ms()},
      {"out_dir", config_.out_dir},
      {"writes", writes_},
      {"write_failures", write_failures_},
      {"last_files", last_files_},
      {"last_error", last_error_.empty() ? nlohmann::json(nullptr) : nlohmann::json(last_error_)}};
}

}  // namespace yawscan::daemon
