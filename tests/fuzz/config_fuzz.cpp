// libFuzzer target: the configuration parser and editor on arbitrary bytes. Neither may crash,
// hang or leak; whatever they accept must show and re-load to the same configuration.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "yawscan/config/loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace yawscan::config;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto loaded = load_config_text(text, "fuzz.yaml");
  if (loaded) {
    const std::string shown = to_yaml(*loaded);
    auto again = load_config_text(shown, "shown.yaml");
    if (!again || to_yaml(*again) != shown) std::abort();
  } else {
    for (const auto& d : loaded.error()) {
      if (d.reason.empty()) std::abort();  // every refusal says why
    }
  }
  // The first line as an assignment, applied to the rest.
  const std::size_t nl = text.find('\n');
  if (nl != std::string::npos) {
    (void)apply_assignments(text.substr(nl + 1), "fuzz.yaml", {text.substr(0, nl)});
  }
  return 0;
}
