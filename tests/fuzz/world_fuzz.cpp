// libFuzzer target: the world loader on arbitrary bytes. It may refuse but never crash, hang or
// leak; every refusal says where and why, and a world it accepts exports its ground truth.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "yawscan/sim/world/ground_truth_files.hpp"
#include "yawscan/sim/world/world_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace yawscan::sim::world;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto world = load_world_text(text, "fuzz.yaml");
  if (!world) {
    if (world.error().message.rfind("fuzz.yaml", 0) != 0) std::abort();  // names the file
    return 0;
  }
  auto again = load_world_text(text, "fuzz.yaml");
  if (!again || walls_json(*again) != walls_json(*world)) std::abort();  // deterministic
  (void)people_csv(*world, 2.0, 5.0);
  for (std::size_t i = 0; i < world->people.size(); ++i) (void)world->person_at(i, 3.7);
  (void)world->floor_z({1.0, 1.0});
  return 0;
}
