// libFuzzer target: the control socket's line framer and request parser on arbitrary bytes.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "yawscan/daemon/control_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace yawscan::daemon;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  LineFramer framer;
  // Feed in uneven chunks, as a socket would deliver them.
  std::size_t pos = 0, chunk = 1;
  std::string line;
  while (pos < bytes.size()) {
    const std::string_view piece = bytes.substr(pos, chunk);
    pos += piece.size();
    chunk = chunk * 3 % 17 + 1;
    if (!framer.feed(piece)) return 0;
    while (framer.next(line)) {
      if (line.find('\n') != std::string::npos) std::abort();
      auto request = parse_control_request(line);
      if (request && !(*request)["cmd"].is_string()) std::abort();
    }
  }
  return 0;
}
