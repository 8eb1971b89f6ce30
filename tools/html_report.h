#pragma once
// The bench's HTML report: a self-contained static site (index.html, its plots as inline SVG,
// the saved frames beside it) that a person reads without a network or JavaScript. Table 1 with
// every column run, grasp and pose success, timings, Jaccard distributions, success against the
// camera's distance and elevation, and a gallery of failed trials per object and reason, each
// with its overlay, depth image and registered model, and the `meshgrasp trial` command that
// replays it.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "perception/frame/camera.h"

namespace meshgrasp::tools {

/// The reason the gallery files trial record `record` under: "" for a success, else the failure
/// of the first grasping pipeline it ran (proposed, else paper, else the oracle's grasp).
std::string GalleryFailure(const nlohmann::json& record);

/// Whether `bench --report` saves a trial's frames: every failure (GalleryFailure) and a sample
/// of the successes (every tenth trial of an object, index 0, 10, ...).
bool ReportKeepsFrames(const nlohmann::json& record);

/// A trial's frames' folder within a report: "trials/OBJECT-INDEX".
std::string TrialFramesPath(const nlohmann::json& record);

/// What a trial's frames show.
struct TrialPictures {
  const RgbdFrame* frame = nullptr;
  std::vector<std::uint8_t> overlay_rgb;      ///< DrawDetectionOverlay's, the frame's size
  std::vector<Eigen::Vector3d> model_points;  ///< points on the target's model, its frame O
  Eigen::Isometry3d X_CO_truth = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> X_CO_estimate;  ///< the proposed (else first) method's
  /// Per pixel, the scene object's index + 1 (sim::SceneFrame::instance; the target is 1), for
  /// the thumbnails' crop about the target; may be null (whole frames).
  const std::vector<std::uint16_t>* instance = nullptr;
};

/// The pose the record's first method with an estimate found: the proposed one where it ran.
std::optional<Eigen::Isometry3d> RecordedEstimate(const nlohmann::json& record);

/// Writes into `dir` (created): overlay.png, depth.png (colour-mapped; no reading black),
/// model.png (the depth in grey, the model's points at the true pose in magenta and at the
/// estimate in green) and a thumbnail of each (*_thumb.png), cropped about the target where its
/// pixels are known. Throws InputError naming the file.
void WriteTrialPictures(const std::string& dir, const TrialPictures& pictures);

/// The `meshgrasp trial` command that replays `record` with its bench's options, saving into
/// replay-OBJECT-INDEX. `classifier` and `paper_classifier` are the model files to name (empty:
/// the record's configuration's, where it loaded them).
std::string ReplayCommand(const nlohmann::json& record, const std::string& classifier = "",
                          const std::string& paper_classifier = "");

struct HtmlReportOptions {
  std::string title = "meshgrasp bench";
  std::string classifier, paper_classifier;  ///< for the replay commands (ReplayCommand)
  std::string renderer;                      ///< the renderer's description, when known
};

/// Writes `dir`/index.html (atomically; `dir` must exist) from the bench's table (its JSON) and
/// its trial records. The gallery shows the frames found under `dir`/TrialFramesPath(record)
/// and, where a failed trial's are missing, says so beside its replay command.
void WriteHtmlReport(const std::string& dir, const nlohmann::json& table,
                     const std::vector<nlohmann::json>& trials, const HtmlReportOptions& options);

}  // namespace meshgrasp::tools
