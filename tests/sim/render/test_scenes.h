#pragma once
// Small scenes for the renderer's tests: intrinsics and meshes whose images are known exactly.

#include <Eigen/Core>

#include "perception/frame/camera.h"
#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim::render_test {

// Off-centre, non-square intrinsics so that a swapped axis or a half-pixel shift shows up.
inline CameraIntrinsics TestIntrinsics() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 500.0;
  k.fy_px = 520.0;
  k.cx_px = 310.25;
  k.cy_px = 250.75;
  return k;
}

// Rectangle in the plane z = 0 of its frame, centred, normal +z, two triangles (0: lower-right
// half below the diagonal from (-x,-y) to (+x,+y), 1: the upper-left half).
inline TriangleMesh Rectangle(double size_x, double size_y) {
  const double hx = size_x / 2.0;
  const double hy = size_y / 2.0;
  TriangleMesh mesh;
  mesh.vertices_O = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// Axis-aligned box centred on its frame, outward counter-clockwise faces in the order
// -x, +x, -y, +y, -z, +z (two triangles each).
inline TriangleMesh Box(const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = size / 2.0;
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_O.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                 (i & 4) ? h.z() : -h.z());
  }
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return mesh;
}

}  // namespace meshgrasp::sim::render_test
