#include "perception/model/object_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/model/mesh_io.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Orthonormality tolerance of annotated axes: annotations are written with ~9 significant digits,
// so 1e-6 accepts every honest file and rejects any axis that is visibly off.
constexpr double kAxisTolerance = 1e-6;

std::string FormatVector(const Eigen::Vector3d& v) {
  return "[" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         "]";
}

Symmetry ParseSymmetry(const std::string& file, const json& value) {
  JsonObjectReader reader(file, value, "symmetry");
  Symmetry symmetry;
  const std::string type = reader.String("type");
  if (type == "none") {
    symmetry.type = Symmetry::Type::kNone;
  } else if (type == "continuous") {
    symmetry.type = Symmetry::Type::kContinuous;
    symmetry.axis_O = reader.Vector3("axis");
    if (std::abs(symmetry.axis_O.norm() - 1.0) > kAxisTolerance) {
      reader.Fail("axis", "not a unit vector: " + FormatVector(symmetry.axis_O));
    }
    if (reader.Has("point")) symmetry.point_O = reader.Vector3("point");
    if (reader.Has("flip")) symmetry.flip = reader.Bool("flip");
  } else if (type == "discrete") {
    symmetry.type = Symmetry::Type::kDiscrete;
    if (reader.Has("point")) symmetry.point_O = reader.Vector3("point");
    const json& rotations = reader.Array("rotations");
    for (size_t i = 0; i < rotations.size(); ++i) {
      const std::string field = reader.Path("rotations[" + std::to_string(i) + "]");
      const json& r = rotations[i];
      if (!r.is_array() || r.size() != 9) {
        throw InputError(file, field, "expected 9 numbers (row-major 3x3), got " + r.dump());
      }
      Eigen::Matrix3d R;
      for (int k = 0; k < 9; ++k) {
        if (!r[k].is_number()) throw InputError(file, field, "expected numbers");
        R(k / 3, k % 3) = r[k].get<double>();
      }
      if (!R.allFinite() || (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-5 ||
          std::abs(R.determinant() - 1.0) > 1e-5) {
        throw InputError(file, field, "not a rotation matrix");
      }
      symmetry.rotations.push_back(R);
    }
  } else {
    reader.Fail("type", "expected \"none\", \"continuous\" or \"discrete\", got \"" + type + "\"");
  }
  return symmetry;
}

GraspRegion ParseRegion(const std::string& file, const json& value, const std::string& path,
                        int triangle_count) {
  JsonObjectReader reader(file, value, path);
  GraspRegion region;
  region.name = reader.String("name");
  std::set<int> faces;
  const auto check_index = [&](long long index, const std::string& key) {
    if (index < 0 || index >= triangle_count) {
      reader.Fail(key, "face index " + std::to_string(index) + " out of range: the mesh has " +
                           std::to_string(triangle_count) + " faces");
    }
  };
  if (reader.Has("faces")) {
    for (const json& face : reader.Array("faces")) {
      if (!face.is_number_integer()) reader.Fail("faces", "expected integers, got " + face.dump());
      check_index(face.get<long long>(), "faces");
      faces.insert(face.get<int>());
    }
  }
  if (reader.Has("face_ranges")) {
    for (const json& range : reader.Array("face_ranges")) {
      if (!range.is_array() || range.size() != 2 || !range[0].is_number_integer() ||
          !range[1].is_number_integer() || range[0].get<long long>() > range[1].get<long long>()) {
        reader.Fail("face_ranges", "expected [first, end) pairs, got " + range.dump());
      }
      const long long first = range[0].get<long long>();
      const long long end = range[1].get<long long>();
      if (first == end) continue;
      check_index(first, "face_ranges");
      check_index(end - 1, "face_ranges");
      for (long long f = first; f < end; ++f) faces.insert(static_cast<int>(f));
    }
  }
  if (faces.empty()) reader.Fail("", "region '" + region.name + "' has no faces");
  region.triangles.assign(faces.begin(), faces.end());
  return region;
}

GraspFrame ParseFrame(const std::string& file, const json& value, const std::string& path,
                      const ObjectModel& model, double unit_m, const GripperGeometry& gripper) {
  JsonObjectReader reader(file, value, path);
  GraspFrame frame;
  frame.name = reader.String("name");
  const std::string region = reader.String("region");
  frame.region = model.FindRegion(region);
  if (frame.region < 0) reader.Fail("region", "no grasp region called '" + region + "'");
  frame.p_OG = reader.Vector3("position") * unit_m;
  frame.approach_O = reader.Vector3("approach");
  frame.closing_O = reader.Vector3("closing");
  if (std::abs(frame.approach_O.norm() - 1.0) > kAxisTolerance) {
    reader.Fail("approach", "not a unit vector: " + FormatVector(frame.approach_O));
  }
  if (std::abs(frame.closing_O.norm() - 1.0) > kAxisTolerance) {
    reader.Fail("closing", "not a unit vector: " + FormatVector(frame.closing_O));
  }
  if (std::abs(frame.approach_O.dot(frame.closing_O)) > kAxisTolerance) {
    reader.Fail("closing", "not orthogonal to approach (dot product " +
                               std::to_string(frame.approach_O.dot(frame.closing_O)) + ")");
  }
  frame.opening_width_m = reader.Number("opening_width") * unit_m;
  if (frame.opening_width_m <= 0.0) reader.Fail("opening_width", "must be positive");
  if (frame.opening_width_m > gripper.max_opening_m) {
    reader.Fail("opening_width", "opening of " + std::to_string(frame.opening_width_m * 1000.0) +
                                     " mm is wider than the gripper's " +
                                     std::to_string(gripper.max_opening_m * 1000.0) + " mm");
  }
  return frame;
}

// Annotations are written to the nanometre (and rotations to 1e-9): exact enough for any use,
// and free of binary noise such as 0.038000000000000006.
double Rounded(double value) { return std::round(value * 1e9) / 1e9 + 0.0; }

json VectorJson(const Eigen::Vector3d& v) {
  return json::array({Rounded(v.x()), Rounded(v.y()), Rounded(v.z())});
}

// Mass and friction a real object can have: a density (for a closed mesh, whose volume is known)
// between aerogel-light foam and heavier than gold, a mass the gripper's class of hands lifts.
void CheckPlausibleMass(const JsonObjectReader& reader, const ObjectModel& model) {
  if (model.mass_kg > 50.0) reader.Fail("mass_kg", "above 50 kg: not an object for this gripper");
  if (model.friction > 3.0)
    reader.Fail("friction", "above 3: not a Coulomb coefficient of a solid");
  if (!CheckWatertight(model.mesh).watertight) return;
  const double volume = ComputeSignedVolume(model.mesh);
  if (volume <= 0.0) return;
  const double density = model.mass_kg / volume;
  if (density < 10.0 || density > 25000.0) {
    reader.Fail("mass_kg", "gives a density of " + std::to_string(std::lround(density)) +
                               " kg/m^3 for the mesh's " + std::to_string(volume * 1e6) +
                               " cm^3 (plausible: 10..25000; are the units right?)");
  }
}

// Every frame against the gripper on the object's own surface, as the planner will use it.
void CheckFramesReach(const std::string& file, const ObjectModel& model,
                      const ObjectLoadOptions& options) {
  if (model.grasp_frames.empty()) return;
  const std::vector<SurfaceSample> samples = FrameCheckSamples(model.mesh);
  for (size_t i = 0; i < model.grasp_frames.size(); ++i) {
    const GraspFrame& frame = model.grasp_frames[i];
    GraspReachOptions reach;
    reach.approach_m = options.approach_m;
    const GraspReachReport report = CheckGraspReach(frame, options.gripper, samples, reach);
    if (report.reachable) continue;
    std::string what = report.reason;
    if (report.samples_in_fingers > 0) {
      what += " (" + std::to_string(report.samples_in_fingers) + " surface samples in the fingers)";
    } else if (report.samples_in_palm > 0) {
      what += " (" + std::to_string(report.samples_in_palm) + " surface samples in the palm)";
    } else if (report.samples_in_sweep > 0) {
      what += " (" + std::to_string(report.samples_in_sweep) + " surface samples on the way)";
    }
    throw InputError(file, "grasp_frames[" + std::to_string(i) + "] '" + frame.name + "'",
                     what + "; `meshgrasp annotate --check` reports every frame");
  }
}

}  // namespace

Eigen::Matrix3d Symmetry::FlipRotation() const {
  // Any axis perpendicular to axis_O will do: the turns about axis_O give the others.
  const Eigen::Vector3d helper =
      std::abs(axis_O.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d perpendicular = axis_O.cross(helper).normalized();
  return Eigen::AngleAxisd(M_PI, perpendicular).toRotationMatrix();
}

Eigen::Isometry3d GraspFrame::X_OG() const {
  Eigen::Matrix3d R_OG;
  R_OG.col(2) = approach_O;
  R_OG.col(1) = closing_O;
  R_OG.col(0) = closing_O.cross(approach_O);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_OG;
  X.translation() = p_OG;
  return X;
}

int ObjectModel::FindRegion(const std::string& region_name) const {
  for (size_t i = 0; i < grasp_regions.size(); ++i) {
    if (grasp_regions[i].name == region_name) return static_cast<int>(i);
  }
  return -1;
}

void GripperGeometry::Validate() const {
  const auto check = [](double value, const char* field) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw InputError("", std::string("GripperGeometry.") + field,
                       "must be positive and finite, got " + std::to_string(value));
    }
  };
  check(max_opening_m, "max_opening_m");
  check(pad_length_m, "pad_length_m");
  check(pad_width_m, "pad_width_m");
  check(finger_thickness_m, "finger_thickness_m");
  check(palm_clearance_m, "palm_clearance_m");
  check(palm_depth_m, "palm_depth_m");
}

std::vector<GripperBox> SweptGripperBoxes(const GripperGeometry& g, double opening_m,
                                          double approach_m) {
  const double hx = 0.5 * g.pad_width_m;
  const double half_pad = 0.5 * g.pad_length_m;
  const double root = -half_pad - g.palm_clearance_m;
  const double inner = 0.5 * opening_m;
  const double outer = inner + g.finger_thickness_m;
  const double palm_half_y = 0.5 * g.max_opening_m + g.finger_thickness_m;
  return {{{-hx, inner, root - approach_m}, {hx, outer, half_pad}},
          {{-hx, -outer, root - approach_m}, {hx, -inner, half_pad}},
          {{-hx, -palm_half_y, root - g.palm_depth_m - approach_m}, {hx, palm_half_y, root}}};
}

ObjectModel LoadObjectModel(const std::string& annotation_path, const ObjectLoadOptions& options) {
  options.gripper.Validate();
  const json root = ReadJsonFile(annotation_path);
  JsonObjectReader reader(annotation_path, root, "");
  ObjectModel model;
  model.annotation_path = annotation_path;
  model.name = reader.String("name");
  if (model.name.empty()) reader.Fail("name", "must not be empty");
  model.class_id = reader.Integer("class_id");
  if (model.class_id < 1) {
    reader.Fail("class_id",
                "must be at least 1 (0 is the background), got " + std::to_string(model.class_id));
  }
  double unit_m = 1.0;
  if (reader.Has("units")) {
    const std::string units = reader.String("units");
    if (units == "mm") {
      unit_m = 0.001;
    } else if (units != "m") {
      reader.Fail("units", "expected \"m\" or \"mm\", got \"" + units + "\"");
    }
  }
  const fs::path mesh_file = reader.String("mesh");
  model.mesh_path =
      (mesh_file.is_absolute() ? mesh_file : fs::path(annotation_path).parent_path() / mesh_file)
          .lexically_normal()
          .string();
  try {
    model.mesh = LoadMesh(model.mesh_path, unit_m);
  } catch (const InputError& error) {
    // Say which annotation referenced the mesh, keeping the mesh loader's own explanation.
    throw InputError(annotation_path, "mesh", error.what());
  }
  model.mass_kg = reader.Number("mass_kg");
  if (model.mass_kg <= 0.0) reader.Fail("mass_kg", "must be positive");
  model.friction = reader.Number("friction");
  if (model.friction < 0.0) reader.Fail("friction", "must not be negative");
  model.symmetry =
      reader.Has("symmetry") ? ParseSymmetry(annotation_path, root.at("symmetry")) : Symmetry{};
  model.symmetry.point_O *= unit_m;

  const int triangle_count = static_cast<int>(model.mesh.triangles.size());
  const json& regions = reader.Array("grasp_regions");
  if (regions.empty()) reader.Fail("grasp_regions", "at least one grasp region is needed");
  for (size_t i = 0; i < regions.size(); ++i) {
    GraspRegion region = ParseRegion(annotation_path, regions[i],
                                     "grasp_regions[" + std::to_string(i) + "]", triangle_count);
    if (model.FindRegion(region.name) >= 0) {
      throw InputError(annotation_path, "grasp_regions[" + std::to_string(i) + "].name",
                       "duplicate region name '" + region.name + "'");
    }
    model.grasp_regions.push_back(std::move(region));
  }
  const json& frames = reader.Array("grasp_frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    model.grasp_frames.push_back(ParseFrame(annotation_path, frames[i],
                                            "grasp_frames[" + std::to_string(i) + "]", model,
                                            unit_m, options.gripper));
  }
  if (reader.Has("stable_poses")) {
    const json& poses = reader.Array("stable_poses");
    for (size_t i = 0; i < poses.size(); ++i) {
      const std::string path = "stable_poses[" + std::to_string(i) + "]";
      JsonObjectReader pose_reader(annotation_path, poses[i], path);
      StablePose pose;
      pose.down_O = pose_reader.Vector3("down");
      if (std::abs(pose.down_O.norm() - 1.0) > kAxisTolerance) {
        pose_reader.Fail("down", "not a unit vector: " + FormatVector(pose.down_O));
      }
      pose.probability = pose_reader.Number("probability");
      if (!(pose.probability > 0.0 && pose.probability <= 1.0)) {
        pose_reader.Fail("probability", "must be in (0, 1]");
      }
      model.stable_poses.push_back(pose);
    }
  }
  model.diameter_m = ComputeDiameter(model.mesh);
  CheckPlausibleMass(reader, model);
  if (options.check_frames) CheckFramesReach(annotation_path, model, options);
  return model;
}

void SaveObjectAnnotation(const ObjectModel& model, const std::string& mesh_file_name,
                          const std::string& annotation_path) {
  json root;
  root["name"] = model.name;
  root["class_id"] = model.class_id;
  root["mesh"] = mesh_file_name;
  root["units"] = "m";
  root["mass_kg"] = Rounded(model.mass_kg);
  root["friction"] = Rounded(model.friction);
  json symmetry;
  switch (model.symmetry.type) {
    case Symmetry::Type::kNone:
      symmetry["type"] = "none";
      break;
    case Symmetry::Type::kContinuous:
      symmetry["type"] = "continuous";
      symmetry["axis"] = VectorJson(model.symmetry.axis_O);
      symmetry["point"] = VectorJson(model.symmetry.point_O);
      if (model.symmetry.flip) symmetry["flip"] = true;
      break;
    case Symmetry::Type::kDiscrete: {
      symmetry["type"] = "discrete";
      symmetry["point"] = VectorJson(model.symmetry.point_O);
      json rotations = json::array();
      for (const Eigen::Matrix3d& R : model.symmetry.rotations) {
        json r = json::array();
        for (int k = 0; k < 9; ++k) r.push_back(Rounded(R(k / 3, k % 3)));
        rotations.push_back(r);
      }
      symmetry["rotations"] = rotations;
      break;
    }
  }
  root["symmetry"] = symmetry;
  json regions = json::array();
  for (const GraspRegion& region : model.grasp_regions) {
    // Runs of consecutive indices as half-open ranges keep the file short and readable.
    json ranges = json::array();
    for (size_t i = 0; i < region.triangles.size();) {
      size_t j = i + 1;
      while (j < region.triangles.size() && region.triangles[j] == region.triangles[j - 1] + 1) ++j;
      ranges.push_back(json::array({region.triangles[i], region.triangles[j - 1] + 1}));
      i = j;
    }
    regions.push_back({{"name", region.name}, {"face_ranges", ranges}});
  }
  root["grasp_regions"] = regions;
  json frames = json::array();
  for (const GraspFrame& frame : model.grasp_frames) {
    MESHGRASP_DEMAND(frame.region >= 0 &&
                     frame.region < static_cast<int>(model.grasp_regions.size()));
    frames.push_back({{"name", frame.name},
                      {"region", model.grasp_regions[frame.region].name},
                      {"position", VectorJson(frame.p_OG)},
                      {"approach", VectorJson(frame.approach_O)},
                      {"closing", VectorJson(frame.closing_O)},
                      {"opening_width", Rounded(frame.opening_width_m)}});
  }
  root["grasp_frames"] = frames;
  if (!model.stable_poses.empty()) {
    json poses = json::array();
    for (const StablePose& pose : model.stable_poses) {
      poses.push_back(
          {{"down", VectorJson(pose.down_O)}, {"probability", Rounded(pose.probability)}});
    }
    root["stable_poses"] = poses;
  }

  WriteTextFileAtomically(annotation_path, root.dump(2) + "\n");
}

std::vector<SurfaceSample> FrameCheckSamples(const TriangleMesh& mesh_O) {
  return SampleSurfaceUniform(mesh_O, 20000, 0x5eed);
}

GraspReachReport CheckGraspReach(const GraspFrame& frame, const GripperGeometry& gripper,
                                 const std::vector<SurfaceSample>& samples_O,
                                 const GraspReachOptions& options) {
  const double approach_m = options.approach_m;
  const Eigen::Isometry3d X_GO = frame.X_OG().inverse();
  const double half_pad_length = 0.5 * gripper.pad_length_m;
  const double half_pad_width = 0.5 * gripper.pad_width_m;
  const double half_opening = 0.5 * frame.opening_width_m;
  // At the grasp pose: fingers (boxes 0, 1) and palm (box 2); then the same swept back.
  const std::vector<GripperBox> at_grasp = SweptGripperBoxes(gripper, frame.opening_width_m, 0.0);
  const std::vector<GripperBox> swept =
      SweptGripperBoxes(gripper, frame.opening_width_m, approach_m);
  GraspReachReport report;
  double min_y = 0.0;
  double max_y = 0.0;
  for (const SurfaceSample& sample : samples_O) {
    const Eigen::Vector3d p_G = X_GO * sample.p_O;
    if (std::abs(p_G.x()) > half_pad_width + options.inflation_m) continue;
    if (std::abs(p_G.x()) <= half_pad_width && std::abs(p_G.z()) <= half_pad_length &&
        std::abs(p_G.y()) < half_opening) {
      min_y = report.samples_between_pads == 0 ? p_G.y() : std::min(min_y, p_G.y());
      max_y = report.samples_between_pads == 0 ? p_G.y() : std::max(max_y, p_G.y());
      ++report.samples_between_pads;
    }
    const double e = options.inflation_m;
    if (at_grasp[0].Contains(p_G, e) || at_grasp[1].Contains(p_G, e)) {
      ++report.samples_in_fingers;
    } else if (at_grasp[2].Contains(p_G, e)) {
      ++report.samples_in_palm;
    } else if (approach_m > 0.0 && (swept[0].Contains(p_G, e) || swept[1].Contains(p_G, e) ||
                                    swept[2].Contains(p_G, e))) {
      ++report.samples_in_sweep;
    } else {
      continue;
    }
    if (options.stop_at_first_collision) break;
  }
  report.span_along_closing_m = max_y - min_y;
  report.closing_min_m = min_y;
  report.closing_max_m = max_y;
  if (report.samples_in_fingers > 0) {
    report.reason = "the open fingers would hit the object";
  } else if (report.samples_in_palm > 0) {
    report.reason = "the palm would hit the object";
  } else if (report.samples_in_sweep > 0) {
    report.reason = "the open gripper would sweep through the object on its approach";
  } else if (report.samples_between_pads == 0) {
    report.reason = "nothing between the pads";
  } else {
    report.reachable = true;
  }
  return report;
}

}  // namespace meshgrasp
