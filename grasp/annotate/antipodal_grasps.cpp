#include "grasp/annotate/antipodal_grasps.h"

#include <algorithm>
#include <cmath>

#include "perception/core/error.h"
#include "perception/registration/kd_tree.h"

namespace meshgrasp::grasp {
namespace {

constexpr int kCellsAlong = 5;   // pad cells along the approach (gripper z)
constexpr int kCellsAcross = 3;  // and across it (gripper x)

struct RayHit {
  double t = 0.0;
  int triangle = -1;
};

// Every crossing of the ray o + t d (t > t_min) with the mesh (Moeller and Trumbore 1997).
void CastRay(const TriangleMesh& mesh, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
             double t_min, double t_max, std::vector<RayHit>* hits) {
  hits->clear();
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& tri = mesh.triangles[i];
    const Eigen::Vector3d& v0 = mesh.vertices_O[tri[0]];
    const Eigen::Vector3d e1 = mesh.vertices_O[tri[1]] - v0;
    const Eigen::Vector3d e2 = mesh.vertices_O[tri[2]] - v0;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-15) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = o - v0;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = e2.dot(q) * inv;
    if (t > t_min && t < t_max) hits->push_back({t, static_cast<int>(i)});
  }
  std::sort(hits->begin(), hits->end(), [](const RayHit& a, const RayHit& b) { return a.t < b.t; });
}

}  // namespace

// Shared state of one sampling run, and of a FrameJudge.
struct FrameJudge::Context {
  std::vector<StablePose> poses;
  AntipodalOptions options;
  std::vector<SurfaceSample> check_samples;  // for the reach check
  std::vector<SurfaceSample> dense;          // for the pads' contact
  PointKdTree dense_tree;
  std::vector<double> support_height;  // per pose: max over vertices of down . v
};

namespace {

using Context = FrameJudge::Context;

// The pads' covered share (the smaller pad's) and the triangles under them, the pads closed to
// the planes y = y_low and y = y_high of G.
double PadContact(const Context& c, const GraspFrame& frame, double y_low, double y_high,
                  std::vector<int>* triangles) {
  const GripperGeometry& g = c.options.gripper;
  const Eigen::Isometry3d X_OG = frame.X_OG();
  double smaller = 1.0;
  for (int side = -1; side <= 1; side += 2) {
    int covered = 0;
    for (int iz = 0; iz < kCellsAlong; ++iz) {
      for (int ix = 0; ix < kCellsAcross; ++ix) {
        const double z = ((iz + 0.5) / kCellsAlong - 0.5) * g.pad_length_m;
        const double x = ((ix + 0.5) / kCellsAcross - 0.5) * g.pad_width_m;
        const Eigen::Vector3d p_O = X_OG * Eigen::Vector3d(x, side < 0 ? y_low : y_high, z);
        int index = -1;
        float squared = 0.0f;
        if (c.dense_tree.Nearest(p_O.cast<float>(), &index, &squared) &&
            squared <= 0.004f * 0.004f) {
          ++covered;
          if (triangles != nullptr) triangles->push_back(c.dense[index].triangle);
        }
      }
    }
    smaller = std::min(smaller, covered / static_cast<double>(kCellsAlong * kCellsAcross));
  }
  return smaller;
}

// Bit i: the open gripper, swept along its approach, clears the table in pose i.
std::uint32_t PosesClear(const Context& c, const GraspFrame& frame) {
  const Eigen::Isometry3d X_OG = frame.X_OG();
  const std::vector<GripperBox> boxes =
      SweptGripperBoxes(c.options.gripper, frame.opening_width_m, c.options.approach_m);
  std::uint32_t clear = 0;
  for (size_t i = 0; i < c.poses.size() && i < 32; ++i) {
    double lowest = -std::numeric_limits<double>::infinity();  // the deepest point along down
    for (const GripperBox& box : boxes) {
      for (int corner = 0; corner < 8; ++corner) {
        lowest = std::max(lowest, c.poses[i].down_O.dot(X_OG * box.Corner(corner)));
      }
    }
    if (lowest <= c.support_height[i] - c.options.table_clearance_m) clear |= 1u << i;
  }
  return clear;
}

// The reach check's reason, or the pads' or the table's, or empty.
std::string Judge(const Context& c, const GraspFrame& frame, double* pad_contact,
                  std::uint32_t* poses_clear, std::vector<int>* triangles) {
  GraspReachOptions reach_options;
  reach_options.approach_m = c.options.approach_m;
  reach_options.inflation_m = c.options.clearance_m;
  reach_options.stop_at_first_collision = true;
  const GraspReachReport reach =
      CheckGraspReach(frame, c.options.gripper, c.check_samples, reach_options);
  if (!reach.reachable) return reach.reason;
  *pad_contact = PadContact(c, frame, reach.closing_min_m, reach.closing_max_m, triangles);
  if (*pad_contact < c.options.min_pad_contact) return "the pads barely touch the surface";
  *poses_clear = PosesClear(c, frame);
  if (*poses_clear == 0) return "the gripper would hit the table in every stable pose";
  return "";
}

Context MakeContext(const TriangleMesh& mesh_O, const std::vector<StablePose>& poses_O,
                    const std::vector<Eigen::Vector3d>& collision_points_O,
                    const AntipodalOptions& options, std::vector<SurfaceSample> check_samples) {
  for (const Eigen::Vector3d& p : collision_points_O) {
    check_samples.push_back({p, Eigen::Vector3d::Zero(), -1});
  }
  Context c{poses_O, options, std::move(check_samples), {}, {}, {}};
  c.dense = SampleSurfaceUniform(mesh_O, 40000, options.seed + 2);
  std::vector<Eigen::Vector3f> points;
  for (const SurfaceSample& s : c.dense) points.push_back(s.p_O.cast<float>());
  c.dense_tree.Build(points);
  for (const StablePose& pose : poses_O) {
    double h = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& v : mesh_O.vertices_O) h = std::max(h, pose.down_O.dot(v));
    c.support_height.push_back(h);
  }
  return c;
}

// The outward normal at p averaged over the dense samples within `radius` (their triangles'
// normals), or `fallback` where none is near.
Eigen::Vector3d SmoothNormal(const Context& c, const Eigen::Vector3d& p, double radius,
                             const Eigen::Vector3d& fallback) {
  std::vector<int> near;
  std::vector<float> squared;
  c.dense_tree.Radius(p.cast<float>(), radius, &near, &squared);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i : near) {
    // Only the same side of a thin wall: a sample whose normal opposes the fallback is the
    // wall's other face.
    if (c.dense[i].n_O.dot(fallback) > 0.0) sum += c.dense[i].n_O;
  }
  return sum.norm() > 1e-9 ? Eigen::Vector3d(sum.normalized()) : fallback;
}

}  // namespace

void AntipodalOptions::Validate() const {
  gripper.Validate();
  const auto require = [](bool ok, const char* field) {
    if (!ok) throw InputError("", std::string("AntipodalOptions.") + field, "out of range");
  };
  require(std::isfinite(cone_friction) && cone_friction > 0.0, "cone_friction");
  require(contact_seeds >= 1 && contact_seeds <= 100000, "contact_seeds");
  require(approach_steps >= 1 && approach_steps <= 72, "approach_steps");
  require(check_samples >= 100, "check_samples");
  require(std::isfinite(approach_m) && approach_m >= 0.0, "approach_m");
  require(std::isfinite(table_clearance_m) && table_clearance_m >= 0.0, "table_clearance_m");
  require(min_pad_contact >= 0.0 && min_pad_contact <= 1.0, "min_pad_contact");
  require(std::isfinite(opening_margin_m) && opening_margin_m > 0.0, "opening_margin_m");
  require(std::isfinite(min_side_clearance_m) && min_side_clearance_m >= 0.0,
          "min_side_clearance_m");
  require(std::isfinite(clearance_m) && clearance_m >= 0.0, "clearance_m");
  require(std::isfinite(normal_radius_m) && normal_radius_m >= 0.0, "normal_radius_m");
}

AntipodalSampling SampleAntipodalGrasps(const TriangleMesh& mesh_O, const Eigen::Vector3d& p_OC,
                                        const std::vector<StablePose>& poses_O,
                                        const std::vector<Eigen::Vector3d>& collision_points_O,
                                        const AntipodalOptions& options) {
  options.Validate();
  MESHGRASP_DEMAND(!poses_O.empty());
  const Context c = MakeContext(mesh_O, poses_O, collision_points_O, options,
                                SampleSurfaceUniform(mesh_O, options.check_samples, options.seed));
  const GripperGeometry& g = options.gripper;
  const double cone_cos = std::cos(std::atan(options.cone_friction));
  const double cone_angle = std::atan(options.cone_friction);
  const std::vector<SurfaceSample> seeds =
      SampleSurfaceUniform(mesh_O, options.contact_seeds, options.seed + 1);
  AntipodalSampling result;
  std::vector<RayHit> hits;
  for (const SurfaceSample& seed : seeds) {
    // The closing line, into the material.
    const Eigen::Vector3d d = -SmoothNormal(c, seed.p_O, options.normal_radius_m, seed.n_O);
    CastRay(mesh_O, seed.p_O, d, 1e-5, g.max_opening_m, &hits);
    for (const RayHit& hit : hits) {
      const Eigen::Vector3d n2_face = TriangleNormal(mesh_O, hit.triangle);
      if (n2_face.dot(d) <= 0.0) continue;  // entering the material again, not a contact
      ++result.pairs;
      const Eigen::Vector3d p2 = seed.p_O + hit.t * d;
      const Eigen::Vector3d n2 = SmoothNormal(c, p2, options.normal_radius_m, n2_face);
      const double width = hit.t;
      const auto reject = [&](const std::string& reason) {
        result.rejected.push_back({seed.p_O, p2, width, reason});
      };
      if (width + 2.0 * options.min_side_clearance_m > g.max_opening_m) {
        reject("too wide for the gripper's stroke with room to spare");
        continue;
      }
      if (n2.dot(d) < cone_cos) {
        reject("the closing line leaves the friction cone");
        continue;
      }
      const double cone_margin = 1.0 - std::acos(std::min(1.0, n2.dot(d))) / cone_angle;
      const Eigen::Vector3d middle = 0.5 * (seed.p_O + p2);
      // Approach directions about the closing line: as near straight down as it allows in each
      // stable pose (the planner prefers those), then evenly spaced.
      std::vector<Eigen::Vector3d> approaches;
      for (size_t i = 0; i < poses_O.size() && i < 8; ++i) {
        if (i > 0 && poses_O[i].probability < 0.03) continue;
        const Eigen::Vector3d down = poses_O[i].down_O - poses_O[i].down_O.dot(d) * d;
        if (down.norm() < 0.5) continue;
        approaches.push_back(down.normalized());
      }
      Eigen::Vector3d first = approaches.empty()
                                  ? Eigen::Vector3d(Eigen::Vector3d::UnitX() - d.x() * d)
                                  : approaches.front();
      if (first.norm() < 0.25) first = Eigen::Vector3d::UnitY() - d.y() * d;
      first.normalize();
      for (int k = 0; k < options.approach_steps; ++k) {
        const Eigen::Vector3d approach =
            Eigen::AngleAxisd(2.0 * M_PI * (k + 0.5) / options.approach_steps, d) * first;
        if (std::none_of(approaches.begin(), approaches.end(), [&](const Eigen::Vector3d& a) {
              return a.dot(approach) > std::cos(M_PI / options.approach_steps);
            })) {
          approaches.push_back(approach);
        }
      }
      std::string why;
      bool any = false;
      for (const Eigen::Vector3d& approach : approaches) {
        // Gravity's pose for the lever: the stable pose in which this approach is most downward.
        Eigen::Vector3d gravity = -Eigen::Vector3d::UnitZ();
        double downward = -2.0;
        for (const StablePose& pose : poses_O) {
          if (pose.down_O.dot(approach) > downward) {
            downward = pose.down_O.dot(approach);
            gravity = pose.down_O;
          }
        }
        AntipodalGrasp best;
        for (double depth : {0.0, 0.008, -0.008, 0.016}) {
          AntipodalGrasp grasp;
          grasp.frame.p_OG = middle + depth * approach;
          grasp.frame.approach_O = approach;
          grasp.frame.closing_O = d;
          grasp.frame.opening_width_m = std::min(width + options.opening_margin_m, g.max_opening_m);
          std::vector<int> triangles;
          const std::string reason =
              Judge(c, grasp.frame, &grasp.pad_contact, &grasp.poses_clear, &triangles);
          if (!reason.empty()) {
            if (why.empty()) why = reason;
            continue;
          }
          grasp.p1_O = seed.p_O;
          grasp.p2_O = p2;
          grasp.triangle1 = seed.triangle;
          grasp.triangle2 = hit.triangle;
          grasp.width_m = width;
          grasp.cone_margin = cone_margin;
          const Eigen::Vector3d lever = p_OC - grasp.frame.p_OG;
          grasp.lever_m = std::abs(lever.cross(gravity).dot(d));
          grasp.quality =
              (0.5 + 0.5 * cone_margin) * grasp.pad_contact / (1.0 + grasp.lever_m / 0.05);
          triangles.push_back(seed.triangle);
          triangles.push_back(hit.triangle);
          std::sort(triangles.begin(), triangles.end());
          triangles.erase(std::unique(triangles.begin(), triangles.end()), triangles.end());
          grasp.pad_triangles = std::move(triangles);
          if (grasp.quality > best.quality) best = std::move(grasp);
        }
        if (best.quality > 0.0) {
          result.grasps.push_back(std::move(best));
          any = true;
        }
      }
      if (!any) reject(why);
    }
  }
  std::stable_sort(
      result.grasps.begin(), result.grasps.end(),
      [](const AntipodalGrasp& a, const AntipodalGrasp& b) { return a.quality > b.quality; });
  return result;
}

FrameJudge::FrameJudge(const TriangleMesh& mesh_O, const std::vector<StablePose>& poses_O,
                       const std::vector<Eigen::Vector3d>& collision_points_O,
                       const AntipodalOptions& options, std::vector<SurfaceSample> samples_O)
    : context_(std::make_unique<Context>(
          MakeContext(mesh_O, poses_O, collision_points_O, options, std::move(samples_O)))) {}

FrameJudge::~FrameJudge() = default;

std::string FrameJudge::Check(const GraspFrame& frame) const {
  double pad_contact = 0.0;
  std::uint32_t clear = 0;
  return Judge(*context_, frame, &pad_contact, &clear, nullptr);
}

}  // namespace meshgrasp::grasp
