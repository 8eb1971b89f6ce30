// `meshgrasp detect`: the perception pipeline on RGB-D files (simulated or from a real camera).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "perception/classification/hog_svm_classifier.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "perception/pipeline/detection_overlay.h"
#include "perception/pipeline/detection_pipeline.h"
#include "tools/commands.h"

namespace meshgrasp::tools {

namespace {

// Main segment `index` of `segmentation`: its pixels, box, distance and the support surface it
// stands on.
nlohmann::json SegmentJson(const SegmentationResult& segmentation, int index) {
  const Segment& segment = segmentation.segments[index];
  return {{"index", index},
          {"pixels", segment.pixel_count},
          {"x", segment.x},
          {"y", segment.y},
          {"w", segment.w},
          {"h", segment.h},
          {"distance_m", segment.distance_m},
          {"support_plane", segment.support_plane}};
}

}  // namespace

nlohmann::json DetectionsJson(const FrameDetections& detections) {
  nlohmann::json list = nlohmann::json::array();
  for (const Detection& detection : detections.detections) {
    const RegistrationResult& r = detection.registration;
    const Eigen::Matrix3d R = r.X_CM.linear();
    const Eigen::Vector3d t_mm = r.X_CM.translation() * 1000.0;
    nlohmann::json rects = nlohmann::json::array();
    for (const TransferredRegion& region : detection.regions) {
      rects.push_back({{"region", region.region},
                       {"x", region.rect.x},
                       {"y", region.rect.y},
                       {"w", region.rect.w},
                       {"h", region.rect.h},
                       {"hidden", region.hidden}});
    }
    nlohmann::json rotation = nlohmann::json::array();
    for (int k = 0; k < 9; ++k) rotation.push_back(R(k / 3, k % 3));
    const PoseCheck& check = detection.pose_check;
    list.push_back({{"class", detection.class_name},
                    {"class_id", detection.class_id},
                    {"score", detection.score},
                    {"status", ToString(r.status)},
                    {"cam_R_m2c", rotation},
                    {"cam_t_m2c", {t_mm.x(), t_mm.y(), t_mm.z()}},
                    {"fitness", r.fitness},
                    {"registration_score", r.score},
                    {"rejected_class_id", detection.rejected_class_id},
                    {"pose_check",
                     {{"passed", check.passed},
                      {"reason", check.reason},
                      {"seen_through", check.seen_through},
                      {"supported", check.supported},
                      {"violated", check.violated},
                      {"segment_extent_m", check.segment_extent_m},
                      {"model_diameter_m", check.model_diameter_m}}},
                    {"rmse_mm", r.inlier_rmse_m * 1000.0},
                    {"ransac_iterations", r.ransac_iterations},
                    {"icp_iterations", r.icp_iterations},
                    {"segment", SegmentJson(detections.segmentation, detection.segment)},
                    {"grasp_rects", rects}});
  }
  return list;
}

void AddColourHolesFlag(CLI::App* command, DetectorOptions* detector) {
  command->add_flag(
      "--colour-holes", detector->colour_holes,
      "The proposed method also reads the colour image where depth is missing: a pose is "
      "marked down for the target-coloured pixels without depth it leaves uncovered (a handle in "
      "the projector's shadow) and the background-coloured ones it covers "
      "(DetectorOptions::colour_holes)");
}

void RegisterDetectCommand(CLI::App& app) {
  struct Flags {
    std::string color, depth, camera, object, classifier, method = "proposed", json, overlay,
                                                          segments;
    std::vector<std::string> objects_dirs;
    std::uint64_t seed = 0;
    DetectorOptions detector;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "detect",
      "Run the perception pipeline on RGB-D files: segments, registered poses, grasp "
      "region rectangles");
  command->add_option("--color", flags->color, "Colour image (PNG, ...)")->required();
  command
      ->add_option("--depth", flags->depth,
                   "Depth image: 16-bit PNG in depth_scale units, or 32-bit float TIFF (m)")
      ->required();
  command
      ->add_option("--camera", flags->camera,
                   "camera.json (fx, fy, cx, cy, width, height, "
                   "depth_scale)")
      ->required();
  CLI::Option* object = command->add_option("--object", flags->object, "The object's class (name)");
  CLI::Option* classifier =
      command->add_option("--classifier", flags->classifier,
                          "Classifier model file (meshgrasp train): classify every segment");
  object->excludes(classifier);
  command
      ->add_option("--method", flags->method,
                   "proposed | paper (the paper's pipeline as written; its classifier must be "
                   "--grey-only) | prerejective | icp-classic | icp-withnormals | icp-nonlinear")
      ->capture_default_str();
  command->add_option("--json", flags->json, "Output JSON file")->required();
  command->add_option("--overlay", flags->overlay, "Output overlay image (PNG)");
  command->add_option("--segments", flags->segments,
                      "Output label image (PNG): 0 in no segment, k + 1 in main segment k (the "
                      "detections' \"segment\".index)");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->add_option("--seed", flags->seed, "Seed of the model sampling and RANSAC")
      ->capture_default_str();
  command
      ->add_option("--topk", flags->detector.segmentation.topk,
                   "Main segments kept by Algorithm 1 (the paper's topk)")
      ->capture_default_str();
  command->add_flag(
      "--no-pose-check", [flags](std::int64_t) { flags->detector.pose_check.enabled = false; },
      "A classified class stands whatever its registered pose (DetectorOptions::pose_check)");
  AddColourHolesFlag(command, &flags->detector);
  command->callback([flags]() {
    if (flags->object.empty() == flags->classifier.empty()) {
      throw InputError("", "--object/--classifier", "give exactly one of them");
    }
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    const ObjectModel* model =
        flags->object.empty() ? nullptr : &library.Get(flags->object, "--object");
    std::unique_ptr<HogSvmClassifier> svm;
    if (!flags->classifier.empty()) {
      svm = std::make_unique<HogSvmClassifier>(HogSvmClassifier::Load(flags->classifier));
      svm->CheckClassesMatch(library);
    }
    DetectorOptions options = flags->detector;
    options.method = ParseRegistrationMethod(flags->method, "--method");
    if (svm != nullptr && options.method == RegistrationMethod::kPaper &&
        svm->features().Describe() != ClassifierFeatures::Paper().Describe()) {
      throw InputError(flags->classifier, "features",
                       "--method paper classifies with HOG of the grey crop only, this "
                       "classifier sees " +
                           svm->features().Describe() + " (train it with --grey-only)");
    }
    options.seed = flags->seed;
    options.ransac.seed = flags->seed;
    const CameraFile camera = ReadCameraFile(flags->camera);
    const RgbdFrame frame = ReadRgbdFrame(flags->color, flags->depth, camera);
    ModelDatabase database(options);
    const FrameDetections detections =
        model != nullptr ? DetectObject(frame, *model, &database, options)
                         : DetectWithClassifier(frame, library, *svm, &database, options);
    nlohmann::json segments = nlohmann::json::array();
    for (size_t k = 0; k < detections.segmentation.segments.size(); ++k) {
      segments.push_back(SegmentJson(detections.segmentation, static_cast<int>(k)));
    }
    const nlohmann::json out{{"detections", DetectionsJson(detections)},
                             {"segments", segments},
                             {"support_planes", detections.segmentation.support_planes.size()},
                             {"method", ToString(options.method)},
                             {"timing_ms",
                              {{"segment", detections.timing.segment_ms},
                               {"cloud", detections.timing.cloud_ms},
                               {"register", detections.timing.register_ms},
                               {"transfer", detections.timing.transfer_ms},
                               {"total", detections.timing.total_ms}}}};
    if (!flags->segments.empty()) {
      std::vector<std::uint16_t> labels(static_cast<size_t>(frame.width()) * frame.height(), 0);
      const std::vector<Segment>& segments = detections.segmentation.segments;
      for (size_t k = 0; k < segments.size(); ++k) {
        for (size_t i = 0; i < labels.size(); ++i) {
          if (segments[k].mask[i]) labels[i] = static_cast<std::uint16_t>(k + 1);
        }
      }
      WriteLabelPng(flags->segments, frame.width(), frame.height(), labels);
    }
    if (!flags->overlay.empty()) {
      WriteColorPng(flags->overlay, frame.width(), frame.height(),
                    DrawDetectionOverlay(frame, detections, &database, &library, model));
    }
    WriteTextFileAtomically(flags->json, out.dump(2) + "\n");
    std::fprintf(stderr, "%zu segments, %zu detections; wrote %s\n",
                 detections.segmentation.segments.size(), detections.detections.size(),
                 flags->json.c_str());
  });
}

}  // namespace meshgrasp::tools
