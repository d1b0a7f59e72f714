// libFuzzer target: the session recording reader on arbitrary bytes. Records or a clear error,
// never a crash; every record read lies inside the input; re-encoding a record reproduces it.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "yawscan/daemon/session_format.hpp"

using namespace yawscan::daemon;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto reader = SessionReader::open(bytes);
  if (!reader) return 0;
  SessionRecord record;
  for (;;) {
    const std::size_t at = reader->offset();
    auto more = reader->next(record);
    if (!more || !*more) break;
    if (reader->offset() > size || reader->offset() <= at) std::abort();
    // A record read back re-encodes to the bytes it came from.
    std::string again;
    encode_session_record(record, again);
    if (again != bytes.substr(at, reader->offset() - at)) std::abort();
  }
  return 0;
}
