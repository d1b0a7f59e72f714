// The simulated world: a building as plain data (walls with openings, boxes, cylinders, composed
// furniture, floors at different heights, materials) plus people walking waypoint paths and the
// robot's scripted route. Loaded from YAML (world_loader.hpp, docs/worlds.md); ray cast by
// RayCaster (ray_caster.hpp). Metres and radians; z up, the floor of the start room at z = 0.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace yawscan::sim::world {

struct Material {
  std::string name;
  double reflectivity = 0.5;  // diffuse, 0..1 (white paper ~0.8, black rubber ~0.05)
};

// A door or window cut into a wall: it spans [along_m, along_m + width_m] measured along the wall
// polyline from its first point, and lies within one straight piece of it (the loader checks).
struct Opening {
  double along_m = 0.0;
  double width_m = 0.9;
  double sill_m = 0.0;  // 0: a door
  double head_m = 2.0;  // top of the opening above the wall's base
};

// A wall: a 2D polyline extruded from base_z_m up by height_m, thickness_m thick.
struct Wall {
  std::vector<Eigen::Vector2d> polyline;
  double height_m = 2.5;
  double thickness_m = 0.1;
  double base_z_m = 0.0;
  int material = 0;
  std::vector<Opening> openings;  // measured along the whole polyline
};

// An oriented box: centre of its footprint at (x, y, base z), size (x, y, z), yaw about z.
struct Box {
  Eigen::Vector3d base_center{0, 0, 0};
  Eigen::Vector3d size{1, 1, 1};
  double yaw_rad = 0.0;
  int material = 0;
};

// A cylinder from `start` along `axis` (unit) for `length_m`: pillars (vertical), pipes
// (horizontal, on walls and ceiling).
struct Cylinder {
  Eigen::Vector3d start{0, 0, 0};
  Eigen::Vector3d axis{0, 0, 1};
  double length_m = 1.0;
  double radius_m = 0.1;
  int material = 0;
};

// A region of floor at height z_m (a polygon, counter-clockwise). Where regions overlap the
// later wins; outside every region the floor is at 0. A step is where two regions meet.
struct FloorRegion {
  std::vector<Eigen::Vector2d> polygon;
  double z_m = 0.0;
  int material = 0;
};

// A person walking a waypoint path (a vertical cylinder from the floor), looping or back and forth.
struct Person {
  std::vector<Eigen::Vector2d> path;
  double speed_m_s = 1.2;
  double radius_m = 0.25;
  double height_m = 1.75;
  double start_s = 0.0;  // starts walking at this simulated time
  bool loop = true;      // false: back and forth along the path
  int material = 0;
};

// A point of the robot's scripted route; the robot waits `stop_s` there.
struct RouteWaypoint {
  Eigen::Vector2d xy{0, 0};
  double stop_s = 0.0;
};

struct Route {
  std::vector<RouteWaypoint> waypoints;
  double speed_m_s = 0.4;
  double turn_rad_s = 0.6;
  bool loop = false;
};

struct World {
  std::string name;
  std::vector<Material> materials;  // [0] is always present ("default", 0.5)
  std::vector<Wall> walls;
  std::vector<Box> boxes;  // furniture (tables, shelves) is expanded into boxes
  std::vector<Cylinder> cylinders;
  std::vector<FloorRegion> floors;
  std::optional<double> ceiling_z_m;  // a flat ceiling over everything, if set
  std::vector<Person> people;
  Eigen::Vector3d start{0, 0, 0};  // robot start: x, y, yaw
  Route route;

  double floor_z(const Eigen::Vector2d& xy) const;  // the floor height under a point
  // Where person `i` is at simulated time `t_s` (its footprint centre).
  Eigen::Vector2d person_at(std::size_t i, double t_s) const;
};

}  // namespace yawscan::sim::world
