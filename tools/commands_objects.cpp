// `meshgrasp objects`, `meshgrasp generate-objects` and `meshgrasp annotate`.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "grasp/annotate/auto_annotation.h"
#include "perception/core/error.h"
#include "perception/model/mesh_io.h"
#include "perception/model/object_library.h"
#include "tools/commands.h"
#include "tools/objectgen/objects.h"
#include "tools/objectgen/scan_like.h"

namespace meshgrasp::tools {

void RegisterObjectsCommand(CLI::App& app) {
  struct Flags {
    std::vector<std::string> objects_dirs;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand("objects", "List the object model library");
  command->add_option("--objects", flags->objects_dirs,
                      "Directory of your own objects (annotation JSON + mesh), added to the "
                      "built-in ones; repeatable");
  command->add_flag("--json", flags->json, "Print the library as JSON");
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    if (flags->json) {
      nlohmann::json objects = nlohmann::json::array();
      for (const ObjectModel& object : library.objects()) {
        const Eigen::Vector3d size = ComputeBoundingBox(object.mesh).Size();
        nlohmann::json regions = nlohmann::json::array();
        for (const GraspRegion& region : object.grasp_regions) regions.push_back(region.name);
        objects.push_back({{"name", object.name},
                           {"class_id", object.class_id},
                           {"mesh", object.mesh_path},
                           {"size_m", {size.x(), size.y(), size.z()}},
                           {"triangles", object.mesh.triangles.size()},
                           {"grasp_regions", regions},
                           {"grasp_frames", object.grasp_frames.size()}});
      }
      std::cout << nlohmann::json{{"objects", objects}}.dump(2) << "\n";
      return;
    }
    std::printf("%-3s %-10s %-24s %9s %-28s %6s  %s\n", "id", "name", "size (mm)", "triangles",
                "grasp regions", "frames", "mesh");
    for (const ObjectModel& object : library.objects()) {
      const Eigen::Vector3d size = ComputeBoundingBox(object.mesh).Size() * 1000.0;
      std::string regions;
      for (const GraspRegion& region : object.grasp_regions) {
        regions += (regions.empty() ? "" : ",") + region.name;
      }
      char size_text[64];
      std::snprintf(size_text, sizeof(size_text), "%.0f x %.0f x %.0f", size.x(), size.y(),
                    size.z());
      std::printf("%-3d %-10s %-24s %9zu %-28s %6zu  %s\n", object.class_id, object.name.c_str(),
                  size_text, object.mesh.triangles.size(), regions.c_str(),
                  object.grasp_frames.size(), object.mesh_path.c_str());
    }
  });
}

void RegisterGenerateObjectsCommand(CLI::App& app) {
  auto out = std::make_shared<std::string>(DefaultObjectsDirectory());
  auto scan_like = std::make_shared<bool>(false);
  CLI::App* command = app.add_subcommand(
      "generate-objects",
      "Regenerate the five built-in object models (meshes + annotations) from their parameters");
  command->add_option("--out", *out, "Output directory")->capture_default_str();
  command->add_flag(
      "--scan-like", *scan_like,
      "Write scan-like copies of the five meshes instead (NAME_scan.ply, millimetres, "
      "~20-30k triangles, noise, holes, a bulge, zero-area, repeated and "
      "non-manifold triangles, the origin off the body; the bottle's file lying on "
      "its side), with no annotation: input for `meshgrasp annotate`");
  command->callback([out, scan_like]() {
    if (*scan_like) {
      std::filesystem::create_directories(*out);
      std::uint64_t seed = 1;
      for (const objectgen::GeneratedObject& object : objectgen::MakeAllObjects()) {
        objectgen::ScanLikeOptions options;
        options.seed = seed++;
        if (object.model.name == "bottle") options.tilt_deg = 90.0;
        TriangleMesh mesh = objectgen::MakeScanLike(object.model.mesh, options);
        for (Eigen::Vector3d& v : mesh.vertices_O) v *= 1000.0;  // a millimetre file
        const std::string path =
            (std::filesystem::path(*out) / (object.model.name + "_scan.ply")).string();
        SaveMesh(mesh, path);
        std::printf("wrote %s (%zu triangles, millimetres)\n", path.c_str(), mesh.triangles.size());
      }
      return;
    }
    objectgen::WriteObjects(objectgen::MakeAllObjects(), *out);
    // Reload what was written, so a file that does not round-trip is caught here.
    const ObjectLibrary library = LoadObjectLibrary({*out});
    for (const ObjectModel& object : library.objects()) {
      std::printf("wrote %s (%zu triangles, %zu grasp frames)\n", object.mesh_path.c_str(),
                  object.mesh.triangles.size(), object.grasp_frames.size());
    }
  });
}

namespace {

void PrintAnnotation(const grasp::AnnotationResult& result, const std::string& mesh_path) {
  const ObjectModel& model = result.model;
  const Eigen::Vector3d size = ComputeBoundingBox(model.mesh).Size() * 1000.0;
  std::printf("%s: %zu triangles, %.0f x %.0f x %.0f mm, %.3f kg (%s), annotated in %.1f s\n",
              mesh_path.c_str(), model.mesh.triangles.size(), size.x(), size.y(), size.z(),
              model.mass_kg, result.mass_note.c_str(), result.seconds);
  std::printf("  repairs: %s\n", result.repairs.Summary().c_str());
  std::printf("  physics: %d convex parts, decomposed in %.1f s\n", result.collision_parts,
              result.decomposition_seconds);
  const Eigen::Vector3d t = result.X_SO.translation() * 1000.0;
  std::printf("  object frame: base on %s; origin at (%.1f, %.1f, %.1f) mm in the file's frame\n",
              result.frame_rule.c_str(), t.x(), t.y(), t.z());
  const char* symmetry = model.symmetry.type == Symmetry::Type::kNone         ? "none"
                         : model.symmetry.type == Symmetry::Type::kContinuous ? "continuous"
                                                                              : "discrete";
  std::printf("  symmetry: %s%s\n", symmetry,
              model.symmetry.type == Symmetry::Type::kContinuous && model.symmetry.flip
                  ? " (and end for end)"
                  : "");
  std::printf("  stable poses:");
  for (const StablePose& pose : model.stable_poses) {
    std::printf(" [%.2f %.2f %.2f] %.0f%%", pose.down_O.x(), pose.down_O.y(), pose.down_O.z(),
                100.0 * pose.probability);
  }
  std::printf("\n  grasps: %d contact pairs, %d executable, %zu frames written\n",
              result.contact_pairs, result.executable_grasps, model.grasp_frames.size());
  for (const grasp::RegionReport& region : result.regions) {
    if (region.note.empty()) {
      std::printf("    %-14s %5d grasps, %2d frames, best quality %.2f\n", region.name.c_str(),
                  region.grasps, region.frames, region.best_quality);
    } else {
      std::printf("    %-14s %s\n", region.name.c_str(), region.note.c_str());
    }
  }
}

}  // namespace

void RegisterAnnotateCommand(CLI::App& app) {
  struct Flags {
    std::string mesh;
    std::string units = "m";
    std::string out = ".";
    std::string check;
    grasp::AnnotateOptions options;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "annotate",
      "Annotate a mesh for grasping (object frame, stable poses, symmetry, antipodal grasp frames "
      "in named regions), or check and complete an annotation (--check)");
  command->add_option("mesh", flags->mesh, "Mesh file (any format assimp reads)");
  command->add_option("--name", flags->options.name, "Object name (the files' stem)");
  command->add_option("--class-id", flags->options.class_id, "Class id, 1..N");
  command->add_option("--units", flags->units, "Units of the mesh file: m or mm")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  CLI::Option* out =
      command->add_option("--out", flags->out, "Output folder")->capture_default_str();
  command->add_option("--check", flags->check,
                      "Check an existing annotation's frames against the gripper, and with --out "
                      "write it completed (bad frames dropped, frames added where a region has "
                      "none); exits 1 when a problem is found");
  command->add_option("--friction", flags->options.friction, "Object's Coulomb friction")
      ->capture_default_str();
  command->add_option("--mass", flags->options.mass_kg, "Mass in kg (default: from the volume)");
  command
      ->add_option("--density", flags->options.density_kg_m3,
                   "Density for the mass from a closed mesh's volume, kg/m^3")
      ->capture_default_str();
  command->add_flag("--most-stable", flags->options.use_most_stable,
                    "Base the object frame on its most probable resting face even where the "
                    "file's own bottom is a stable base");
  command->add_option("--max-frames", flags->options.max_frames, "Grasp frames to write")
      ->capture_default_str();
  command->add_option("--seed", flags->options.seed, "Sampling seed")->capture_default_str();
  command->callback([flags, out]() {
    grasp::AnnotateOptions options = flags->options;
    if (!flags->check.empty()) {
      ObjectLoadOptions load;
      load.check_frames = false;
      const ObjectModel model = LoadObjectModel(flags->check, load);
      if (options.name.empty()) options.name = model.name;
      if (options.class_id < 1) options.class_id = model.class_id;
      options.friction = model.friction;
      options.mass_kg = model.mass_kg;
      options.Validate();
      const grasp::AnnotationCheck check = grasp::CheckAnnotation(model, options);
      for (const grasp::FrameCheck& frame : check.frames) {
        std::printf("  frame %-16s region %-12s %s\n", frame.name.c_str(), frame.region.c_str(),
                    frame.problem.empty() ? "ok" : frame.problem.c_str());
      }
      for (const std::string& problem : check.problems)
        std::printf("problem: %s\n", problem.c_str());
      std::printf(
          "%s: %zu frames, %zu with a problem, %zu regions without a frame; %d frames "
          "added\n",
          flags->check.c_str(), check.frames.size(),
          static_cast<size_t>(
              std::count_if(check.frames.begin(), check.frames.end(),
                            [](const grasp::FrameCheck& f) { return !f.problem.empty(); })),
          check.regions_without_frame.size(), check.frames_added);
      if (out->count() > 0) {  // the mesh goes along, in metres as the annotation is
        ObjectModel completed = check.completed;
        completed.name = options.name;
        const std::string written = grasp::WriteAnnotation(completed, flags->out, model.mesh_path);
        std::printf("wrote %s\n", written.c_str());
      }
      if (!check.problems.empty()) {
        throw Failed{
            1, flags->check + ": " + std::to_string(check.problems.size()) + " problems found"};
      }
      return;
    }
    if (flags->mesh.empty()) throw InputError("", "mesh", "a mesh file (or --check ANNOTATION)");
    if (options.name.empty()) throw InputError("", "--name", "is required");
    if (options.class_id < 1) throw InputError("", "--class-id", "is required (1..N)");
    options.Validate();
    TriangleMesh mesh = LoadMesh(flags->mesh, flags->units == "mm" ? 0.001 : 1.0);
    grasp::AnnotationResult result;
    try {
      result = grasp::AnnotateMesh(std::move(mesh), options);
    } catch (const InputError& error) {
      throw InputError(flags->mesh, error.field(), error.message());
    }
    PrintAnnotation(result, flags->mesh);
    const std::string written = grasp::WriteAnnotation(result.model, flags->out, flags->mesh);
    std::printf("wrote %s\n", written.c_str());
  });
}

}  // namespace meshgrasp::tools
