// What the point-stream commands share (record, stream stats): the server's address (--host and
// --port, or --stream HOST:PORT), the frame and decimation, connecting, the stop flag that
// SIGINT/SIGTERM set, and a progress line on stderr.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "yawscan/core/time.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"

namespace yawscan::tools {

struct StreamTarget {
  std::string host = "127.0.0.1";
  int port = 5417;     // stream.port's default
  std::string stream;  // HOST:PORT, instead of host and port
  std::string frame = "sensor";
  int decimation = 1;
};

void add_stream_target_options(CLI::App* c, StreamTarget& t);

// The client's options from the arguments; kInvalidArgument for a bad --stream.
core::Expected<drivers::stream::ClientOptions> stream_client_options(const StreamTarget& t);

// SIGINT and SIGTERM set a flag instead of ending the process.
void catch_stop_signals();
bool stop_requested();

// "\r"-updated at most 4 times a second when stderr is a terminal, else one line a second.
class ProgressLine {
 public:
  explicit ProgressLine(core::MonoTime start);
  bool due(core::MonoTime now) const;  // time for another update (the first: after one)
  void show(core::MonoTime now, const std::string& text);
  void end();  // ends a "\r" line

 private:
  bool tty_;
  bool shown_ = false;
  core::MonoTime last_;
};

// Seconds as a time span.
core::Nanos seconds(double s);

}  // namespace yawscan::tools
