// File helpers for every output the product writes: whole-file reads and atomic writes
// (temporary file in the same directory, fsync, rename, fsync of the directory).
#pragma once

#include <sys/types.h>
#include <string>
#include <string_view>

#include "yawscan/core/error.hpp"

namespace yawscan::drivers {

// Reads a whole file; kNotFound / kPermission / kIo with the path and errno text.
core::Expected<std::string> read_file(const std::string& path);

// Replaces `path` with `contents` atomically: readers see the old file or the new one, never
// a part. `mode` applies to a new file; an existing file keeps its mode.
core::Expected<void> write_file_atomic(const std::string& path, std::string_view contents,
                                       mode_t mode = 0644);

// "<what> <path>: <strerror(errno)>" for error messages.
std::string errno_message(std::string_view what, const std::string& path, int err);

}  // namespace yawscan::drivers
