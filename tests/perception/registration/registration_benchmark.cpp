// Perception timings on rendered noisy 640x480 partial views (F200 preset, 5 mm voxels, one
// thread): FPFH + RANSAC + ICP per object, and the whole frame (segment, cloud, features,
// registration, transfer). Counters report the ADD-S < 0.1 d pass rate of the timed runs.
//   build/bench/registration_benchmark --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>

#include "perception/pipeline/detection_pipeline.h"
#include "perception/transfer/pose_error.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp {
namespace {

constexpr int kViewsPerObject = 8;

struct View {
  sim::SceneFrame frame;
};

struct Fixture {
  ObjectLibrary library = LoadDefaultObjectLibrary();
  std::map<std::string, std::vector<View>> views;
  Fixture() {
    sim::SceneRenderer renderer;
    sim::CollisionGeometryCache geometry;
    for (const ObjectModel& object : library.objects()) {
      for (int k = 0; k < kViewsPerObject; ++k) {
        sim::SceneRandomization options;
        options.objects = {object.name};
        const sim::SceneDescription scene = sim::RandomScene(
            library, options, sim::LoadCameraPreset(sim::kDefaultCameraPreset), 5000 + k);
        views[object.name].push_back(
            {renderer.Render(scene, sim::SettleScene(scene, library, &geometry), library)});
      }
    }
  }
};

Fixture& Shared() {
  static Fixture fixture;
  return fixture;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// The segment holding most of the object's pixels (the segmentation is timed separately).
const Segment* ObjectSegment(const SegmentationResult& segmentation, const sim::SceneFrame& frame) {
  const Segment* best = nullptr;
  int best_count = 0;
  for (const Segment& segment : segmentation.segments) {
    int count = 0;
    for (size_t i = 0; i < frame.instance.size(); ++i)
      count += segment.mask[i] && frame.instance[i] == 1;
    if (count > best_count) {
      best_count = count;
      best = &segment;
    }
  }
  return best;
}

// `tweak` changes the options before the run (the side-by-side variants of the proposed method).
void BM_Registration(benchmark::State& state, const std::string& object_name,
                     RegistrationMethod method, RansacOptions::Variant variant,
                     void (*tweak)(DetectorOptions*)) {
  Fixture& fixture = Shared();
  const ObjectModel& object = *fixture.library.Find(object_name);
  DetectorOptions options;
  options.method = method;
  options.ransac.variant = variant;
  if (tweak != nullptr) tweak(&options);
  ModelDatabase database(options);
  const PreparedModel& prepared = database.Get(object);
  std::vector<SegmentCloud> clouds;
  for (const View& view : fixture.views[object_name]) {
    const SegmentationResult segmentation = SegmentDepth(view.frame.frame, options.segmentation);
    const Segment* segment = ObjectSegment(segmentation, view.frame);
    clouds.push_back(segment != nullptr ? MakeSegmentCloud(view.frame.frame, *segment, options)
                                        : SegmentCloud{});
  }
  int runs = 0, passed = 0;
  size_t k = 0;
  std::vector<double> times_ms, fpfh_ms, ransac_ms, icp_ms;
  for (auto _ : state) {
    // FPFH of the segment is part of the registration stage here (the model's is cached).
    const auto start = std::chrono::steady_clock::now();
    SegmentCloud cloud = clouds[k];
    ComputeSegmentFeatures(&cloud, options);
    fpfh_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    // With the frame, as the pipeline registers (the proposed method's free-space test).
    const RegistrationResult result = RegisterModel(prepared, cloud, method, options,
                                                    {&fixture.views[object_name][k].frame.frame});
    state.PauseTiming();
    times_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    ransac_ms.push_back(result.ransac_ms);
    icp_ms.push_back(result.icp_ms);
    ++runs;
    passed += result.status == RegistrationStatus::kOk &&
              ComputePoseError(object, prepared.error_points_O, result.X_CM,
                               fixture.views[object_name][k].frame.X_CO[0])
                  .add_s_pass;
    k = (k + 1) % clouds.size();
    state.ResumeTiming();
  }
  state.counters["add_s_pass"] = static_cast<double>(passed) / std::max(1, runs);
  state.counters["median_ms"] = Median(times_ms);
  state.counters["fpfh_ms"] = Median(fpfh_ms);      // the segment's FPFH
  state.counters["ransac_ms"] = Median(ransac_ms);  // RANSAC rounds, retries included
  state.counters["icp_ms"] = Median(icp_ms);        // every refined start
  state.counters["segment_points"] = static_cast<double>(clouds[0].cloud.size());
}

void BM_WholeFrame(benchmark::State& state, const std::string& object_name) {
  Fixture& fixture = Shared();
  const ObjectModel& object = *fixture.library.Find(object_name);
  DetectorOptions options;
  ModelDatabase database(options);
  database.Get(object);
  size_t k = 0;
  std::vector<double> times_ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(
        DetectObject(fixture.views[object_name][k].frame.frame, object, &database, options));
    times_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    k = (k + 1) % kViewsPerObject;
  }
  state.counters["median_ms"] = Median(times_ms);
}

void Register() {
  for (const char* name : {"cup", "can", "teapot", "box", "bottle"}) {
    const std::string object = name;
    benchmark::RegisterBenchmark(("proposed_fast/" + object).c_str(), BM_Registration, object,
                                 RegistrationMethod::kProposed, RansacOptions::Variant::kFast,
                                 nullptr)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
    // The fast form without each of its time savers, to show what each buys.
    benchmark::RegisterBenchmark(("proposed_fast_exact_fpfh/" + object).c_str(), BM_Registration,
                                 object, RegistrationMethod::kProposed,
                                 RansacOptions::Variant::kFast,
                                 +[](DetectorOptions* options) {
                                   options->fpfh.spfh_points = 0;
                                   options->fpfh.spfh_neighbours = 0;
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
    benchmark::RegisterBenchmark(
        ("proposed_fast_all_neighbours/" + object).c_str(), BM_Registration, object,
        RegistrationMethod::kProposed, RansacOptions::Variant::kFast,
        +[](DetectorOptions* options) { options->fpfh.spfh_neighbours = 0; })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
    benchmark::RegisterBenchmark(
        ("proposed_fast_converge50/" + object).c_str(), BM_Registration, object,
        RegistrationMethod::kProposed, RansacOptions::Variant::kFast,
        +[](DetectorOptions* options) { options->ransac.fast.converge_iterations = 0; })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
    benchmark::RegisterBenchmark(
        ("proposed_fast_unscreened/" + object).c_str(), BM_Registration, object,
        RegistrationMethod::kProposed, RansacOptions::Variant::kFast,
        +[](DetectorOptions* options) { options->ransac.fast.screen_iterations = 0; })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
    benchmark::RegisterBenchmark(("proposed_paper/" + object).c_str(), BM_Registration, object,
                                 RegistrationMethod::kProposed, RansacOptions::Variant::kPaper,
                                 nullptr)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(kViewsPerObject);
    benchmark::RegisterBenchmark(("prerejective/" + object).c_str(), BM_Registration, object,
                                 RegistrationMethod::kPrerejective, RansacOptions::Variant::kFast,
                                 nullptr)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(kViewsPerObject);
    for (RegistrationMethod method :
         {RegistrationMethod::kIcpClassic, RegistrationMethod::kIcpWithNormals,
          RegistrationMethod::kIcpNonLinear}) {
      benchmark::RegisterBenchmark((std::string(ToString(method)) + "/" + object).c_str(),
                                   BM_Registration, object, method, RansacOptions::Variant::kFast,
                                   nullptr)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(kViewsPerObject);
    }
    benchmark::RegisterBenchmark(("whole_frame/" + object).c_str(), BM_WholeFrame, object)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * kViewsPerObject);
  }
}

const bool kRegistered = (Register(), true);

}  // namespace
}  // namespace meshgrasp
