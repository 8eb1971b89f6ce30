#include "grasp/annotate/mesh_preparation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <set>

#include "perception/core/error.h"
#include "perception/registration/kd_tree.h"
#include "sim/physics/mass_properties.h"

namespace meshgrasp::grasp {

std::string MeshRepairReport::Summary() const {
  std::string text;
  const auto add = [&](int count, const char* what) {
    if (count > 0) text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(vertices_welded, "coincident vertices welded");
  add(zero_area_triangles, "zero-area triangles dropped");
  add(repeated_triangles, "repeated triangles dropped");
  add(vertices_unused, "unused vertices dropped");
  if (text.empty()) text = "none";
  if (boundary_edges > 0 || non_manifold_edges > 0) {
    text += "; left as they are: " + std::to_string(boundary_edges) + " open boundary edges, " +
            std::to_string(non_manifold_edges) + " non-manifold edges";
  }
  return text;
}

MeshRepairReport RepairMesh(TriangleMesh* mesh, double weld_m, double min_area_m2) {
  MeshRepairReport report;
  const size_t vertices_before = mesh->vertices_O.size();
  const size_t triangles_before = mesh->triangles.size();
  WeldVertices(mesh, weld_m);
  // WeldVertices drops the triangles the weld made degenerate; count them with the zero-area ones.
  report.zero_area_triangles = static_cast<int>(triangles_before - mesh->triangles.size());
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh->triangles.size());
  std::set<std::array<int, 3>> seen;
  for (const Eigen::Vector3i& t : mesh->triangles) {
    const Eigen::Vector3d& a = mesh->vertices_O[t[0]];
    const double area = 0.5 * (mesh->vertices_O[t[1]] - a).cross(mesh->vertices_O[t[2]] - a).norm();
    if (!(area >= min_area_m2)) {
      ++report.zero_area_triangles;
      continue;
    }
    std::array<int, 3> key = {t[0], t[1], t[2]};
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) {
      ++report.repeated_triangles;
      continue;
    }
    kept.push_back(t);
  }
  mesh->triangles = std::move(kept);
  // Compact the vertices, in their order.
  std::vector<int> remap(mesh->vertices_O.size(), -1);
  for (const Eigen::Vector3i& t : mesh->triangles) {
    for (int k = 0; k < 3; ++k) remap[t[k]] = 0;
  }
  std::vector<Eigen::Vector3d> vertices;
  for (size_t i = 0; i < remap.size(); ++i) {
    if (remap[i] == 0) {
      remap[i] = static_cast<int>(vertices.size());
      vertices.push_back(mesh->vertices_O[i]);
    }
  }
  report.vertices_unused = static_cast<int>(mesh->vertices_O.size() - vertices.size());
  for (Eigen::Vector3i& t : mesh->triangles) {
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
  }
  mesh->vertices_O = std::move(vertices);
  report.vertices_welded = static_cast<int>(vertices_before) - report.vertices_unused -
                           static_cast<int>(mesh->vertices_O.size());
  const WatertightReport watertight = CheckWatertight(*mesh);
  report.boundary_edges = watertight.boundary_edges;
  report.non_manifold_edges = watertight.non_manifold_edges;
  return report;
}

TriangleMesh TransformMesh(const TriangleMesh& mesh_S, const Eigen::Isometry3d& X_TS) {
  TriangleMesh mesh = mesh_S;
  for (Eigen::Vector3d& v : mesh.vertices_O) v = X_TS * v;
  return mesh;
}

ObjectFrameChoice ChooseObjectFrame(const TriangleMesh& mesh_S, const Eigen::Vector3d& p_SC,
                                    const std::vector<StablePose>& poses_S,
                                    const Symmetry& symmetry_S, bool use_most_stable) {
  MESHGRASP_DEMAND(!poses_S.empty());
  ObjectFrameChoice choice;
  choice.rule = "its most probable resting face";
  const double near = std::cos(10.0 * M_PI / 180.0);
  const auto file_bottom = [&](const StablePose& pose) {
    return pose.down_O.dot(-Eigen::Vector3d::UnitZ()) > near && pose.probability >= 0.01;
  };
  if (!use_most_stable) {
    int chosen = -1;
    if (symmetry_S.type == Symmetry::Type::kContinuous) {
      for (size_t i = 0; i < poses_S.size(); ++i) {
        if (std::abs(poses_S[i].down_O.dot(symmetry_S.axis_O)) < near) continue;
        if (chosen < 0 || file_bottom(poses_S[i])) chosen = static_cast<int>(i);
        if (file_bottom(poses_S[i])) break;
      }
      if (chosen >= 0) choice.rule = "an end of its symmetry axis";
    }
    if (chosen < 0) {
      for (size_t i = 0; i < poses_S.size(); ++i) {
        if (file_bottom(poses_S[i])) {
          chosen = static_cast<int>(i);
          break;
        }
      }
    }
    if (chosen >= 0) {
      choice.base_pose = chosen;
      choice.kept_file_up = file_bottom(poses_S[chosen]);
      if (choice.kept_file_up) choice.rule = "the file's own bottom (it rests stably on it)";
    }
  }
  const Eigen::Vector3d z_S = -poses_S[choice.base_pose].down_O.normalized();
  // The footprint's principal axes: vertices projected on the base plane.
  const Eigen::Vector3d u = z_S.unitOrthogonal();
  const Eigen::Vector3d w = z_S.cross(u);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& v : mesh_S.vertices_O) mean += Eigen::Vector2d(u.dot(v), w.dot(v));
  mean /= static_cast<double>(mesh_S.vertices_O.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& v : mesh_S.vertices_O) {
    const Eigen::Vector2d d = Eigen::Vector2d(u.dot(v), w.dot(v)) - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  Eigen::Vector3d file_x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z_S) * z_S;
  if (file_x.norm() < 0.3)
    file_x = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(z_S) * z_S;
  file_x.normalize();
  Eigen::Vector3d x_S = file_x;
  const bool round = std::abs(eigen.eigenvalues()(1) - eigen.eigenvalues()(0)) <
                     0.02 * std::abs(eigen.eigenvalues()(1));
  if (!round) {  // the principal axis (either sign) nearest the file's x
    double best = -1.0;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d axis = eigen.eigenvectors()(0, k) * u + eigen.eigenvectors()(1, k) * w;
      for (double sign : {1.0, -1.0}) {
        if (sign * axis.dot(file_x) > best) {
          best = sign * axis.dot(file_x);
          x_S = sign * axis;
        }
      }
    }
  }
  x_S.normalize();
  Eigen::Matrix3d R_SO;
  R_SO.col(0) = x_S;
  R_SO.col(2) = z_S;
  R_SO.col(1) = z_S.cross(x_S);
  // Origin: below the centre of mass (on the axis of a round object), on the base.
  double base = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& v : mesh_S.vertices_O) base = std::min(base, z_S.dot(v));
  Eigen::Vector3d centre = p_SC;
  if (symmetry_S.type == Symmetry::Type::kContinuous &&
      std::abs(symmetry_S.axis_O.dot(z_S)) > near) {
    centre = symmetry_S.point_O;  // on the axis
  }
  choice.X_SO.linear() = R_SO;
  choice.X_SO.translation() = centre - (z_S.dot(centre) - base) * z_S;
  return choice;
}

std::vector<StablePose> MergeSymmetricPoses(const std::vector<StablePose>& poses,
                                            const Symmetry& symmetry) {
  const double near = std::cos(5.0 * M_PI / 180.0);
  const auto same = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    switch (symmetry.type) {
      case Symmetry::Type::kNone:
        return false;
      case Symmetry::Type::kContinuous: {
        const double ca = a.dot(symmetry.axis_O), cb = b.dot(symmetry.axis_O);
        return std::abs(ca - cb) < 1.0 - near || (symmetry.flip && std::abs(ca + cb) < 1.0 - near);
      }
      case Symmetry::Type::kDiscrete:
        for (const Eigen::Matrix3d& R : symmetry.rotations) {
          if ((R * a).dot(b) > near) return true;
        }
        return false;
    }
    return false;
  };
  std::vector<StablePose> merged;
  for (const StablePose& pose : poses) {
    bool found = false;
    for (StablePose& kept : merged) {
      if (same(kept.down_O, pose.down_O)) {
        kept.probability += pose.probability;
        found = true;
        break;
      }
    }
    if (!found) merged.push_back(pose);
  }
  std::stable_sort(merged.begin(), merged.end(), [](const StablePose& a, const StablePose& b) {
    return a.probability > b.probability;
  });
  return merged;
}

Symmetry TransformSymmetry(const Symmetry& symmetry_S, const Eigen::Isometry3d& X_OS) {
  Symmetry symmetry = symmetry_S;
  symmetry.axis_O = (X_OS.linear() * symmetry_S.axis_O).normalized();
  symmetry.point_O = X_OS * symmetry_S.point_O;
  for (Eigen::Matrix3d& R : symmetry.rotations) {
    R = X_OS.linear() * R * X_OS.linear().transpose();
  }
  if (symmetry.type == Symmetry::Type::kContinuous && std::abs(symmetry.axis_O.z()) > 0.999) {
    // A vertical axis: exactly z_O, through the origin; its point at the centre for a flip.
    symmetry.axis_O = Eigen::Vector3d::UnitZ();
    symmetry.point_O.head<2>().setZero();
    if (!symmetry.flip) symmetry.point_O.z() = 0.0;
  }
  return symmetry;
}

Symmetry DetectSymmetry(const TriangleMesh& mesh_O, const Eigen::Vector3d& p_OC, double tolerance_m,
                        std::uint64_t seed) {
  constexpr int kReference = 30000;
  constexpr int kProbes = 800;
  const std::vector<SurfaceSample> reference = SampleSurfaceUniform(mesh_O, kReference, seed);
  const std::vector<SurfaceSample> probes = SampleSurfaceUniform(mesh_O, kProbes, seed + 1);
  std::vector<Eigen::Vector3f> points;
  points.reserve(reference.size());
  for (const SurfaceSample& s : reference) points.push_back(s.p_O.cast<float>());
  PointKdTree tree;
  tree.Build(points);
  // Samples are about `spacing` apart: a mapped probe must lie within the tolerance of the
  // surface, so within tolerance + spacing of a sample.
  const double spacing = std::sqrt(ComputeSurfaceArea(mesh_O) / kReference);
  const double reach = spacing + tolerance_m;
  const auto maps = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& centre) {
    int misses = 0;
    const int allowed = kProbes / 20;  // 95% must land on the surface
    for (const SurfaceSample& probe : probes) {
      const Eigen::Vector3d q = R * (probe.p_O - centre) + centre;
      int index = -1;
      float squared = 0.0f;
      // Point distance, not point to plane: a scan's triangle normals are too noisy to trust.
      const bool hit =
          tree.Nearest(q.cast<float>(), &index, &squared) && std::sqrt(squared) <= reach;
      if (!hit && ++misses > allowed) return false;
    }
    return true;
  };
  std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitZ()};
  const sim::MeshMassProperties mass = sim::ComputeMeshMassProperties(mesh_O);
  if (mass.volume_m3 > 0.0) {
    const sim::PrincipalFrame principal = sim::ComputePrincipalFrame(mass);
    for (int k = 0; k < 3; ++k) axes.push_back(principal.X_OB.linear().col(k));
  }
  Symmetry symmetry;
  for (const Eigen::Vector3d& axis : axes) {
    bool continuous = true;
    for (double degrees : {29.0, 73.0, 137.0, 199.0}) {
      if (!maps(Eigen::AngleAxisd(degrees * M_PI / 180.0, axis).toRotationMatrix(), p_OC)) {
        continuous = false;
        break;
      }
    }
    if (!continuous) continue;
    symmetry.type = Symmetry::Type::kContinuous;
    symmetry.axis_O = axis.normalized();
    symmetry.point_O = p_OC;  // the axis through the centre of mass
    symmetry.flip = maps(symmetry.FlipRotation(), p_OC);
    return symmetry;
  }
  std::vector<Eigen::Matrix3d> rotations;
  for (const Eigen::Vector3d& axis : axes) {
    for (double angle : {M_PI, M_PI / 2, -M_PI / 2}) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      bool known = false;
      for (const Eigen::Matrix3d& other : rotations) known |= (other - R).norm() < 1e-3;
      if (!known && maps(R, p_OC)) rotations.push_back(R);
    }
  }
  if (!rotations.empty()) {
    symmetry.type = Symmetry::Type::kDiscrete;
    symmetry.point_O = p_OC;
    symmetry.rotations = rotations;
  }
  return symmetry;
}

}  // namespace meshgrasp::grasp
