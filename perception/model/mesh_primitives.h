#pragma once
// Closed, outward-oriented triangle meshes from parameters, with a label per triangle so that
// grasp regions can be named on the faces that make them.

#include <Eigen/Core>
#include <vector>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp {

struct LabelledMesh {
  TriangleMesh mesh;
  std::vector<int> labels;  ///< one per triangle

  /// Appends `part`, keeping its labels.
  void Append(const LabelledMesh& part);
  /// Triangle indices whose label is `label`, ascending.
  std::vector<int> TrianglesWithLabel(int label) const;
};

/// A profile point of a surface of revolution: radius and height in metres.
struct ProfilePoint {
  double r_m = 0.0;
  double z_m = 0.0;
};

/// Revolves a profile about the z axis. The profile runs from a point on the axis (r = 0) to
/// another point on the axis, tracing the solid's cross-section boundary so that the solid lies
/// on its left (outward = the profile's right, i.e. going up the outside wall); `segment_labels`
/// labels the segment from point i to i + 1. Interior points must have r > 0.
LabelledMesh RevolveProfile(const std::vector<ProfilePoint>& profile,
                            const std::vector<int>& segment_labels, int angular_segments);

/// Splits every profile segment longer than `max_length_m` into equal pieces (labels follow).
void RefineProfile(double max_length_m, std::vector<ProfilePoint>* profile,
                   std::vector<int>* segment_labels);

/// A closed tube of circular cross-section `radius_m` swept along a polyline `centerline` lying
/// in a plane perpendicular to `binormal`, capped with flat discs at both ends. `tube_label`
/// labels the wall, `cap_label` the discs.
LabelledMesh SweepTube(const std::vector<Eigen::Vector3d>& centerline,
                       const Eigen::Vector3d& binormal, double radius_m, int sides, int tube_label,
                       int cap_label);

/// An axis-aligned box centred at `center`, each face a grid of cells no larger than
/// `cell_m`, welded into one closed mesh. Labels per face: 0 -x, 1 +x, 2 -y, 3 +y, 4 -z, 5 +z.
LabelledMesh GridBox(const Eigen::Vector3d& size_m, const Eigen::Vector3d& center_m, double cell_m);

/// A unit icosahedron subdivided `levels` times (20 * 4^levels triangles), vertices on the sphere,
/// scaled by `radii` per axis (an ellipsoid; equal radii give a sphere). Closed, outward.
TriangleMesh Icosphere(const Eigen::Vector3d& radii, int levels);

/// Flips every triangle of the mesh if its signed volume is negative.
void OrientOutward(TriangleMesh* mesh);

}  // namespace meshgrasp
