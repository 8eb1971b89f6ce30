// Costs of the physics world per trial: building it with the five objects (collision geometry
// cached, as in a run of many trials, or not, as for the first trial of a process), settling
// them, and one step with everything at rest.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "perception/model/object_library.h"
#include "sim/physics/collision_geometry_cache.h"
#include "sim/physics/collision_shapes.h"
#include "sim/physics/physics_world.h"

namespace meshgrasp::sim {
namespace {

// The geometry of every benchmark but the uncached one, as a run of many trials keeps it.
CollisionGeometryCache* Geometry() {
  static CollisionGeometryCache* cache = new CollisionGeometryCache();
  return cache;
}

const std::vector<ObjectModel>& Objects() {
  // The committed library (objects_test checks it equals the generator's output).
  static const std::vector<ObjectModel>* objects =
      new std::vector<ObjectModel>(LoadDefaultObjectLibrary().objects());
  return *objects;
}

// The five in a row on the table, 1 cm apart, 5 cm above it.
std::vector<Eigen::Isometry3d> RowPoses() {
  std::vector<Eigen::Isometry3d> poses;
  double x = -0.25;
  for (const ObjectModel& object : Objects()) {
    const AxisAlignedBox box = ComputeBoundingBox(object.mesh);
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.translation() = Eigen::Vector3d(x - box.min.x(), 0.0, 0.05 - box.min.z());
    x += box.Size().x() + 0.01;
    poses.push_back(X_WO);
  }
  return poses;
}

void AddAll(PhysicsWorld* world) {
  const std::vector<Eigen::Isometry3d> poses = RowPoses();
  for (size_t i = 0; i < Objects().size(); ++i) world->AddObject(Objects()[i], poses[i]);
}

void BM_BuildWorld_CachedGeometry(benchmark::State& state) {
  {
    PhysicsWorld warm_up{TableDescription(), PhysicsOptions(), Geometry()};
    AddAll(&warm_up);
  }
  for (auto _ : state) {
    PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
    AddAll(&world);
    benchmark::DoNotOptimize(world.object_count());
  }
}
BENCHMARK(BM_BuildWorld_CachedGeometry)->Unit(benchmark::kMillisecond);

void BM_BuildWorld_UncachedGeometry(benchmark::State& state) {
  CollisionGeometryCache cache;
  for (auto _ : state) {
    cache.Clear();
    PhysicsWorld world{TableDescription(), PhysicsOptions(), &cache};
    AddAll(&world);
    benchmark::DoNotOptimize(world.object_count());
  }
}
BENCHMARK(BM_BuildWorld_UncachedGeometry)->Unit(benchmark::kMillisecond)->Iterations(2);

// One object's collision geometry from scratch, with its part count.
void BM_CollisionGeometry(benchmark::State& state) {
  const ObjectModel& object = Objects()[state.range(0)];
  int parts = 0;
  for (auto _ : state) {
    const CollisionGeometry geometry = BuildCollisionGeometry(object.mesh, CollisionShapeOptions());
    parts = static_cast<int>(geometry.parts.size());
  }
  state.SetLabel(object.name);
  state.counters["parts"] = parts;
}
BENCHMARK(BM_CollisionGeometry)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_SettleFiveObjects(benchmark::State& state) {
  {
    PhysicsWorld warm_up{TableDescription(), PhysicsOptions(), Geometry()};
    AddAll(&warm_up);
  }
  SettleReport report;
  for (auto _ : state) {
    state.PauseTiming();
    PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
    AddAll(&world);
    state.ResumeTiming();
    report = SettleObjects(&world);
  }
  state.counters["settled"] = report.settled ? 1 : 0;
  state.counters["simulated_s"] = report.time_s;
  state.counters["steps"] = report.steps;
}
BENCHMARK(BM_SettleFiveObjects)->Unit(benchmark::kMillisecond);

void BM_StepFiveObjectsAtRest(benchmark::State& state) {
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  AddAll(&world);
  SettleObjects(&world);
  for (auto _ : state) world.Step(1);
}
BENCHMARK(BM_StepFiveObjectsAtRest)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace meshgrasp::sim
