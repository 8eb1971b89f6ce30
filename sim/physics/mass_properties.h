#pragma once
// Mass properties of a closed mesh of uniform density, and the rigid body frame they give.
//
// Frames: O is the mesh's object frame; B is the rigid body's frame, whose origin is the mesh's
// centre of mass and whose axes are principal axes of inertia (Bullet wants a diagonal inertia
// tensor in the body frame).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim {

/// Mass properties of a closed mesh of uniform density, by the divergence theorem.
struct MeshMassProperties {
  double volume_m3 = 0.0;
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();  ///< centre of mass in O
  /// Inertia about the centre of mass, axes of O, per kg of mass (m^2).
  Eigen::Matrix3d unit_inertia_O = Eigen::Matrix3d::Zero();
};

/// Requires a closed, outward-oriented mesh (positive volume); otherwise only volume_m3 is set
/// (zero or negative).
MeshMassProperties ComputeMeshMassProperties(const TriangleMesh& mesh);

/// The body frame B of a mesh: its centre of mass and principal axes of inertia.
struct PrincipalFrame {
  Eigen::Isometry3d X_OB = Eigen::Isometry3d::Identity();  ///< right-handed
  /// Principal moments of inertia about B's axes, per kg (m^2), ascending.
  Eigen::Vector3d unit_inertia_B = Eigen::Vector3d::Zero();
};

PrincipalFrame ComputePrincipalFrame(const MeshMassProperties& mass);

/// The centre of mass of a uniform solid bounded by `mesh` where the mesh is watertight with a
/// positive volume (`*solid` set true); else (a scan with holes) the surface's area centroid,
/// which holes move less than the divergence theorem's sums over an open surface.
Eigen::Vector3d ApproximateCentreOfMass(const TriangleMesh& mesh, bool* solid = nullptr);

}  // namespace meshgrasp::sim
