#include "sim/physics/collision_geometry_cache.h"

#include <chrono>
#include <future>
#include <tuple>
#include <type_traits>
#include <utility>

#include "perception/core/error.h"
#include "sim/physics/collision_shapes.h"

namespace meshgrasp::sim {
namespace {

void HashBytes(const void* data, size_t size, std::uint64_t* hash) {
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    *hash ^= bytes[i];
    *hash *= 1099511628211ull;  // FNV-1a
  }
}

template <typename T>
void HashField(const T& value, std::uint64_t* hash) {
  static_assert(std::is_arithmetic_v<T>, "options fields are hashed by their bytes");
  HashBytes(&value, sizeof(value), hash);
}

// The mesh's vertices and triangles and every option, field by field from the one field list.
std::uint64_t HashKey(const TriangleMesh& mesh, const CollisionShapeOptions& options) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const Eigen::Vector3d& v : mesh.vertices_O) HashBytes(v.data(), 3 * sizeof(double), &hash);
  for (const Eigen::Vector3i& t : mesh.triangles) HashBytes(t.data(), 3 * sizeof(int), &hash);
  std::apply([&hash](const auto&... field) { (HashField(field, &hash), ...); }, options.Fields());
  return hash;
}

}  // namespace

struct CollisionGeometryCache::Entry {
  TriangleMesh mesh;
  CollisionShapeOptions options;
  std::shared_future<std::shared_ptr<const CollisionGeometry>> geometry;
  std::uint64_t last_used = 0;
};

CollisionGeometryCache::CollisionGeometryCache(size_t capacity) : capacity_(capacity) {
  MESHGRASP_DEMAND(capacity >= 1);
}

CollisionGeometryCache::~CollisionGeometryCache() = default;

// Drops least recently used finished entries until one more fits (worlds holding their
// geometry keep it alive; only the cache forgets it).
void CollisionGeometryCache::EvictForOneMore() {
  while (entries_.size() >= capacity_) {
    auto oldest = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      const bool ready =
          it->second->geometry.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
      if (ready &&
          (oldest == entries_.end() || it->second->last_used < oldest->second->last_used)) {
        oldest = it;
      }
    }
    if (oldest == entries_.end()) return;  // all still being built
    entries_.erase(oldest);
  }
}

std::shared_ptr<const CollisionGeometry> CollisionGeometryCache::Get(
    const TriangleMesh& mesh, const CollisionShapeOptions& options) {
  const std::uint64_t key = HashKey(mesh, options);
  std::promise<std::shared_ptr<const CollisionGeometry>> promise;
  std::shared_future<std::shared_ptr<const CollisionGeometry>> geometry;
  bool build = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto range = entries_.equal_range(key);
    for (auto it = range.first; it != range.second && !geometry.valid(); ++it) {
      Entry& entry = *it->second;
      // The full comparison makes a hash collision a miss instead of a wrong shape.
      if (entry.options == options && entry.mesh.vertices_O == mesh.vertices_O &&
          entry.mesh.triangles == mesh.triangles) {
        geometry = entry.geometry;
        entry.last_used = ++clock_;
      }
    }
    if (!geometry.valid()) {
      EvictForOneMore();
      auto entry = std::make_shared<Entry>();
      entry->mesh = mesh;
      entry->options = options;
      entry->geometry = promise.get_future().share();
      entry->last_used = ++clock_;
      geometry = entry->geometry;
      entries_.emplace(key, std::move(entry));
      build = true;
    }
  }
  // Built outside the lock, so other meshes are served meanwhile; threads asking for this one
  // wait on the future.
  if (build) {
    try {
      promise.set_value(
          std::make_shared<const CollisionGeometry>(BuildCollisionGeometry(mesh, options)));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }
  return geometry.get();
}

void CollisionGeometryCache::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.clear();
}

size_t CollisionGeometryCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace meshgrasp::sim
