// A point-stream client over TCP (docs/protocols.md "Point stream"): connects, reads the hello,
// subscribes, then hands out decoded messages. Used by `yawscanctl record`, `stream stats`, the
// load tool and the tests.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/stream/stream_messages.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers::stream {

struct Endpoint {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::string to_string() const;  // HOST:PORT ([v6]:PORT)
};

// "HOST:PORT", "[v6]:PORT" or ":PORT" (loopback).
core::Expected<Endpoint> parse_endpoint(const std::string& text);

struct ClientOptions {
  Endpoint server;
  Subscribe subscribe;
  std::chrono::milliseconds timeout{5000};  // connect + hello
  int receive_buffer_bytes = 0;             // SO_RCVBUF; 0: the kernel's default
};

class StreamClient {
 public:
  // Connects, waits for the hello (refusing another major version) and subscribes.
  static core::Expected<StreamClient> connect(const ClientOptions& options);

  // The next message, waiting up to `timeout`: nullopt when none came in time. A message's views
  // stay valid until the next call. The server closing the connection is an error (kIo), as is
  // a broken stream (kParse); an Error message from the server is returned like any other.
  core::Expected<std::optional<Decoded>> next(std::chrono::milliseconds timeout);

  // Changes the subscription (the server answers with data in the new view).
  core::Expected<void> subscribe(const Subscribe& s);

  Hello hello() const {  // its description a view of description()
    Hello h = hello_;
    h.description = description_;
    return h;
  }
  const std::string& description() const { return description_; }  // the hello's JSON
  std::uint64_t bytes_received() const { return bytes_; }
  int fd() const { return fd_.get(); }

 private:
  StreamClient() = default;
  core::Expected<std::optional<std::span<const std::uint8_t>>> read_message(
      std::chrono::milliseconds timeout);

  UniqueFd fd_;
  MessageFramer framer_;
  Hello hello_;
  std::string description_;
  std::uint64_t bytes_ = 0;
};

}  // namespace yawscan::drivers::stream
