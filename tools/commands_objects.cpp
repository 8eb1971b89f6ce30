// `meshgrasp objects` and `meshgrasp generate-objects`.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "perception/model/object_library.h"
#include "tools/commands.h"
#include "tools/objectgen/objects.h"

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
  CLI::App* command = app.add_subcommand(
      "generate-objects",
      "Regenerate the five built-in object models (meshes + annotations) from their parameters");
  command->add_option("--out", *out, "Output directory")->capture_default_str();
  command->callback([out]() {
    objectgen::WriteObjects(objectgen::MakeAllObjects(), *out);
    // Reload what was written, so a file that does not round-trip is caught here.
    const ObjectLibrary library = LoadObjectLibrary({*out});
    for (const ObjectModel& object : library.objects()) {
      std::printf("wrote %s (%zu triangles, %zu grasp frames)\n", object.mesh_path.c_str(),
                  object.mesh.triangles.size(), object.grasp_frames.size());
    }
  });
}

}  // namespace meshgrasp::tools
