#include "tools/objectgen/objects.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "perception/core/error.h"
#include "perception/model/mesh_io.h"
#include "perception/model/mesh_primitives.h"

namespace meshgrasp::objectgen {
namespace {

// Longest edge of a profile segment (m): fine enough for smooth shading and for grasp-region
// boundaries at arbitrary heights, coarse enough to keep each mesh file well under 1 MB.
constexpr double kProfileStep = 0.006;

// Rounds the vertices to single precision, as the mesh files store them, then joins vertices
// that became equal, so the model made here and the one loaded from its file are the same.
void RoundToFilePrecision(LabelledMesh* mesh) {
  for (Eigen::Vector3d& v : mesh->mesh.vertices_O) v = v.cast<float>().cast<double>();
  std::vector<int> kept;
  WeldVertices(&mesh->mesh, 1e-12, &kept);
  std::vector<int> labels;
  for (int k : kept) labels.push_back(mesh->labels[k]);
  mesh->labels = std::move(labels);
}

ObjectModel StartModel(const std::string& name, int class_id, LabelledMesh* mesh, double mass_kg,
                       double friction) {
  RoundToFilePrecision(mesh);
  ObjectModel model;
  model.name = name;
  model.class_id = class_id;
  model.mesh = mesh->mesh;
  model.mass_kg = mass_kg;
  model.friction = friction;
  return model;
}

int AddRegion(const std::string& name, const LabelledMesh& mesh, const std::vector<int>& labels,
              ObjectModel* model) {
  GraspRegion region;
  region.name = name;
  for (int label : labels) {
    const std::vector<int> triangles = mesh.TrianglesWithLabel(label);
    region.triangles.insert(region.triangles.end(), triangles.begin(), triangles.end());
  }
  std::sort(region.triangles.begin(), region.triangles.end());
  MESHGRASP_DEMAND(!region.triangles.empty());
  model->grasp_regions.push_back(std::move(region));
  return static_cast<int>(model->grasp_regions.size()) - 1;
}

void AddFrame(const std::string& name, int region, const Eigen::Vector3d& p_OG,
              const Eigen::Vector3d& approach_O, const Eigen::Vector3d& closing_O,
              double opening_width_m, ObjectModel* model) {
  GraspFrame frame;
  frame.name = name;
  frame.region = region;
  frame.p_OG = p_OG;
  frame.approach_O = approach_O.normalized();
  frame.closing_O = closing_O.normalized();
  frame.opening_width_m = opening_width_m;
  MESHGRASP_DEMAND(std::abs(frame.approach_O.dot(frame.closing_O)) < 1e-12);
  model->grasp_frames.push_back(frame);
}

// Side grasps around a round object's axis: the hand comes radially inwards at `yaw`, fingers
// close tangentially across the diameter, pad centre `offset_m` off the axis towards the hand.
void AddSideGrasps(const std::string& prefix, int region, int count, double z_m, double offset_m,
                   double opening_width_m, ObjectModel* model) {
  for (int k = 0; k < count; ++k) {
    const double yaw = 2.0 * M_PI * k / count;
    const Eigen::Vector3d radial(std::cos(yaw), std::sin(yaw), 0.0);
    const Eigen::Vector3d tangential(-std::sin(yaw), std::cos(yaw), 0.0);
    AddFrame(prefix + "_" + std::to_string(static_cast<int>(std::lround(yaw * 180.0 / M_PI))),
             region, offset_m * radial + Eigen::Vector3d(0, 0, z_m), -radial, tangential,
             opening_width_m, model);
  }
}

AxisAlignedBox Box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) { return {min, max}; }

}  // namespace

GeneratedObject MakeCup(const CupParams& p) {
  enum Label {
    kBottom,
    kOuterWall,
    kOuterRim,
    kRimTop,
    kInnerRim,
    kInnerWall,
    kFloor,
    kHandle,
    kHandleCap
  };
  const auto outer_radius = [&p](double z) {
    return p.outer_radius_bottom_m +
           (p.outer_radius_top_m - p.outer_radius_bottom_m) * z / p.height_m;
  };
  const double rim_band_z = p.height_m - 0.018;
  std::vector<ProfilePoint> profile{{0.0, 0.0},
                                    {p.outer_radius_bottom_m, 0.0},
                                    {outer_radius(rim_band_z), rim_band_z},
                                    {p.outer_radius_top_m, p.height_m},
                                    {p.outer_radius_top_m - p.wall_m, p.height_m},
                                    {outer_radius(rim_band_z) - p.wall_m, rim_band_z},
                                    {outer_radius(p.bottom_m) - p.wall_m, p.bottom_m},
                                    {0.0, p.bottom_m}};
  std::vector<int> labels{kBottom, kOuterWall, kOuterRim, kRimTop, kInnerRim, kInnerWall, kFloor};
  RefineProfile(kProfileStep, &profile, &labels);
  LabelledMesh mesh = RevolveProfile(profile, labels, p.angular_segments);

  // The handle: a tube along a half-ellipse in the xz plane on the +x side. Its ends stop 1.5 mm
  // inside the 4 mm wall, where their caps are hidden and never reach the cup's inside.
  std::vector<Eigen::Vector3d> centerline;
  const int handle_steps = 28;
  for (int k = 0; k <= handle_steps; ++k) {
    const double s = M_PI * k / handle_steps;
    const double z = p.handle_center_z_m + p.handle_half_span_m * std::cos(s);
    centerline.emplace_back(outer_radius(z) - 0.0015 + p.handle_outreach_m * std::sin(s), 0.0, z);
  }
  mesh.Append(SweepTube(centerline, Eigen::Vector3d::UnitY(), p.handle_tube_radius_m, 16, kHandle,
                        kHandleCap));

  ObjectModel model = StartModel("cup", 1, &mesh, 0.30, 0.8);
  const int handle = AddRegion("handle", mesh, {kHandle}, &model);
  const int rim = AddRegion("rim", mesh, {kOuterRim, kRimTop, kInnerRim}, &model);
  // Handle from the side: the hand comes along -x, the pads pinch the handle's outer bar.
  const Eigen::Vector3d handle_bar = centerline[handle_steps / 2];
  AddFrame("handle_side", handle, handle_bar, -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
           0.040, &model);
  // Rim from above: pads pinch the wall 14 mm below the rim, away from the handle.
  for (int degrees : {90, 135, 180, 225, 270}) {
    const double yaw = degrees * M_PI / 180.0;
    const Eigen::Vector3d radial(std::cos(yaw), std::sin(yaw), 0.0);
    AddFrame("rim_" + std::to_string(degrees), rim,
             (p.outer_radius_top_m - 0.5 * p.wall_m) * radial +
                 Eigen::Vector3d(0, 0, p.height_m - 0.014),
             -Eigen::Vector3d::UnitZ(), radial, 0.030, &model);
  }
  model.symmetry.type = Symmetry::Type::kNone;
  const double handle_x =
      outer_radius(p.handle_center_z_m) - 0.0015 + p.handle_outreach_m + p.handle_tube_radius_m;
  return {model, Box({-p.outer_radius_top_m, -p.outer_radius_top_m, 0.0},
                     {handle_x, p.outer_radius_top_m, p.height_m})};
}

GeneratedObject MakeCan(const CanParams& p) {
  enum Label { kBottom, kLowerChamfer, kLowerWall, kBand, kUpperWall, kUpperChamfer, kTop };
  const double r = p.radius_m, h = p.height_m, c = p.chamfer_m;
  std::vector<ProfilePoint> profile{{0.0, 0.0},   {r - c, 0.0}, {r, c},     {r, 0.2 * h},
                                    {r, 0.8 * h}, {r, h - c},   {r - c, h}, {0.0, h}};
  std::vector<int> labels{kBottom,    kLowerChamfer, kLowerWall, kBand,
                          kUpperWall, kUpperChamfer, kTop};
  RefineProfile(kProfileStep, &profile, &labels);
  LabelledMesh mesh = RevolveProfile(profile, labels, p.angular_segments);
  ObjectModel model = StartModel("can", 2, &mesh, 0.35, 0.6);
  const int body = AddRegion("body", mesh, {kBand}, &model);
  // Both ends, not the top alone: the can is the same shape upside down (its profile is
  // symmetric), so no registration can tell its top from its bottom, and a region that names
  // one of them could not be found in the scene (Jaccard 0 on a flipped but correct estimate).
  const int ends =
      AddRegion("ends", mesh, {kUpperWall, kUpperChamfer, kLowerWall, kLowerChamfer}, &model);
  const double opening = 2.0 * r + 0.012;
  AddSideGrasps("body", body, 8, 0.5 * h, 0.008, opening, &model);
  AddFrame("top_x", ends, {0, 0, h - 0.016}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
           opening, &model);
  AddFrame("top_y", ends, {0, 0, h - 0.016}, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
           opening, &model);
  AddFrame("bottom_x", ends, {0, 0, 0.016}, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
           opening, &model);
  AddFrame("bottom_y", ends, {0, 0, 0.016}, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
           opening, &model);
  model.symmetry.type = Symmetry::Type::kContinuous;
  model.symmetry.axis_O = Eigen::Vector3d::UnitZ();
  // Its profile and regions are the same end for end: the flip's centre is half way up.
  model.symmetry.point_O = {0.0, 0.0, 0.5 * h};
  model.symmetry.flip = true;
  return {model, Box({-r, -r, 0.0}, {r, r, h})};
}

GeneratedObject MakeBox(const BoxParams& p) {
  const Eigen::Vector3d size(p.thickness_m, p.width_m, p.height_m);
  LabelledMesh mesh = GridBox(size, {0.0, 0.0, 0.5 * p.height_m}, p.cell_m);
  ObjectModel model = StartModel("box", 4, &mesh, 0.41, 0.7);
  // The narrow faces (thickness x something) are where the hand engages: it straddles them with
  // the pads on the two large +-x faces, closing across the 60 mm thickness.
  const int ends = AddRegion("ends", mesh, {4, 5}, &model);
  const int sides = AddRegion("narrow_sides", mesh, {2, 3}, &model);
  const double opening = p.thickness_m + 0.015;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  for (double y : {-0.04, 0.0, 0.04}) {
    AddFrame("top_" + std::to_string(static_cast<int>(std::lround(y * 1000))), ends,
             {0.0, y, p.height_m - 0.016}, -Eigen::Vector3d::UnitZ(), x, opening, &model);
  }
  AddFrame("bottom_0", ends, {0.0, 0.0, 0.016}, Eigen::Vector3d::UnitZ(), x, opening, &model);
  for (int sign : {1, -1}) {
    for (double dz : {-0.05, 0.0, 0.05}) {
      AddFrame(std::string(sign > 0 ? "side_py_" : "side_ny_") +
                   std::to_string(static_cast<int>(std::lround(dz * 1000))),
               sides, {0.0, sign * (0.5 * p.width_m - 0.016), 0.5 * p.height_m + dz},
               -sign * Eigen::Vector3d::UnitY(), x, opening, &model);
    }
  }
  // Without texture the box looks the same turned half a turn about any of its axes.
  model.symmetry.type = Symmetry::Type::kDiscrete;
  model.symmetry.point_O = {0.0, 0.0, 0.5 * p.height_m};
  for (int axis = 0; axis < 3; ++axis) {
    model.symmetry.rotations.push_back(
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(axis)).toRotationMatrix());
  }
  return {model, Box({-0.5 * p.thickness_m, -0.5 * p.width_m, 0.0},
                     {0.5 * p.thickness_m, 0.5 * p.width_m, p.height_m})};
}

GeneratedObject MakeBottle(const BottleParams& p) {
  enum Label {
    kBottom,
    kChamfer,
    kLowerBody,
    kBand,
    kUpperBody,
    kShoulder,
    kNeck,
    kCapUnder,
    kCapWall,
    kCapChamfer,
    kCapTop
  };
  const double rb = p.body_radius_m;
  std::vector<ProfilePoint> profile{{0.0, 0.0}, {rb - 0.003, 0.0}, {rb, 0.003},
                                    {rb, 0.03}, {rb, 0.13},        {rb, p.body_height_m}};
  std::vector<int> labels{kBottom, kChamfer, kLowerBody, kBand, kUpperBody};
  // Shoulder: a cosine blend from the body radius down to the neck radius.
  const int shoulder_steps = 10;
  for (int k = 1; k <= shoulder_steps; ++k) {
    const double s = static_cast<double>(k) / shoulder_steps;
    const double blend = 0.5 * (1.0 - std::cos(M_PI * s));
    profile.push_back({rb + (p.neck_radius_m - rb) * blend,
                       p.body_height_m + (p.shoulder_top_m - p.body_height_m) * s});
    labels.push_back(kShoulder);
  }
  profile.push_back({p.neck_radius_m, p.neck_top_m});
  labels.push_back(kNeck);
  profile.push_back({p.cap_radius_m, p.neck_top_m});
  labels.push_back(kCapUnder);
  profile.push_back({p.cap_radius_m, p.height_m - 0.002});
  labels.push_back(kCapWall);
  profile.push_back({p.cap_radius_m - 0.002, p.height_m});
  labels.push_back(kCapChamfer);
  profile.push_back({0.0, p.height_m});
  labels.push_back(kCapTop);
  RefineProfile(kProfileStep, &profile, &labels);
  LabelledMesh mesh = RevolveProfile(profile, labels, p.angular_segments);
  ObjectModel model = StartModel("bottle", 5, &mesh, 0.40, 0.6);
  const int neck = AddRegion("neck", mesh, {kNeck}, &model);
  const int body = AddRegion("body", mesh, {kBand}, &model);
  AddSideGrasps("neck", neck, 8, 0.5 * (p.shoulder_top_m + p.neck_top_m), 0.004, 0.040, &model);
  AddSideGrasps("body", body, 8, 0.08, 0.008, 2.0 * rb + 0.012, &model);
  model.symmetry.type = Symmetry::Type::kContinuous;
  model.symmetry.axis_O = Eigen::Vector3d::UnitZ();
  return {model, Box({-rb, -rb, 0.0}, {rb, rb, p.height_m})};
}

GeneratedObject MakeTeapot(const TeapotParams& p) {
  const TeapotMesh teapot = MakeUtahTeapot(p);
  LabelledMesh mesh;
  mesh.mesh = teapot.mesh;
  for (TeapotPart part : teapot.parts) mesh.labels.push_back(static_cast<int>(part));
  ObjectModel model = StartModel("teapot", 3, &mesh, 0.45, 0.8);
  const int handle = AddRegion("handle", mesh, {static_cast<int>(TeapotPart::kHandle)}, &model);
  // The handle's outer bar: its vertices furthest out along -x, and the bar's extent in y.
  std::vector<Eigen::Vector3d> handle_vertices;
  for (int t : model.grasp_regions[handle].triangles) {
    for (int k = 0; k < 3; ++k) {
      handle_vertices.push_back(mesh.mesh.vertices_O[mesh.mesh.triangles[t][k]]);
    }
  }
  Eigen::Vector3d outer = handle_vertices.front();
  double y_half = 0.0;
  for (const Eigen::Vector3d& v : handle_vertices) {
    if (v.x() < outer.x()) outer = v;
    y_half = std::max(y_half, std::abs(v.y()));
  }
  // The top of the handle's arc, 25 mm in from its outer bar: far enough from the body that the
  // fingers straddling it from above clear the body's bulge.
  const double x_top = outer.x() + 0.025;
  double z_top = 0.0;
  for (const Eigen::Vector3d& v : handle_vertices) {
    if (std::abs(v.x() - x_top) < 0.005) z_top = std::max(z_top, v.z());
  }
  const double opening = std::min(0.085, 2.0 * y_half + 0.020);
  AddFrame("handle_side", handle, {outer.x() + 0.010, 0.0, outer.z()}, Eigen::Vector3d::UnitX(),
           Eigen::Vector3d::UnitY(), opening, &model);
  AddFrame("handle_top", handle, {x_top, 0.0, z_top - 0.010}, -Eigen::Vector3d::UnitZ(),
           Eigen::Vector3d::UnitY(), opening, &model);
  model.symmetry.type = Symmetry::Type::kNone;
  // Newell's teapot spans x -3.0 (handle) .. 3.434 (spout tip), y -2 .. 2, z 0 .. 3.15 units.
  const double s = p.scale_m_per_unit;
  return {model, Box(s * Eigen::Vector3d(-3.0, -2.0, 0.0), s * Eigen::Vector3d(3.434, 2.0, 3.15))};
}

std::vector<GeneratedObject> MakeAllObjects(const ObjectParams& params) {
  return {MakeCup(params.cup), MakeCan(params.can), MakeTeapot(params.teapot), MakeBox(params.box),
          MakeBottle(params.bottle)};
}

void WriteObjects(const std::vector<GeneratedObject>& objects, const std::string& directory) {
  std::filesystem::create_directories(directory);
  for (const GeneratedObject& object : objects) {
    const std::string stem = (std::filesystem::path(directory) / object.model.name).string();
    SaveMesh(object.model.mesh, stem + ".ply");
    SaveObjectAnnotation(object.model, object.model.name + ".ply", stem + ".json");
  }
}

}  // namespace meshgrasp::objectgen
