// A reconstruction run on disk (docs/formats.md "Reconstruction run"): the registered model
// (clouds/scanNNN.ply and 3DTK's scanNNN.3d + .pose, world frame), the maps as pictures like
// paper 000's Fig. 7 (maps/grid.png and .svg: the merged mobility grid, the topological map's
// nodes and trees, the path; maps/hex_mapNNN.png: each scan's layered hexahedral map), run.json
// (per scan: true, odometry and registered pose, the decision, the registration; totals) and
// ground_truth/ (world_mesh.ply, scan_poses.csv: the true pose of every scan). Every file atomic.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/core/error.hpp"
#include "yawscan/core/reconstruct/reconstruction.hpp"
#include "yawscan/sim/reconstruct_run.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim {

// Pixels (RGB, row 0 at the top = the largest y) of the mobility grid with the topological map
// and the driven path drawn in; `scale` pixels per cell.
struct Picture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};
Picture grid_picture(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run,
                     int scale = 2);
Picture hex_map_picture(const core::reconstruct::HexMap& map);
std::string grid_svg(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run);

nlohmann::json run_json(const core::reconstruct::Reconstruction& loop, const ReconstructRun& run,
                        const std::string& world, double wall_time_s);
// ground_truth/scan_poses.csv: scan,t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad.
std::string scan_poses_csv(const ReconstructRun& run);

core::Expected<void> write_reconstruction(const std::string& dir,
                                          const core::reconstruct::Reconstruction& loop,
                                          const ReconstructRun& run, const world::World& world,
                                          const std::vector<Picture>& hex_maps, double wall_time_s);

}  // namespace yawscan::sim
