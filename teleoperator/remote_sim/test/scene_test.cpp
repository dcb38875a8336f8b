#include <gtest/gtest.h>

#include "common/config/config.hpp"
#include "teleoperator/remote_sim/scene.hpp"
#include "teleoperator/remote_sim/test/sim_test_util.hpp"

namespace tp::remote {
namespace {

using testing::BoxObj;
using testing::TempDir;
using testing::WriteFile;

std::string ErrorOf(const std::string& scene_file) {
  try {
    LoadScene(scene_file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, LoadsThePapersRoomWithItsObjects) {
  const Scene s = LoadScene(testing::SourceRoot() + "/config/scenes/room5x5.yaml");
  EXPECT_EQ(s.name, "room5x5");
  int dynamic = 0, visual = 0;
  for (const SceneObject& o : s.objects) {
    dynamic += o.type == SceneObjectType::kDynamic;
    visual += o.type == SceneObjectType::kVisual;
    EXPECT_FALSE(o.mesh.triangles.empty()) << o.name;
  }
  EXPECT_EQ(dynamic, 2);  // the box and the crate
  EXPECT_EQ(visual, 1);   // the path on the floor
  // The walls bound a 5 m x 5 m room centred on W' with the floor at z = 0.
  for (const SceneObject& o : s.objects) {
    if (o.name != "walls" && o.name != "floor") continue;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& v : o.mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    if (o.name == "floor") {
      EXPECT_DOUBLE_EQ(hi.z(), 0.0);
    } else {
      EXPECT_NEAR(hi.x(), 2.6, 1e-6);  // assimp reads single precision
      EXPECT_NEAR(lo.y(), -2.6, 1e-6);
    }
  }
}

TEST(Scene, MassPropertiesOfABoxMatchTheAnalyticValues) {
  const std::string dir = TempDir("mass");
  WriteFile(dir + "/b.obj", BoxObj({1.0, 2.0, 3.0}, {1.4, 2.3, 3.25}));
  const Mesh mesh = LoadMesh(dir + "/b.obj");
  ASSERT_TRUE(IsClosed(mesh));
  const MassProperties mp = ComputeMassProperties(mesh);
  const double a = 0.4, b = 0.3, c = 0.25, V = a * b * c;
  // Meshes are read in single precision (assimp): relative tolerance 1e-6.
  EXPECT_NEAR(mp.volume, V, 1e-6 * V);
  EXPECT_LT((mp.com - Eigen::Vector3d(1.2, 2.15, 3.125)).norm(), 1e-6);
  EXPECT_NEAR(mp.inertia(0, 0), V * (b * b + c * c) / 12, 1e-6 * V * (b * b + c * c) / 12);
  EXPECT_NEAR(mp.inertia(1, 1), V * (a * a + c * c) / 12, 1e-6 * V * (a * a + c * c) / 12);
  EXPECT_NEAR(mp.inertia(2, 2), V * (a * a + b * b) / 12, 1e-6 * V * (a * a + b * b) / 12);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-10);
}

TEST(Scene, MeshScaleAndPoseAreApplied) {
  const std::string dir = TempDir("scale");
  WriteFile(dir + "/b.obj", BoxObj({-1, -1, -1}, {1, 1, 1}));
  WriteFile(dir + "/s.yaml",
            "objects:\n  - {name: b, mesh: b.obj, type: dynamic, mass_kg: 2, scale: 0.1, "
            "xyz: [1, 2, 3], rpy_deg: [0, 0, 90]}\n");
  const Scene s = LoadScene(dir + "/s.yaml");
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_NEAR(ComputeMassProperties(s.objects[0].mesh).volume, 0.008, 1e-12);
  EXPECT_TRUE(s.objects[0].X_WO.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((s.objects[0].X_WO.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(s.objects[0].mass_kg, 2.0);
}

TEST(Scene, MissingMeshIsAnErrorNamingTheFile) {
  const std::string dir = TempDir("missing");
  WriteFile(dir + "/s.yaml", "objects:\n  - {name: table, mesh: meshes/nope.obj}\n");
  const std::string e = ErrorOf(dir + "/s.yaml");
  EXPECT_NE(e.find("meshes/nope.obj"), std::string::npos) << e;
  EXPECT_NE(e.find("objects[0].mesh"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST(Scene, UnreadableMeshIsAnErrorNamingTheFile) {
  const std::string dir = TempDir("bad");
  WriteFile(dir + "/bad.stl", "solid x\n this is not an stl file at all\n");
  WriteFile(dir + "/empty.obj", "# nothing here\n");
  WriteFile(dir + "/s1.yaml", "objects:\n  - {name: a, mesh: bad.stl}\n");
  WriteFile(dir + "/s2.yaml", "objects:\n  - {name: a, mesh: empty.obj}\n");
  for (const char* f : {"/s1.yaml", "/s2.yaml"}) {
    const std::string e = ErrorOf(dir + f);
    EXPECT_NE(e.find(std::string(f) == "/s1.yaml" ? "bad.stl" : "empty.obj"), std::string::npos) << e;
  }
}

TEST(Scene, DynamicMeshesMustBeClosedAndOutwardOriented) {
  const std::string dir = TempDir("open");
  WriteFile(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string inside_out = BoxObj({0, 0, 0}, {1, 1, 1});
  for (size_t i = inside_out.find("f "); i != std::string::npos; i = inside_out.find("f ", i + 1)) {
    const size_t end = inside_out.find('\n', i);
    std::istringstream in(inside_out.substr(i + 2, end - i - 2));
    int a, b, c;
    in >> a >> b >> c;
    inside_out.replace(i, end - i, "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b));
  }
  WriteFile(dir + "/inv.obj", inside_out);
  WriteFile(dir + "/s1.yaml", "objects:\n  - {name: a, mesh: tri.obj, type: dynamic, mass_kg: 1}\n");
  WriteFile(dir + "/s2.yaml", "objects:\n  - {name: a, mesh: inv.obj, type: dynamic, mass_kg: 1}\n");
  WriteFile(dir + "/s3.yaml", "objects:\n  - {name: a, mesh: tri.obj, type: static}\n");
  EXPECT_NE(ErrorOf(dir + "/s1.yaml").find("not a closed"), std::string::npos);
  EXPECT_NE(ErrorOf(dir + "/s2.yaml").find("no positive volume"), std::string::npos);
  EXPECT_EQ(ErrorOf(dir + "/s3.yaml"), "");  // static meshes may be open
}

TEST(Scene, RejectsUnknownKeysMissingMassAndDuplicateNames) {
  const std::string dir = TempDir("keys");
  WriteFile(dir + "/b.obj", BoxObj({0, 0, 0}, {1, 1, 1}));
  WriteFile(dir + "/s1.yaml", "objects:\n  - {name: a, mesh: b.obj, colour: red}\n");
  WriteFile(dir + "/s2.yaml", "objects:\n  - {name: a, mesh: b.obj, type: dynamic}\n");
  WriteFile(dir + "/s3.yaml", "objects:\n  - {name: a, mesh: b.obj}\n  - {name: a, mesh: b.obj}\n");
  WriteFile(dir + "/s4.yaml", "objects:\n  - {name: a, mesh: b.obj, mass_kg: 3}\n");
  EXPECT_NE(ErrorOf(dir + "/s1.yaml").find("objects[0].colour"), std::string::npos);
  EXPECT_NE(ErrorOf(dir + "/s2.yaml").find("objects[0].mass_kg"), std::string::npos);
  EXPECT_NE(ErrorOf(dir + "/s3.yaml").find("used twice"), std::string::npos);
  EXPECT_NE(ErrorOf(dir + "/s4.yaml").find("only dynamic objects"), std::string::npos);
}

}  // namespace
}  // namespace tp::remote
