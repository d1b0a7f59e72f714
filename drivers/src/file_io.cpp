// Whole-file reads and atomic replacement (see header).
#include "yawscan/drivers/file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers {

using core::ErrorCode;

std::string errno_message(std::string_view what, const std::string& path, int err) {
  return std::string(what) + " " + path + ": " + std::strerror(err);
}

namespace {

ErrorCode code_for(int err) {
  switch (err) {
    case ENOENT:
      return ErrorCode::kNotFound;
    case EACCES:
    case EPERM:
      return ErrorCode::kPermission;
    default:
      return ErrorCode::kIo;
  }
}

core::Expected<void> write_all(int fd, std::string_view data, const std::string& path) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return core::make_error(code_for(errno), errno_message("cannot write", path, errno));
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  return {};
}

}  // namespace

core::Expected<std::string> read_file(const std::string& path) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!fd.valid())
    return core::make_error(code_for(errno), errno_message("cannot open", path, errno));
  std::string out;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      return core::make_error(code_for(errno), errno_message("cannot read", path, errno));
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

core::Expected<void> write_file_atomic(const std::string& path, std::string_view contents,
                                       mode_t mode) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  struct stat existing {};
  if (::stat(path.c_str(), &existing) == 0) mode = existing.st_mode & 07777;

  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  UniqueFd fd(::mkostemp(tmpl.data(), O_CLOEXEC));
  if (!fd.valid()) {
    return core::make_error(
        code_for(errno), errno_message("cannot create a temporary file in", dir.string(), errno));
  }
  auto fail = [&](const core::Error& e) {
    ::unlink(tmpl.c_str());
    return tl::unexpected<core::Error>(e);
  };
  if (auto ok = write_all(fd.get(), contents, tmpl); !ok) return fail(ok.error());
  if (::fchmod(fd.get(), mode) != 0 || ::fsync(fd.get()) != 0) {
    return fail({code_for(errno), errno_message("cannot finish", tmpl, errno)});
  }
  fd.reset();
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    return fail({code_for(errno), errno_message("cannot rename into", path, errno)});
  }
  // Make the rename itself durable.
  UniqueFd dfd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dfd.valid()) ::fsync(dfd.get());
  return {};
}

}  // namespace yawscan::drivers
