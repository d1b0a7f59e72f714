// libFuzzer target: the three ground-truth readers (world_mesh.ply, trajectory.csv, people.csv)
// on arbitrary bytes. They may refuse but never crash, hang or leak; every refusal names the
// file and a line, and what they accept can be queried (and the mesh searched).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "yawscan/eval/surface_distance.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace {

template <class T>
void check_refusal(const yawscan::core::Expected<T>& r, const char* name) {
  if (r) return;
  if (r.error().message.rfind(std::string(name) + ":", 0) != 0) std::abort();  // names the file
  if (r.error().code != yawscan::core::ErrorCode::kParse) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace yawscan;
  const std::string text(reinterpret_cast<const char*>(data), size);

  auto mesh = eval::parse_world_mesh_ply(text, "fuzz.ply");
  check_refusal(mesh, "fuzz.ply");
  if (mesh) {
    if (mesh->material.size() != mesh->triangles.size()) std::abort();
    if (mesh->object.size() != mesh->triangles.size()) std::abort();
    eval::SurfaceDistanceConfig config;
    config.max_edge_m = 0.0;  // fuzzed coordinates may be huge: no splitting
    const eval::SurfaceDistance bvh(mesh->triangles, config);
    for (const auto& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.5, -2, 0.3)}) {
      const double d = bvh.distance(p);
      const double want = eval::closest_brute_force(mesh->triangles, p).distance_m;
      if (!(d == want || std::abs(d - want) <= 1e-9 * (1.0 + std::abs(want)))) std::abort();
    }
  }

  auto trajectory = eval::parse_trajectory_csv(text, "fuzz.csv");
  check_refusal(trajectory, "fuzz.csv");
  if (trajectory && !trajectory->empty()) {
    const auto& s = trajectory->samples();
    const core::MonoTime mid = s.front().time + (s.back().time - s.front().time) / 2;
    const auto pose = trajectory->base_pose_at(mid);
    if (!pose) std::abort();  // inside the samples there is always a pose
    (void)trajectory->sim_time_at(mid);
  }

  auto people = eval::parse_people_csv(text, "fuzz.csv");
  check_refusal(people, "fuzz.csv");
  if (people) {
    for (std::size_t k = 0; k < people->size(); ++k) {
      (void)people->position_at(k, eval::SimTime(0.5));
    }
  }
  return 0;
}
