#include "teleoperator/remote_sim/scene.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/robot_model.hpp"

namespace tp::remote {
namespace {

void CollectNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
                 double scale, Mesh* out) {
  const aiMatrix4x4 X = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int offset = static_cast<int>(out->vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = X * mesh->mVertices[v];
      out->vertices.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out->triangles.push_back({offset + static_cast<int>(face.mIndices[0]),
                                offset + static_cast<int>(face.mIndices[1]),
                                offset + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) CollectNode(scene, node->mChildren[c], X, scale, out);
}

Eigen::Matrix3d RpyDeg(const std::vector<double>& rpy) {
  const double k = M_PI / 180;
  return (Eigen::AngleAxisd(rpy[2] * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy[1] * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0] * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

Mesh LoadMesh(const std::string& path, double scale) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("mesh file '" + path + "' does not exist");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw std::runtime_error("mesh file '" + path + "' could not be read: " +
                             importer.GetErrorString());
  Mesh mesh;
  CollectNode(scene, scene->mRootNode, aiMatrix4x4(), scale, &mesh);
  if (mesh.triangles.empty())
    throw std::runtime_error("mesh file '" + path + "' contains no triangles");
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) throw std::runtime_error("mesh file '" + path + "' has non-finite vertices");
  // Weld vertices that coincide across sub-meshes so closedness can be judged on the whole mesh.
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Eigen::Vector3d> welded;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const std::array<double, 3> key{mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z()};
    auto [it, inserted] = index.emplace(key, static_cast<int>(welded.size()));
    if (inserted) welded.push_back(mesh.vertices[i]);
    remap[i] = it->second;
  }
  mesh.vertices = std::move(welded);
  for (auto& t : mesh.triangles)
    for (int& i : t) i = remap[i];
  return mesh;
}

bool IsClosed(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({edge.second, edge.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return !directed.empty();
}

MassProperties ComputeMassProperties(const Mesh& mesh) {
  // Sum of signed tetrahedra (origin, a, b, c): volume det/6, centroid (a+b+c)/4, second moment
  // integral of x x^T = det/120 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
  MassProperties mp;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double det = a.dot(b.cross(c));
    const Eigen::Vector3d s = a + b + c;
    mp.volume += det / 6.0;
    first += det / 24.0 * s;
    C += det / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (mp.volume <= 0) return mp;
  mp.com = first / mp.volume;
  const Eigen::Matrix3d C_com = C - mp.volume * mp.com * mp.com.transpose();
  mp.inertia = C_com.trace() * Eigen::Matrix3d::Identity() - C_com;
  return mp;
}

Scene LoadScene(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  Scene scene;
  scene.file = path;
  scene.name = root.Get<std::string>("name", std::filesystem::path(path).stem().string());
  const std::vector<ConfigNode> objects = root.Children("objects");
  if (objects.empty()) root.Fail("objects", "a scene needs at least one object");
  std::set<std::string> names;
  for (size_t i = 0; i < objects.size(); ++i) {
    const ConfigNode& n = objects[i];
    SceneObject o;
    o.name = n.Require<std::string>("name");
    if (o.name.empty() || o.name.size() > 32) n.Fail("name", "must have 1..32 characters");
    if (!names.insert(o.name).second) n.Fail("name", "'" + o.name + "' is used twice");
    const std::string type = n.GetChoice("type", "static", {"static", "dynamic", "visual"});
    o.type = type == "static"    ? SceneObjectType::kStatic
             : type == "dynamic" ? SceneObjectType::kDynamic
                                 : SceneObjectType::kVisual;
    const std::vector<double> xyz = n.GetList("xyz", {0, 0, 0}, 3, Range{-1000, 1000});
    const std::vector<double> rpy = n.GetList("rpy_deg", {0, 0, 0}, 3, Range{-720, 720});
    o.X_WO.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    o.X_WO.linear() = RpyDeg(rpy);
    const double scale = n.Get("scale", 1.0, Range{1e-6, 1e6});
    o.friction = n.Get("friction", o.friction, Range{0.0, 10.0});
    o.restitution = n.Get("restitution", o.restitution, Range{0.0, 1.0});
    if (o.type == SceneObjectType::kDynamic) {
      o.mass_kg = n.Require<double>("mass_kg", Range{1e-3, 1e4});
    } else if (n.Has("mass_kg")) {
      n.Fail("mass_kg", "only dynamic objects have a mass (type: " + type + ")");
    }
    o.mesh_file = ResolveConfigPath(root, n.Require<std::string>("mesh"));
    try {
      o.mesh = LoadMesh(o.mesh_file, scale);
    } catch (const std::exception& e) {
      n.Fail("mesh", std::string(e.what()) + " (fix the path or the file)");
    }
    if (o.type == SceneObjectType::kDynamic) {
      if (!IsClosed(o.mesh))
        n.Fail("mesh", "dynamic object '" + o.name + "': mesh file '" + o.mesh_file +
                           "' is not a closed, consistently oriented surface (needed for its "
                           "volume and inertia)");
      if (ComputeMassProperties(o.mesh).volume <= 1e-9)
        n.Fail("mesh", "dynamic object '" + o.name + "': mesh file '" + o.mesh_file +
                           "' has no positive volume (faces inside out?)");
    }
    scene.objects.push_back(std::move(o));
  }
  root.CheckAllKeysUsed();
  return scene;
}

}  // namespace tp::remote
