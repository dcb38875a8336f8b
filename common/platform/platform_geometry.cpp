#include "common/platform/platform_geometry.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace tp {

WheelGeometry LoadWheelGeometry(const ConfigNode& wheels) {
  WheelGeometry g;
  const char* names[kPlatformWheels] = {"fl", "fr", "rl", "rr"};
  const ConfigNode pos = wheels.Child("positions");
  for (int i = 0; i < kPlatformWheels; ++i) {
    const auto p = pos.GetList(names[i], {g.p_PW[i].x(), g.p_PW[i].y()}, 2, Range{-2.0, 2.0});
    g.p_PW[i] = Eigen::Vector2d(p[0], p[1]);
    if (g.p_PW[i].norm() < 0.05) {
      pos.Fail(names[i], "wheel closer than 5 cm to the platform centre");
    }
    for (int j = 0; j < i; ++j) {
      if ((g.p_PW[i] - g.p_PW[j]).norm() < 0.05) {
        pos.Fail(names[i], std::string("wheel within 5 cm of wheel ") + names[j]);
      }
    }
  }
  // Range limits match the CAN protocol (|angle| <= pi, |speed| <= 5 m/s, docs/can_protocol.md).
  g.steer_angle_max = wheels.Get("steer_angle_max", g.steer_angle_max, Range{1.7, M_PI});
  g.steer_rate_max = wheels.Get("steer_rate_max", g.steer_rate_max, Range{0.1, 20.0});
  g.steer_accel_max = wheels.Get("steer_accel_max", g.steer_accel_max, Range{0.5, 500.0});
  g.speed_max = wheels.Get("speed_max", g.speed_max, Range{0.1, 5.0});
  g.accel_max = wheels.Get("accel_max", g.accel_max, Range{0.1, 50.0});
  g.encoder_counts_per_m =
      wheels.Get("encoder_counts_per_m", g.encoder_counts_per_m, Range{10.0, 1e7});
  return g;
}

WheelGeometry LoadWheelGeometryFile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  const ConfigNode wheels = root.Child("wheels");
  WheelGeometry g = LoadWheelGeometry(wheels);
  wheels.CheckAllKeysUsed();
  return g;
}

std::string ResolveConfigPath(const ConfigNode& node, const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  const fs::path origin(node.file());
  std::error_code ec;
  if (fs::is_regular_file(origin, ec)) return (origin.parent_path() / path).string();
  if (const char* root = std::getenv("TP_ROOT")) return (fs::path(root) / "config" / path).string();
  return path;
}

}  // namespace tp
