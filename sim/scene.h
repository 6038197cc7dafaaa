// The simulated building: a triangle mesh with one material per face, procedural albedo and
// 905 nm reflectivity textures, ceiling lights, and the room layout that the robot's path and
// the station placement use. Built in a "building" frame (floor at z = 0, axis-aligned walls);
// the simulator moves it into the map frame once the start pose is known.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hm::sim {

// What a surface looks like to the camera (visible) and to the LiDAR (905 nm). The two are
// independent on purpose: the paper's mutual-information calibration fails where they disagree.
struct Material {
  std::string name;
  Eigen::Vector3d albedo = Eigen::Vector3d::Constant(0.5);  // visible RGB reflectance [0, 1]
  double nir = 0.5;           // diffuse reflectance at 905 nm [0, 1] (Lambertian)
  bool retro = false;         // retro-reflective: returns > 150 at any incidence
  double dropout = 0.0;       // probability that a return is lost (specular surfaces) [0, 1]
  int texture = 0;            // 0 none, 1 checker tiles, 2 poster stripes, 3 speckle paint
  double texture_m = 0.5;     // texture period [m]
  double nir_contrast = 0.0;  // how much of the visible texture the NIR sees [0, 1]
};

// An axis-aligned room (building frame) with one door in its wall towards the corridor.
struct Room {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // interior footprint [m]
  double door_x = 0;                      // door centre along x [m]
  double door_wall_y = 0;                 // y of the wall holding the door [m]
  int inward = 1;                         // +1: room interior is at y > door_wall_y
};

struct SceneOptions {
  int rooms_per_side;       // rooms on each side of the corridor; 0 = one room only
  double room_width_m;      // room size along the corridor (x) [m]
  double room_depth_m;      // room size across the corridor (y) [m]
  double corridor_width_m;  // [m]
  double height_m;          // floor to ceiling [m]
  double wall_thickness_m;  // [m]
  double door_width_m;      // [m]
  double door_height_m;     // [m]
  bool furniture;           // boxes, a column and a ramp in each room
  int posters;              // colour-block posters per room (0–2; with furniture) [-]
};

struct Scene {
  std::vector<Eigen::Vector3d> vertices;  // [m]
  std::vector<Eigen::Vector3i> faces;     // vertex indices, counter-clockwise seen from outside
  std::vector<int> face_material;         // index into materials, one per face
  std::vector<Material> materials;
  std::vector<Eigen::Vector3d> lights;  // point lights at the ceiling [m]
  std::vector<Room> rooms;
  double corridor_x0 = 0, corridor_x1 = 0;  // corridor extent along x [m] (empty when equal)
  double corridor_y0 = 0, corridor_y1 = 0;  // corridor extent along y [m]
  double height_m = 3;                      // [m]

  int MaterialIndex(const std::string& name) const;  // -1 when absent
  // Visible albedo at a surface point of a face (procedural texture in building coordinates,
  // which is why the simulator keeps `texture_from_frame`).
  Eigen::Vector3d Albedo(int face, const Eigen::Vector3d& p) const;
  // 905 nm diffuse reflectance at a surface point [0, 1].
  double Nir(int face, const Eigen::Vector3d& p) const;
  Eigen::Vector3d FaceNormal(int face) const;
  // Moves the mesh, lights and layout into another frame (map_from_building). Layout boxes
  // stay in building coordinates; `texture_from_frame` keeps textures fixed to the walls.
  void Transform(const Eigen::Isometry3d& new_from_old);
  Eigen::Isometry3d texture_from_frame = Eigen::Isometry3d::Identity();
};

// Builds the building of `o` (see sim/README.md for the layout). Throws std::invalid_argument
// for a layout that cannot be built (e.g. a door wider than a room).
Scene BuildScene(const SceneOptions& o);

}  // namespace hm::sim
