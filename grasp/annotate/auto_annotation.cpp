#include "grasp/annotate/auto_annotation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "grasp/parallel_jaw_gripper.h"
#include "perception/core/error.h"
#include "perception/model/mesh_io.h"
#include "sim/physics/collision_samples.h"
#include "sim/physics/mass_properties.h"

namespace meshgrasp::grasp {
namespace {

namespace fs = std::filesystem;

// Points in the simulation's collision shape: about one per 10 mm^3 of a hand-sized object.
constexpr int kCollisionSamples = 10000;

// The body's radial profile about the object's vertical axis through the origin: the median
// distance of the surface from the axis in height bands. A contact well outside it is on a part
// that sticks out (a handle, a spout).
class Profile {
 public:
  explicit Profile(const TriangleMesh& mesh_O) {
    const AxisAlignedBox box = ComputeBoundingBox(mesh_O);
    height_ = std::max(1e-6, box.max.z());
    std::vector<std::vector<double>> bands(kBands);
    for (const SurfaceSample& s : SampleSurfaceUniform(mesh_O, 12000, 77)) {
      bands[Band(s.p_O.z())].push_back(s.p_O.head<2>().norm());
    }
    for (int b = 0; b < kBands; ++b) {
      std::vector<double>& r = bands[b];
      if (r.empty()) continue;
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      median_[b] = r[r.size() / 2];
      widest_ = std::max(widest_, median_[b]);
    }
  }
  int Band(double z) const {
    return std::clamp(static_cast<int>(z / height_ * kBands), 0, kBands - 1);
  }
  bool OutsideBody(const Eigen::Vector3d& p) const {
    return p.head<2>().norm() > 1.35 * median_[Band(p.z())] + 0.003;
  }
  double MedianRadius(double z) const { return median_[Band(z)]; }
  double widest() const { return widest_; }
  double height() const { return height_; }

 private:
  static constexpr int kBands = 12;
  double height_ = 1.0;
  double widest_ = 0.0;
  double median_[kBands] = {};
};

// The part a contact pair (and approach, where known) belongs to: "protrusion@AZ" for a part
// outside the body (named later), "rim" / "top" for grasps from above at the top, "bottom" from
// below, "neck" for side grasps where the body narrows, else "body".
std::string PartOf(const Profile& profile, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                   double width, const Eigen::Vector3d* approach) {
  const Eigen::Vector3d middle = 0.5 * (p1 + p2);
  // Outside the body and thin across the closing line where the body there is wide: a part that
  // sticks out (the sides of a box are outside a round profile, but not thin).
  if (profile.OutsideBody(p1) && profile.OutsideBody(p2) &&
      width < profile.MedianRadius(middle.z())) {
    const double azimuth = std::atan2(middle.y(), middle.x()) * 180.0 / M_PI;
    const int sector =
        static_cast<int>(std::lround((azimuth < 0 ? azimuth + 360 : azimuth) / 45.0)) % 8;
    return "protrusion@" + std::to_string(sector * 45);
  }
  if (approach != nullptr && approach->z() < -std::cos(35.0 * M_PI / 180.0) &&
      middle.z() > 0.7 * profile.height()) {
    return width < 0.6 * profile.MedianRadius(middle.z()) ? "rim" : "top";
  }
  if (approach != nullptr && approach->z() > std::cos(35.0 * M_PI / 180.0)) return "bottom";
  if (profile.MedianRadius(middle.z()) < 0.6 * profile.widest()) return "neck";
  return "body";
}

// Protrusions become "handle" when there is one, else "part_AZ" by their azimuth.
std::map<std::string, std::string> NameParts(const std::set<std::string>& parts) {
  std::vector<std::string> protrusions;
  for (const std::string& part : parts) {
    if (part.rfind("protrusion@", 0) == 0) protrusions.push_back(part);
  }
  std::map<std::string, std::string> names;
  for (const std::string& part : parts) names[part] = part;
  for (const std::string& part : protrusions) {
    names[part] = protrusions.size() == 1 ? "handle" : "part_" + part.substr(11);
  }
  return names;
}

bool NearDuplicate(const GraspFrame& a, const GraspFrame& b) {
  return (a.p_OG - b.p_OG).norm() < 0.015 && a.approach_O.dot(b.approach_O) > std::cos(M_PI / 4) &&
         std::abs(a.closing_O.dot(b.closing_O)) > std::cos(M_PI / 6);
}

AntipodalOptions SamplingOptions(const AnnotateOptions& options, double friction) {
  AntipodalOptions sampling = options.antipodal;
  sampling.cone_friction = friction * GripperOptions{}.pad_friction * options.cone_safety;
  sampling.seed = options.seed;
  return sampling;
}

struct RegionGrasps {
  std::vector<const AntipodalGrasp*> grasps;  // best first
};

// Groups grasps by part, picks up to `max_frames` spread over the regions, writes regions and
// frames into `model` and the report lines into `reports`.
void BuildRegions(const AntipodalSampling& sampling, const Profile& profile,
                  const std::vector<StablePose>& poses, int max_frames,
                  const GripperGeometry& gripper, const FrameJudge& judge, ObjectModel* model,
                  std::vector<RegionReport>* reports) {
  std::map<std::string, RegionGrasps> by_part;
  std::set<std::string> parts;
  for (const AntipodalGrasp& grasp : sampling.grasps) {
    const std::string part =
        PartOf(profile, grasp.p1_O, grasp.p2_O, grasp.width_m, &grasp.frame.approach_O);
    by_part[part].grasps.push_back(&grasp);
    parts.insert(part);
  }
  std::map<std::string, std::map<std::string, int>> rejected_by_part;
  std::map<std::string, double> narrowest;
  for (const RejectedPair& pair : sampling.rejected) {
    const std::string part = PartOf(profile, pair.p1_O, pair.p2_O, pair.width_m, nullptr);
    ++rejected_by_part[part][pair.reason];
    narrowest[part] =
        narrowest.count(part) ? std::min(narrowest[part], pair.width_m) : pair.width_m;
    parts.insert(part);
  }
  const std::map<std::string, std::string> names = NameParts(parts);
  std::map<std::string, std::vector<const AntipodalGrasp*>> chosen;
  std::map<const AntipodalGrasp*, std::string> part_of;
  for (const auto& [part, region] : by_part) {
    for (const AntipodalGrasp* grasp : region.grasps) part_of[grasp] = part;
  }
  int total = 0;
  const auto take = [&](const AntipodalGrasp* grasp) {
    for (const auto& [part, list] : chosen) {
      for (const AntipodalGrasp* other : list) {
        if (NearDuplicate(other->frame, grasp->frame)) return false;
      }
    }
    if (!judge.Check(grasp->frame).empty()) return false;
    chosen[part_of.at(grasp)].push_back(grasp);
    ++total;
    return true;
  };
  // First, for each stable pose the object lands in often enough, the best grasps from straight
  // above in that pose: what the planner prefers wherever the object lies.
  for (size_t i = 0; i < poses.size() && i < 32; ++i) {
    if (poses[i].probability < 0.03 && i > 0) continue;
    int taken = 0;
    for (const AntipodalGrasp& grasp : sampling.grasps) {
      if (taken >= 2 || total >= max_frames / 2) break;
      if (!(grasp.poses_clear & (1u << i)) ||
          grasp.frame.approach_O.dot(poses[i].down_O) < std::cos(25.0 * M_PI / 180.0)) {
        continue;
      }
      taken += take(&grasp);
    }
  }
  // Then an even share per region, the best first.
  const int regions_with_grasps = static_cast<int>(by_part.size());
  const int share = std::max(2, max_frames / std::max(1, regions_with_grasps));
  std::vector<std::pair<std::string, const RegionGrasps*>> ordered;
  for (const auto& [part, region] : by_part) ordered.emplace_back(part, &region);
  std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) {
    return a.second->grasps.front()->quality > b.second->grasps.front()->quality;
  });
  // Every region its first two frames, then the rest of its share while frames are left.
  for (int round = 0; round < 2; ++round) {
    for (const auto& [part, region] : ordered) {
      for (const AntipodalGrasp* grasp : region->grasps) {
        if (static_cast<int>(chosen[part].size()) >= (round == 0 ? 2 : share)) break;
        if (round == 1 && total >= max_frames) break;
        take(grasp);
      }
    }
  }
  for (const auto& [part, region] : ordered) {
    GraspRegion graspable;
    graspable.name = names.at(part);
    std::set<int> triangles;
    for (const AntipodalGrasp* grasp : region->grasps) {
      triangles.insert(grasp->pad_triangles.begin(), grasp->pad_triangles.end());
    }
    graspable.triangles.assign(triangles.begin(), triangles.end());
    const int index = static_cast<int>(model->grasp_regions.size());
    model->grasp_regions.push_back(graspable);
    RegionReport report;
    report.name = graspable.name;
    report.grasps = static_cast<int>(region->grasps.size());
    report.best_quality = region->grasps.front()->quality;
    for (const AntipodalGrasp* grasp : chosen[part]) {
      GraspFrame frame = grasp->frame;
      frame.region = index;
      frame.name = graspable.name + "_" + std::to_string(report.frames++);
      model->grasp_frames.push_back(std::move(frame));
    }
    reports->push_back(report);
  }
  for (const auto& [part, reasons] : rejected_by_part) {
    if (by_part.count(part)) continue;
    std::pair<std::string, int> commonest{"", 0};
    int pairs = 0;
    for (const auto& [reason, count] : reasons) {
      pairs += count;
      if (count > commonest.second) commonest = {reason, count};
    }
    // A part is reported from 1% of the contact pairs on: fewer are a scan's bumps and edges.
    if (pairs * 100 < sampling.pairs) continue;
    RegionReport report;
    report.name = names.at(part);
    char note[256];
    std::snprintf(note, sizeof(note),
                  "cannot be grasped by this gripper: %d contact pairs, none executable; "
                  "commonest reason: %s (%d); narrowest pair %.0f mm, stroke %.0f mm",
                  pairs, commonest.first.c_str(), commonest.second, narrowest[part] * 1000.0,
                  gripper.max_opening_m * 1000.0);
    report.note = note;
    reports->push_back(report);
  }
}

}  // namespace

void AnnotateOptions::Validate() const {
  if (name.empty()) throw InputError("", "--name", "must not be empty");
  if (class_id < 1) throw InputError("", "--class-id", "must be at least 1 (0 is the background)");
  if (!(std::isfinite(friction) && friction > 0.0 && friction <= 3.0)) {
    throw InputError("", "--friction", "must be in (0, 3]");
  }
  if (!(std::isfinite(mass_kg) && mass_kg >= 0.0 && mass_kg <= 50.0)) {
    throw InputError("", "--mass", "must be in [0, 50] kg (0: from the volume)");
  }
  if (!(std::isfinite(density_kg_m3) && density_kg_m3 >= 10.0 && density_kg_m3 <= 25000.0)) {
    throw InputError("", "--density", "must be in [10, 25000] kg/m^3");
  }
  if (max_frames < 1 || max_frames > 256) throw InputError("", "--max-frames", "must be 1..256");
  if (!(cone_safety > 0.0 && cone_safety <= 1.0)) {
    throw InputError("", "AnnotateOptions.cone_safety", "must be in (0, 1]");
  }
}

AnnotationResult AnnotateMesh(TriangleMesh mesh_S, const AnnotateOptions& options) {
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  AnnotationResult result;
  result.repairs = RepairMesh(&mesh_S);
  if (mesh_S.triangles.empty()) throw InputError("", "mesh", "no triangle left after repair");
  bool closed = false;
  const Eigen::Vector3d p_SC = sim::ApproximateCentreOfMass(mesh_S, &closed);
  const std::vector<StablePose> poses_S = sim::ComputeStablePoses(mesh_S, p_SC, options.stable);
  if (poses_S.empty()) throw InputError("", "mesh", "has no stable pose on a table");
  // Symmetry first (in S): a round object's base is an end of its axis.
  const double tolerance = std::max(0.002, 0.01 * ComputeDiameter(mesh_S));
  const Symmetry symmetry_S = DetectSymmetry(mesh_S, p_SC, tolerance, options.seed);
  const ObjectFrameChoice frame =
      ChooseObjectFrame(mesh_S, p_SC, poses_S, symmetry_S, options.use_most_stable);
  result.X_SO = frame.X_SO;
  result.kept_file_up = frame.kept_file_up;
  result.frame_rule = frame.rule;
  const Eigen::Isometry3d X_OS = frame.X_SO.inverse();

  ObjectModel& model = result.model;
  model.name = options.name;
  model.class_id = options.class_id;
  model.mesh = TransformMesh(mesh_S, X_OS);
  model.friction = options.friction;
  const Eigen::Vector3d p_OC = X_OS * p_SC;
  // Poses in O, the base first.
  model.stable_poses.push_back(
      {X_OS.linear() * poses_S[frame.base_pose].down_O, poses_S[frame.base_pose].probability});
  for (size_t i = 0; i < poses_S.size(); ++i) {
    if (static_cast<int>(i) != frame.base_pose) {
      model.stable_poses.push_back({X_OS.linear() * poses_S[i].down_O, poses_S[i].probability});
    }
  }
  model.stable_poses.front().down_O = -Eigen::Vector3d::UnitZ();  // exact, by construction
  model.symmetry = TransformSymmetry(symmetry_S, X_OS);
  {  // the base stays first: merged poses keep the first of each set
    const StablePose base = model.stable_poses.front();
    std::vector<StablePose> merged = MergeSymmetricPoses(model.stable_poses, model.symmetry);
    std::stable_partition(merged.begin(), merged.end(),
                          [&](const StablePose& p) { return p.down_O.dot(base.down_O) > 0.9999; });
    model.stable_poses = merged;
  }
  model.diameter_m = ComputeDiameter(model.mesh);

  const double volume = ComputeSignedVolume(model.mesh);
  if (options.mass_kg > 0.0) {
    model.mass_kg = options.mass_kg;
    result.mass_note = "given";
  } else if (closed && volume > 0.0) {
    model.mass_kg = volume * options.density_kg_m3;
    result.mass_note =
        "volume x " + std::to_string(static_cast<int>(options.density_kg_m3)) + " kg/m^3";
  } else {
    model.mass_kg = 0.3;
    result.mass_note = "0.3 kg: the mesh is open, its volume unknown (pass --mass)";
  }

  const AntipodalOptions sampling_options = SamplingOptions(options, options.friction);
  // The simulation's own collision shape, which a finger meets first where it bridges a
  // concavity of the mesh (a coarse part across a scanned cup's wall).
  const sim::CollisionVolumeSamples collision =
      sim::SampleCollisionVolume(model.mesh, kCollisionSamples, options.seed + 3);
  result.collision_parts = collision.parts;
  result.decomposition_seconds = collision.build_seconds;
  const AntipodalSampling sampling = SampleAntipodalGrasps(model.mesh, p_OC, model.stable_poses,
                                                           collision.points_O, sampling_options);
  result.contact_pairs = sampling.pairs;
  result.executable_grasps = static_cast<int>(sampling.grasps.size());
  if (sampling.grasps.empty()) {
    std::map<std::string, int> reasons;
    for (const RejectedPair& pair : sampling.rejected) ++reasons[pair.reason];
    std::string commonest = "no contact pair found";
    int most = 0;
    for (const auto& [reason, count] : reasons) {
      if (count > most) commonest = reason, most = count;
    }
    throw InputError("", "mesh",
                     "no executable grasp for this gripper (" + std::to_string(sampling.pairs) +
                         " contact pairs; commonest reason: " + commonest + ")");
  }
  // The last gate, on the load check's own samples: what `--check` applies.
  const FrameJudge judge(model.mesh, model.stable_poses, collision.points_O, sampling_options,
                         FrameCheckSamples(model.mesh));
  BuildRegions(sampling, Profile(model.mesh), model.stable_poses, options.max_frames,
               sampling_options.gripper, judge, &model, &result.regions);
  if (model.grasp_frames.empty()) {
    throw InputError("", "mesh", "no sampled grasp passed the load check's reach test");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string WriteAnnotation(const ObjectModel& model, const std::string& directory,
                            const std::string& source_mesh) {
  const std::string mesh_name = model.name + ".ply";
  const fs::path mesh_path = fs::path(directory) / mesh_name;
  std::error_code same;
  if (!source_mesh.empty() && fs::exists(mesh_path) &&
      fs::equivalent(mesh_path, source_mesh, same)) {
    throw InputError(source_mesh, "--out", "would overwrite the input mesh: choose another folder");
  }
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw InputError(directory, "--out", "cannot create the folder: " + error.message());
  const std::string annotation = (fs::path(directory) / (model.name + ".json")).string();
  SaveMesh(model.mesh, mesh_path.string());
  SaveObjectAnnotation(model, mesh_name, annotation);
  LoadObjectModel(annotation);  // what is written is what a library loads
  return annotation;
}

AnnotationCheck CheckAnnotation(const ObjectModel& model, const AnnotateOptions& options) {
  AnnotationCheck check;
  check.completed = model;
  check.completed.grasp_frames.clear();
  const Eigen::Vector3d p_OC = sim::ApproximateCentreOfMass(model.mesh);
  if (check.completed.stable_poses.empty()) {
    std::vector<StablePose> poses = sim::ComputeStablePoses(model.mesh, p_OC, options.stable);
    // The annotation's own frame is the base: its -z first where the object rests on it.
    std::stable_partition(poses.begin(), poses.end(), [](const StablePose& p) {
      return p.down_O.z() < -std::cos(10.0 * M_PI / 180.0);
    });
    check.completed.stable_poses = poses;
  }
  const AntipodalOptions sampling_options = SamplingOptions(options, model.friction);
  const sim::CollisionVolumeSamples collision =
      sim::SampleCollisionVolume(model.mesh, kCollisionSamples, options.seed + 3);
  const FrameJudge judge(model.mesh, check.completed.stable_poses, collision.points_O,
                         sampling_options, FrameCheckSamples(model.mesh));
  std::vector<int> executable_per_region(model.grasp_regions.size(), 0);
  for (const GraspFrame& frame : model.grasp_frames) {
    FrameCheck verdict;
    verdict.name = frame.name;
    verdict.region = model.grasp_regions[frame.region].name;
    verdict.problem = judge.Check(frame);
    if (verdict.problem.empty()) {
      ++executable_per_region[frame.region];
      check.completed.grasp_frames.push_back(frame);
    } else {
      check.problems.push_back("frame '" + frame.name + "' (region '" + verdict.region +
                               "'): " + verdict.problem);
    }
    check.frames.push_back(verdict);
  }
  bool any_missing = false;
  for (size_t r = 0; r < model.grasp_regions.size(); ++r) {
    if (executable_per_region[r] == 0) {
      check.regions_without_frame.push_back(model.grasp_regions[r].name);
      check.problems.push_back("region '" + model.grasp_regions[r].name +
                               "' has no executable frame");
      any_missing = true;
    }
  }
  if (!any_missing) return check;
  // Complete: sampled grasps whose contacts lie on a region without a frame.
  const AntipodalSampling sampling = SampleAntipodalGrasps(
      model.mesh, p_OC, check.completed.stable_poses, collision.points_O, sampling_options);
  for (size_t r = 0; r < model.grasp_regions.size(); ++r) {
    if (executable_per_region[r] > 0) continue;
    const std::vector<int>& triangles = model.grasp_regions[r].triangles;
    const auto on_region = [&](int t) {
      return std::binary_search(triangles.begin(), triangles.end(), t);
    };
    std::vector<GraspFrame> chosen;
    for (const AntipodalGrasp& grasp : sampling.grasps) {
      if (static_cast<int>(chosen.size()) >= 4) break;
      if (!on_region(grasp.triangle1) || !on_region(grasp.triangle2)) continue;
      if (std::any_of(chosen.begin(), chosen.end(),
                      [&](const GraspFrame& f) { return NearDuplicate(f, grasp.frame); })) {
        continue;
      }
      if (!judge.Check(grasp.frame).empty()) continue;
      GraspFrame frame = grasp.frame;
      frame.region = static_cast<int>(r);
      frame.name = model.grasp_regions[r].name + "_auto_" + std::to_string(chosen.size());
      chosen.push_back(frame);
    }
    if (chosen.empty()) {
      check.problems.push_back("region '" + model.grasp_regions[r].name +
                               "': no executable grasp found to complete it: it cannot be "
                               "grasped by this gripper");
    }
    check.frames_added += static_cast<int>(chosen.size());
    for (GraspFrame& frame : chosen) check.completed.grasp_frames.push_back(std::move(frame));
  }
  return check;
}

}  // namespace meshgrasp::grasp
