#include "sim/physics/mass_properties.h"

#include <Eigen/Eigenvalues>

namespace meshgrasp::sim {

MeshMassProperties ComputeMeshMassProperties(const TriangleMesh& mesh) {
  // Integrals relative to the box centre, so large offsets do not cancel digits away.
  const Eigen::Vector3d r = ComputeBoundingBox(mesh).Center();
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // ∫ x dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ x xᵀ dV
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_O[t[0]] - r;
    const Eigen::Vector3d b = mesh.vertices_O[t[1]] - r;
    const Eigen::Vector3d c = mesh.vertices_O[t[2]] - r;
    // Tetrahedron (0, a, b, c): ∫ x xᵀ dV = V/20 (a aᵀ + b bᵀ + c cᵀ + s sᵀ), s = a + b + c.
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += (v / 20.0) *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MeshMassProperties mass;
  mass.volume_m3 = volume;
  if (!(volume > 0.0)) return mass;
  const Eigen::Vector3d centroid = first / volume;
  const Eigen::Matrix3d central = second - volume * centroid * centroid.transpose();
  mass.p_OC = centroid + r;
  mass.unit_inertia_O = (central.trace() * Eigen::Matrix3d::Identity() - central) / volume;
  return mass;
}

PrincipalFrame ComputePrincipalFrame(const MeshMassProperties& mass) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(mass.unit_inertia_O);
  Eigen::Matrix3d R_OB = solver.eigenvectors();
  if (R_OB.determinant() < 0.0) R_OB.col(2) = -R_OB.col(2);
  PrincipalFrame frame;
  frame.X_OB.setIdentity();
  frame.X_OB.linear() = R_OB;
  frame.X_OB.translation() = mass.p_OC;
  frame.unit_inertia_B = solver.eigenvalues();
  return frame;
}

Eigen::Vector3d ApproximateCentreOfMass(const TriangleMesh& mesh, bool* solid) {
  const MeshMassProperties mass = ComputeMeshMassProperties(mesh);
  const bool closed = mass.volume_m3 > 0.0 && CheckWatertight(mesh).watertight;
  if (solid != nullptr) *solid = closed;
  if (closed) return mass.p_OC;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
    const Eigen::Vector3d& b = mesh.vertices_O[t[1]];
    const Eigen::Vector3d& c = mesh.vertices_O[t[2]];
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * (a + b + c) / 3.0;
    area += w;
  }
  return area > 0.0 ? Eigen::Vector3d(sum / area) : ComputeBoundingBox(mesh).Center();
}

}  // namespace meshgrasp::sim
