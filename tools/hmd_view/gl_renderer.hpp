#pragma once
// Off-screen OpenGL rendering of triangle meshes through EGL without a window system
// (EGL_MESA_platform_surfaceless; on a machine without a GPU Mesa's llvmpipe rasterises on the
// CPU). One context per renderer, current on the thread that created it: create, upload and render
// on one thread. The image is read back into an OpenCV BGR image, which a window shows, a video
// writer encodes and a test inspects: one path for every use.
//
// Camera model (pinhole, the frame C of OpenCV: x right, y down, z along the optical axis):
//   u = fx X/Z + cx,  v = fy Y/Z + cy,  fx = fy = (width / 2) / tan(fov_h / 2),  (cx, cy) = (width, height) / 2
// in continuous pixel coordinates (pixel (i, j) covers [i, i + 1) x [j, j + 1)).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace tp::hmd {

// Flat-shaded triangles: three vertices per triangle, counter-clockwise seen from outside [m].
using TriangleSoup = std::vector<Eigen::Vector3f>;

struct CameraModel {
  int width = 1280, height = 1024;  // [px]
  double fov_h_deg = 90;            // horizontal field of view, in (1, 170)
  double near_m = 0.03, far_m = 50;  // clip planes
  double fx() const;                // focal length [px]
  // Pixel coordinates of a point given in C; NaN when it is not in front of the camera.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const;
};

struct DrawItem {
  int mesh = -1;                                          // from GlRenderer::AddMesh
  Eigen::Matrix4d X_WM = Eigen::Matrix4d::Identity();     // mesh vertices to world (may scale)
  Eigen::Vector3f rgb = Eigen::Vector3f(0.7f, 0.7f, 0.7f);  // diffuse colour, 0..1
};

class GlRenderer {
 public:
  // Creates the EGL display, an OpenGL 3.3 core context and a framebuffer of the camera's size.
  // Throws std::runtime_error naming what failed and what to install or set.
  explicit GlRenderer(const CameraModel& camera);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Uploads a mesh; returns its id. Throws std::invalid_argument when the soup is not whole triangles.
  int AddMesh(const TriangleSoup& triangles);
  // Renders the items from the camera at X_WC (frame C as in CameraModel) into image() and returns
  // it (BGR, 8 bit, top row first). Items with an unknown mesh id are skipped.
  const cv::Mat& Render(const Eigen::Isometry3d& X_WC, const std::vector<DrawItem>& items,
                        const Eigen::Vector3f& sky_rgb);
  const cv::Mat& image() const { return image_; }
  const CameraModel& camera() const { return camera_; }
  // "OpenGL 4.5 (Core Profile) Mesa ... / llvmpipe ...": what renders.
  const std::string& description() const { return description_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraModel camera_;
  cv::Mat image_, rgba_;
  std::string description_;
};

// Unit shapes for robot parts: a cube of edge 1 centred at the origin, a sphere of radius 1.
TriangleSoup UnitCube();
TriangleSoup UnitSphere(int slices = 24, int stacks = 16);

}  // namespace tp::hmd
