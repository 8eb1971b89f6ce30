#pragma once
// The meshgrasp subcommands. Each Register* adds its subcommand to the app; the tool stays thin:
// it parses flags into options, calls the library and prints the result.

#include <CLI/CLI.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "grasp/bench.h"
#include "perception/model/object_library.h"
#include "perception/pipeline/detection_pipeline.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::tools {

void RegisterObjectsCommand(CLI::App& app);
void RegisterGenerateObjectsCommand(CLI::App& app);
void RegisterAnnotateCommand(CLI::App& app);
void RegisterRenderCommand(CLI::App& app);
void RegisterDetectCommand(CLI::App& app);
void RegisterDatagenCommand(CLI::App& app);
void RegisterTrainCommand(CLI::App& app);
void RegisterBenchCommand(CLI::App& app);
void RegisterTrialCommand(CLI::App& app);
void RegisterMergeCommand(CLI::App& app);
void RegisterReportCommand(CLI::App& app);
void RegisterEvaluateCommand(CLI::App& app);

/// --colour-holes (DetectorOptions::colour_holes), which bench, trial and detect share.
void AddColourHolesFlag(CLI::App* command, DetectorOptions* detector);

/// The domain-randomisation switches (sim::AppearanceRandomization) as flags: --textures,
/// --extra-lights, --camera-effects, --room and --randomize-appearance (all four).
void AddAppearanceFlags(CLI::App* command, sim::AppearanceRandomization* appearance);
/// Their part of a configuration record (sim::AppearanceRandomization::Fields).
nlohmann::json AppearanceConfig(const sim::AppearanceRandomization& appearance);

/// Thrown by a command whose work ran but whose verdict is "no" (a check that found problems):
/// the tool prints the message and exits with `code` (1), not the bad-input status 2.
struct Failed {
  int code = 1;
  std::string message;
};

/// Thrown by a command that SIGINT or SIGTERM stopped cleanly, its finished work saved; the tool
/// exits with 128 + the signal's number.
struct Interrupted {
  int signal = 0;
  std::string message;
};

/// Progress of a long run on stderr: a redrawn bar on a terminal, a line per tenth otherwise.
class ProgressReporter {
 public:
  explicit ProgressReporter(std::string label);
  void Update(int done, int total);

 private:
  std::string label_;
  bool terminal_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

/// The classifier's classes for a library (0, background, first), as the bench trains with.
using grasp::ClassIds;

/// The `detect` JSON list of detections (class, score, status, cam_R_m2c, cam_t_m2c in mm, ...).
nlohmann::json DetectionsJson(const FrameDetections& detections);

/// Writes one rendered frame to `out`: color.png, depth.png, depth_clean.png, mask.png,
/// instances.png, grasp_regions.png, camera.json, scene_gt.json, scene_info.json.
void WriteRenderedFrame(const sim::SceneDescription& scene, const sim::SettledScene& settled,
                        const sim::SceneFrame& frame, const ObjectLibrary& library,
                        const std::string& renderer, const std::string& out);

}  // namespace meshgrasp::tools
