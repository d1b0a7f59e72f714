// Expected failures as values: tl::expected<T, Error>, with a code and a human sentence.
#pragma once

#include <string>
#include <utility>

#include <tl/expected.hpp>

namespace yawscan::core {

enum class ErrorCode {
  kInvalidArgument,  // the caller passed something out of range or malformed
  kParse,            // input bytes or text could not be decoded
  kIo,               // a system call failed (errno is in the message)
  kTimeout,          // nothing arrived in time
  kRefused,          // a device or peer said no
  kNotFound,         // a file, key, device or peer is not there
  kPermission,       // the OS refused for lack of rights
  kUnavailable,      // temporarily unable (ring full, device reopening)
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code;
  std::string message;  // names the thing, the place and, where known, the fix
};

template <class T>
using Expected = tl::expected<T, Error>;

inline tl::unexpected<Error> make_error(ErrorCode code, std::string message) {
  return tl::unexpected<Error>(Error{code, std::move(message)});
}

}  // namespace yawscan::core
