#pragma once
// The remote environment: a scene file (YAML) listing mesh files with their poses and physical
// properties. Meshes are read with assimp (OBJ, STL, PLY, ...). Format, see teleoperator/README.md:
//
//   name: room5x5
//   objects:
//     - name: table                  # unique, <= 32 characters
//       mesh: meshes/table.obj       # relative to the scene file
//       type: static                 # static | dynamic | visual (drawn only, no collision)
//       xyz: [0.0, -2.2, 0.0]        # pose of the mesh frame in W' [m]
//       rpy_deg: [0, 0, 90]          # roll, pitch, yaw of the mesh frame (R = Rz Ry Rx) [deg]
//       scale: 1.0                   # mesh units to metres
//       friction: 0.8
//       restitution: 0.0
//       mass_kg: 3.0                 # dynamic only (required); uniform density, closed mesh
#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace tp::remote {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;      // in the object (mesh) frame [m]
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

enum class SceneObjectType { kStatic, kDynamic, kVisual };

struct SceneObject {
  std::string name;
  std::string mesh_file;  // resolved path
  SceneObjectType type = SceneObjectType::kStatic;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  // mesh frame O in W'
  double mass_kg = 0.0;
  double friction = 0.8;
  double restitution = 0.0;
  Mesh mesh;  // scaled to metres
};

struct Scene {
  std::string name;
  std::string file;
  std::vector<SceneObject> objects;
};

// Loads a scene file and every mesh it names. Throws ConfigError naming the scene file, the key
// and (for mesh problems) the mesh file: missing or unreadable files, meshes without triangles,
// non-finite vertices, dynamic meshes that are not closed or have no volume.
Scene LoadScene(const std::string& path);

// Reads every triangle of a mesh file (all sub-meshes, node transforms applied), scaled by
// `scale`. Throws std::runtime_error naming the file.
Mesh LoadMesh(const std::string& path, double scale = 1.0);

// Mass properties of a closed, outward-oriented triangle mesh of unit density.
struct MassProperties {
  double volume = 0;                                    // [m^3]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();        // centre of volume in the mesh frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    // about com, per unit density [m^5]
};
MassProperties ComputeMassProperties(const Mesh& mesh);

// True if every edge is shared by exactly two triangles in opposite directions.
bool IsClosed(const Mesh& mesh);

}  // namespace tp::remote
