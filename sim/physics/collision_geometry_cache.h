#pragma once
// The collision geometry of the meshes a run simulates, built once per mesh and options and
// shared by every PhysicsWorld built from it. Model vs state: the geometry is constant (what
// MuJoCo's mjModel is to its mjData), a PhysicsWorld is one trial's state built from it and
// thrown away. Whoever builds worlds scene after scene owns one cache and hands it to each world
// (a TrialRunner, a dataset generation run); there is no process-wide cache, so two runs in one
// process never see each other's geometry, and tests start empty.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim {

struct CollisionGeometry;      // collision_shapes.h
struct CollisionShapeOptions;  // collision_shapes.h

class CollisionGeometryCache {
 public:
  /// Room for the library's objects and the distractors of the last few scenes.
  static constexpr size_t kDefaultCapacity = 64;

  explicit CollisionGeometryCache(size_t capacity = kDefaultCapacity);
  ~CollisionGeometryCache();
  CollisionGeometryCache(const CollisionGeometryCache&) = delete;
  CollisionGeometryCache& operator=(const CollisionGeometryCache&) = delete;

  /// BuildCollisionGeometry(mesh, options), built once per mesh content (vertices and
  /// triangles) and options (every field). Thread-safe: concurrent requests for the same mesh
  /// build it once while other meshes are served. A failed build is kept too and its
  /// InputError rethrown to every request, since the same mesh would fail the same way again.
  std::shared_ptr<const CollisionGeometry> Get(const TriangleMesh& mesh,
                                               const CollisionShapeOptions& options);

  /// Forgets every geometry (worlds holding one keep it alive); for benchmarks of the uncached
  /// path.
  void Clear();

  /// The most geometries kept: past it the least recently used finished one is forgotten
  /// (scenes make fresh distractor meshes every trial; the library's objects, used by every
  /// trial, stay). Only when every entry is still being built may there be more.
  size_t capacity() const { return capacity_; }
  /// Geometries kept now, finished or being built.
  size_t size() const;

 private:
  struct Entry;
  void EvictForOneMore();  // with mutex_ held

  const size_t capacity_;
  mutable std::mutex mutex_;
  std::multimap<std::uint64_t, std::shared_ptr<Entry>> entries_;  // by hash of mesh and options
  std::uint64_t clock_ = 0;  // counts uses, for least recently used
};

}  // namespace meshgrasp::sim
