#include "sim/physics/collision_shapes.h"

// Bullet's hull computer (exact and robust, in double precision) and the polyhedral features
// of hull shapes; the dynamics world lives in physics_world.cpp.
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <map>
#include <mutex>
#include <queue>
#include <string>
#include <utility>

#include "perception/core/error.h"

namespace meshgrasp::sim {
namespace {

// ------------------------------------------------------------------------------------------
// Convex hulls.

struct Hull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector4d> planes;  // unit outward normal n and d: inside is n·x <= d
  double volume_m3 = 0.0;
};

// Hull of `points`, optionally shrunk by `shrink_m` (faces moved inwards, clamped to half the
// inner radius so thin parts keep some volume). Returns the shrink actually applied.
double ComputeHull(const std::vector<Eigen::Vector3d>& points, double shrink_m, Hull* hull) {
  *hull = Hull();
  if (points.size() < 4) {
    hull->vertices = points;
    return 0.0;
  }
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "packed Vector3d expected");
  btConvexHullComputer computer;
  double applied =
      computer.compute(points[0].data(), static_cast<int>(sizeof(Eigen::Vector3d)),
                       static_cast<int>(points.size()), shrink_m, shrink_m > 0.0 ? 0.5 : 0.0);
  if (applied < 0.0) {  // shrinking emptied it (cannot happen with the clamp, but be safe)
    computer.compute(points[0].data(), static_cast<int>(sizeof(Eigen::Vector3d)),
                     static_cast<int>(points.size()), 0.0, 0.0);
    applied = 0.0;
  }
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const btVector3& v = computer.vertices[i];
    hull->vertices.emplace_back(v.x(), v.y(), v.z());
  }
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : hull->vertices) center += v;
  if (!hull->vertices.empty()) center /= static_cast<double>(hull->vertices.size());
  double volume = 0.0;
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    const btConvexHullComputer::Edge* edge = first;
    // Newell's normal: robust for the planar n-gons the computer returns.
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    Eigen::Vector3d face_center = Eigen::Vector3d::Zero();
    int count = 0;
    do {
      const Eigen::Vector3d& a = hull->vertices[edge->getSourceVertex()];
      const Eigen::Vector3d& b = hull->vertices[edge->getTargetVertex()];
      newell += (a - center).cross(b - center);
      face_center += a;
      ++count;
      edge = edge->getNextEdgeOfFace();
    } while (edge != first);
    const double twice_area = newell.norm();
    if (count < 3 || twice_area <= 0.0) continue;
    Eigen::Vector3d n = newell / twice_area;
    face_center /= count;
    if (n.dot(face_center - center) < 0.0) n = -n;  // outward, whatever the traversal sense
    const double d = n.dot(face_center);
    hull->planes.emplace_back(n.x(), n.y(), n.z(), d);
    volume += 0.5 * twice_area * n.dot(face_center - center) / 3.0;
  }
  hull->volume_m3 = volume;
  return applied;
}

Hull MakeHull(const std::vector<Eigen::Vector3d>& points) {
  Hull hull;
  ComputeHull(points, 0.0, &hull);
  return hull;
}

// Keeps at most `max_vertices` of the hull's vertices, chosen greedily until every dropped
// vertex lies within `tolerance_m` of the kept hull. Quickhull-like rounds: each face of the
// kept hull takes the vertex farthest outside it if that is at least half the round's worst
// distance, so rounds are few but the choice stays close to one-vertex-at-a-time greedy. The kept
// hull is inside the original: it never makes a shape bigger than the mesh. Deterministic: ties go
// to the lower index.
std::vector<Eigen::Vector3d> ReduceHullVertices(const std::vector<Eigen::Vector3d>& vertices,
                                                int max_vertices, double tolerance_m) {
  if (static_cast<int>(vertices.size()) <= max_vertices) return vertices;
  std::vector<bool> kept(vertices.size(), false);
  std::vector<Eigen::Vector3d> selection;
  const auto keep = [&](size_t index) {
    if (!kept[index]) {
      kept[index] = true;
      selection.push_back(vertices[index]);
    }
  };
  // Seed with the extremes along the axes and the diagonals: a well-spread start.
  const Eigen::Vector3d directions[] = {{1, 0, 0},   {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                                        {0, 0, 1},   {0, 0, -1}, {1, 1, 1}, {-1, -1, 1},
                                        {1, -1, -1}, {-1, 1, -1}};
  for (const Eigen::Vector3d& direction : directions) {
    size_t best = 0;
    for (size_t i = 1; i < vertices.size(); ++i) {
      if (vertices[i].dot(direction) > vertices[best].dot(direction)) best = i;
    }
    keep(best);
  }
  while (static_cast<int>(selection.size()) < max_vertices) {
    const Hull hull = MakeHull(selection);
    if (hull.planes.empty()) break;  // degenerate (flat) selection: give up reducing
    // Per face, the vertex farthest outside it (among those for which it is the worst face).
    std::vector<std::pair<double, size_t>> farthest(hull.planes.size(), {tolerance_m, 0});
    std::vector<bool> found(hull.planes.size(), false);
    for (size_t i = 0; i < vertices.size(); ++i) {
      if (kept[i]) continue;
      double worst = -std::numeric_limits<double>::infinity();
      size_t face = 0;
      for (size_t f = 0; f < hull.planes.size(); ++f) {
        const double distance = hull.planes[f].head<3>().dot(vertices[i]) - hull.planes[f][3];
        if (distance > worst) {
          worst = distance;
          face = f;
        }
      }
      if (worst > farthest[face].first) {
        farthest[face] = {worst, i};
        found[face] = true;
      }
    }
    std::vector<std::pair<double, size_t>> additions;
    for (size_t f = 0; f < farthest.size(); ++f) {
      if (found[f]) additions.push_back(farthest[f]);
    }
    if (additions.empty()) break;
    std::sort(additions.begin(), additions.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    // Only those nearly as far out as the farthest: close to one-at-a-time greedy quality.
    const double cutoff = 0.5 * additions.front().first;
    for (const auto& addition : additions) {
      if (static_cast<int>(selection.size()) >= max_vertices || addition.first < cutoff) break;
      keep(addition.second);
    }
  }
  return selection;
}

// ------------------------------------------------------------------------------------------
// Solid voxels: which cell centres are inside the mesh, and how far outside ones are from it.

class SolidVoxels {
 public:
  SolidVoxels(const TriangleMesh& mesh, const AxisAlignedBox& box, double h) : mesh_(mesh), h_(h) {
    // One empty layer around the box so the outside region wraps the object.
    origin_ = box.min - Eigen::Vector3d::Constant(h);
    for (int a = 0; a < 3; ++a) {
      n_[a] = static_cast<int>(std::ceil((box.max[a] - box.min[a]) / h)) + 2;
    }
    BinTriangles();
    Fill();
    ComputeDistances();
    ComputeBlockMaxima();
  }

  double h() const { return h_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Array3i& n() const { return n_; }
  long Index(int i, int j, int k) const { return (static_cast<long>(k) * n_[1] + j) * n_[0] + i; }
  bool inside(long index) const { return inside_[index] != 0; }
  /// Squared distance, in cells, from an outside cell centre to the nearest inside one.
  float distance2(long index) const { return distance2_[index]; }
  double Center(int axis, int i) const { return origin_[axis] + (i + 0.5) * h_; }

  /// Blocks of kBlock^3 cells and the largest distance2 of an outside cell in each.
  static constexpr int kBlock = 8;
  float block_distance2(int bi, int bj, int bk) const {
    return block_distance2_[(static_cast<size_t>(bk) * blocks_[1] + bj) * blocks_[0] + bi];
  }

  /// First cell index along `axis` whose centre is >= x (may be out of range).
  int FirstCenterAtOrAbove(int axis, double x) const {
    return static_cast<int>(std::ceil((x - origin_[axis]) / h_ - 0.5));
  }

  /// Winding-number inside test of an arbitrary point (the ray goes up from p).
  bool Inside(const Eigen::Vector3d& p) const {
    const double x = p.x() + kRayOffsetX, y = p.y() + kRayOffsetY;
    const int i = static_cast<int>(std::floor((x - origin_.x()) / h_));
    const int j = static_cast<int>(std::floor((y - origin_.y()) / h_));
    if (i < 0 || j < 0 || i >= n_[0] || j >= n_[1]) return false;
    int winding = 0;
    for (int t : bins_[static_cast<size_t>(j) * n_[0] + i]) {
      double z = 0.0;
      int sign = 0;
      if (Crossing(t, x, y, &z, &sign) && z > p.z()) winding += sign;
    }
    return winding > 0;
  }

 private:
  // The rays are nudged off the lattice so they never run exactly through mesh vertices or
  // edges (the generated meshes put many on x = 0 or y = 0), where crossings would be counted
  // twice or missed.
  static constexpr double kRayOffsetX = 3.1e-9;
  static constexpr double kRayOffsetY = 1.7e-9;

  // Whether the vertical line through (x, y) crosses triangle t; its height there and +1 where
  // the surface faces up (the ray leaves the solid going up), -1 where it faces down.
  bool Crossing(int t, double x, double y, double* z, int* sign) const {
    const Eigen::Vector3i& tri = mesh_.triangles[t];
    const Eigen::Vector3d& a = mesh_.vertices_O[tri[0]];
    const Eigen::Vector3d& b = mesh_.vertices_O[tri[1]];
    const Eigen::Vector3d& c = mesh_.vertices_O[tri[2]];
    const double d = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (d == 0.0) return false;
    const double w_c = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
    const double w_a = (c.x() - b.x()) * (y - b.y()) - (c.y() - b.y()) * (x - b.x());
    const double w_b = (a.x() - c.x()) * (y - c.y()) - (a.y() - c.y()) * (x - c.x());
    const bool inside =
        d > 0.0 ? (w_a > 0.0 && w_b > 0.0 && w_c > 0.0) : (w_a < 0.0 && w_b < 0.0 && w_c < 0.0);
    if (!inside) return false;
    *z = (w_a * a.z() + w_b * b.z() + w_c * c.z()) / d;
    *sign = d > 0.0 ? 1 : -1;
    return true;
  }

  void BinTriangles() {
    bins_.assign(static_cast<size_t>(n_[0]) * n_[1], {});
    for (int t = 0; t < static_cast<int>(mesh_.triangles.size()); ++t) {
      Eigen::Vector2d lo = mesh_.vertices_O[mesh_.triangles[t][0]].head<2>(), hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(mesh_.vertices_O[mesh_.triangles[t][k]].head<2>());
        hi = hi.cwiseMax(mesh_.vertices_O[mesh_.triangles[t][k]].head<2>());
      }
      const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / h_)));
      const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / h_)));
      const int i1 = std::min(n_[0] - 1, static_cast<int>(std::floor((hi.x() - origin_.x()) / h_)));
      const int j1 = std::min(n_[1] - 1, static_cast<int>(std::floor((hi.y() - origin_.y()) / h_)));
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) bins_[static_cast<size_t>(j) * n_[0] + i].push_back(t);
      }
    }
  }

  void Fill() {
    inside_.assign(static_cast<size_t>(n_.prod()), 0);
    std::vector<std::pair<double, int>> crossings;
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        const double x = Center(0, i) + kRayOffsetX, y = Center(1, j) + kRayOffsetY;
        crossings.clear();
        for (int t : bins_[static_cast<size_t>(j) * n_[0] + i]) {
          double z = 0.0;
          int sign = 0;
          if (Crossing(t, x, y, &z, &sign)) crossings.emplace_back(z, sign);
        }
        if (crossings.empty()) continue;
        std::sort(crossings.begin(), crossings.end());
        // Going up, a down-facing surface is an entry (+1 winding), an up-facing one an exit.
        int winding = 0;
        size_t next = 0;
        for (int k = 0; k < n_[2]; ++k) {
          const double z = Center(2, k);
          while (next < crossings.size() && crossings[next].first < z) {
            winding -= crossings[next].second;
            ++next;
          }
          if (winding > 0) inside_[Index(i, j, k)] = 1;
        }
      }
    }
  }

  // Exact squared Euclidean distance transform (Felzenszwalb & Huttenlocher), in cells.
  void ComputeDistances() {
    const float kInfinity = 1e20f;
    distance2_.resize(inside_.size());
    for (size_t v = 0; v < inside_.size(); ++v) distance2_[v] = inside_[v] ? 0.0f : kInfinity;
    const long stride[3] = {1, n_[0], static_cast<long>(n_[0]) * n_[1]};
    std::vector<float> f, out;
    std::vector<int> hull_index;
    std::vector<float> boundary;
    for (int axis = 0; axis < 3; ++axis) {
      const int length = n_[axis];
      f.resize(length);
      out.resize(length);
      hull_index.resize(length);
      boundary.resize(length + 1);
      const int other_a = axis == 0 ? 1 : 0, other_b = axis == 2 ? 1 : 2;
      for (int q = 0; q < n_[other_b]; ++q) {
        for (int p = 0; p < n_[other_a]; ++p) {
          const long base = p * stride[other_a] + q * stride[other_b];
          for (int s = 0; s < length; ++s) f[s] = distance2_[base + s * stride[axis]];
          DistanceTransform1D(f, &hull_index, &boundary, &out);
          for (int s = 0; s < length; ++s) distance2_[base + s * stride[axis]] = out[s];
        }
      }
    }
  }

  void ComputeBlockMaxima() {
    blocks_ = (n_ + kBlock - 1) / kBlock;
    block_distance2_.assign(static_cast<size_t>(blocks_.prod()), 0.0f);
    for (int k = 0; k < n_[2]; ++k) {
      for (int j = 0; j < n_[1]; ++j) {
        for (int i = 0; i < n_[0]; ++i) {
          float& block =
              block_distance2_[(static_cast<size_t>(k / kBlock) * blocks_[1] + j / kBlock) *
                                   blocks_[0] +
                               i / kBlock];
          block = std::max(block, distance2_[Index(i, j, k)]);
        }
      }
    }
  }

  static void DistanceTransform1D(const std::vector<float>& f, std::vector<int>* v,
                                  std::vector<float>* z, std::vector<float>* d) {
    const int n = static_cast<int>(f.size());
    const float kInfinity = std::numeric_limits<float>::infinity();
    int k = -1;
    for (int q = 0; q < n; ++q) {
      if (f[q] >= 1e20f) continue;  // no site here
      while (k >= 0) {
        const int r = (*v)[k];
        const float s = ((f[q] + q * q) - (f[r] + r * r)) / (2.0f * (q - r));
        if (s <= (*z)[k]) {
          --k;
        } else {
          break;
        }
      }
      ++k;
      (*v)[k] = q;
      if (k == 0) {
        (*z)[k] = -kInfinity;
      } else {
        const int r = (*v)[k - 1];
        (*z)[k] = ((f[q] + q * q) - (f[r] + r * r)) / (2.0f * (q - r));
      }
      (*z)[k + 1] = kInfinity;
    }
    if (k < 0) {  // no sites on this line: everything stays infinitely far
      for (int q = 0; q < n; ++q) (*d)[q] = f[q];
      return;
    }
    int j = 0;
    for (int q = 0; q < n; ++q) {
      while ((*z)[j + 1] < q) ++j;
      const int r = (*v)[j];
      (*d)[q] = static_cast<float>((q - r) * (q - r)) + f[r];
    }
  }

  const TriangleMesh& mesh_;
  double h_;
  Eigen::Vector3d origin_;
  Eigen::Array3i n_;
  std::vector<std::vector<int>> bins_;
  std::vector<unsigned char> inside_;
  std::vector<float> distance2_;
  Eigen::Array3i blocks_;
  std::vector<float> block_distance2_;
};

// ------------------------------------------------------------------------------------------
// Decomposition: split the solid by axis-aligned planes into cells until each cell's piece is
// convex enough. A piece's hull is the hull of the mesh surface clipped to its cell plus the
// cell corners inside the solid, which is exactly the hull of solid ∩ cell: parts follow the
// real surface (no voxel staircase) and meet without gaps at the cut planes. Voxels only judge
// concavity: the deepest empty cell centre inside a piece's hull.

// Polygons (clipped mesh triangles) stored flat.
struct PolygonSoup {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<int> starts{0};  // polygon p is vertices[starts[p], starts[p + 1])
  int size() const { return static_cast<int>(starts.size()) - 1; }
  void Close() { starts.push_back(static_cast<int>(vertices.size())); }
};

struct Piece {
  Eigen::Vector3d lo, hi;  // the cell
  PolygonSoup surface;
  Hull hull;
  double solid_volume_m3 = 0.0;
  double depth_m = 0.0;
  int id = 0;  // creation order, the tie-break that keeps the queue deterministic
};

// A final part: pieces merged back together.
struct Cluster {
  Hull hull;
  double depth_m = 0.0;
  AxisAlignedBox box;                 // bounds of its cells
  std::vector<AxisAlignedBox> cells;  // the pieces' cells, for adjacency
};

class Decomposer {
 public:
  Decomposer(const TriangleMesh& mesh, const CollisionShapeOptions& options)
      : mesh_(mesh),
        options_(options),
        box_(ComputeBoundingBox(mesh)),
        voxels_(mesh, box_, VoxelSize(box_, options)) {}

  /// The decomposition: split, then merge back what the axis-aligned cuts split needlessly.
  std::vector<Cluster> Run() {
    Piece root;
    // A little larger than the mesh so that no cell corner lies on the surface.
    root.lo = box_.min - Eigen::Vector3d::Constant(1e-6);
    root.hi = box_.max + Eigen::Vector3d::Constant(1e-6);
    for (const Eigen::Vector3i& t : mesh_.triangles) {
      for (int k = 0; k < 3; ++k) root.surface.vertices.push_back(mesh_.vertices_O[t[k]]);
      root.surface.Close();
    }
    Evaluate(&root);
    return Merge(SplitAll(std::move(root)));
  }

 private:
  // Splits the worst piece (deepest gap) first until every piece is within max_concavity_m, or
  // there are 2 max_parts pieces (the merge brings them back under max_parts).
  std::vector<Piece> SplitAll(Piece root) {
    const auto shallower = [](const Piece* a, const Piece* b) {
      return a->depth_m != b->depth_m ? a->depth_m < b->depth_m : a->id > b->id;
    };
    std::vector<std::unique_ptr<Piece>> storage;
    std::priority_queue<Piece*, std::vector<Piece*>, decltype(shallower)> queue(shallower);
    std::vector<Piece*> done;
    storage.push_back(std::make_unique<Piece>(std::move(root)));
    queue.push(storage.back().get());
    while (!queue.empty()) {
      Piece* piece = queue.top();
      queue.pop();
      const int pieces = static_cast<int>(queue.size() + done.size()) + 1;
      std::unique_ptr<Piece> left, right;
      if (piece->depth_m <= options_.max_concavity_m || pieces >= 2 * options_.max_parts ||
          !Split(*piece, &left, &right)) {
        done.push_back(piece);
        continue;
      }
      for (std::unique_ptr<Piece>* child : {&left, &right}) {
        if ((*child)->hull.planes.empty()) continue;  // no solid in this cell
        storage.push_back(std::move(*child));
        queue.push(storage.back().get());
      }
    }
    std::sort(done.begin(), done.end(),
              [](const Piece* a, const Piece* b) { return a->id < b->id; });
    std::vector<Piece> pieces;
    for (Piece* piece : done) pieces.push_back(std::move(*piece));
    return pieces;
  }

  static bool Touch(const Cluster& a, const Cluster& b) {
    constexpr double kSlack = 1e-9;
    for (const AxisAlignedBox& p : a.cells) {
      for (const AxisAlignedBox& q : b.cells) {
        if ((p.min.array() <= q.max.array() + kSlack).all() &&
            (q.min.array() <= p.max.array() + kSlack).all()) {
          return true;
        }
      }
    }
    return false;
  }

  struct MergeCandidate {
    int a = 0, b = 0;
    Hull hull;
    double added_m3 = 0.0;  // empty space the merged hull adds
    // The gap is only measured when the candidate comes up, and first only against
    // max_concavity_m: kUnknown, then kWithin or kBeyond (depth_m a lower bound), or kExact.
    enum class Depth { kUnknown, kWithin, kBeyond, kExact } state = Depth::kUnknown;
    double depth_m = 0.0;
  };

  MergeCandidate Consider(const std::vector<Cluster>& clusters, int a, int b) const {
    MergeCandidate candidate;
    candidate.a = a;
    candidate.b = b;
    std::vector<Eigen::Vector3d> points = clusters[a].hull.vertices;
    points.insert(points.end(), clusters[b].hull.vertices.begin(), clusters[b].hull.vertices.end());
    candidate.hull = MakeHull(points);
    candidate.added_m3 =
        candidate.hull.volume_m3 - clusters[a].hull.volume_m3 - clusters[b].hull.volume_m3;
    return candidate;
  }

  bool Beyond(const MergeCandidate& candidate) const {
    using State = MergeCandidate::Depth;
    return candidate.state == State::kBeyond ||
           (candidate.state == State::kExact && candidate.depth_m > options_.max_concavity_m);
  }

  void Measure(const std::vector<Cluster>& clusters, bool exact, MergeCandidate* candidate) const {
    using State = MergeCandidate::Depth;
    if (candidate->state == State::kExact || candidate->state == State::kWithin ||
        (candidate->state == State::kBeyond && !exact)) {
      return;
    }
    const Cluster& a = clusters[candidate->a];
    const Cluster& b = clusters[candidate->b];
    const double give_up =
        exact ? std::numeric_limits<double>::infinity() : options_.max_concavity_m;
    candidate->depth_m = Depth(candidate->hull, a.box.min.cwiseMin(b.box.min),
                               a.box.max.cwiseMax(b.box.max), give_up);
    candidate->state =
        exact ? State::kExact
              : (candidate->depth_m <= options_.max_concavity_m ? State::kWithin : State::kBeyond);
  }

  // Greedy merging of touching clusters: while there are more than max_parts, the merges with
  // the shallowest gaps; then every merge that keeps the gap within max_concavity_m, cheapest
  // (least added empty volume) first.
  std::vector<Cluster> Merge(std::vector<Piece> pieces) {
    std::vector<Cluster> clusters;
    for (Piece& piece : pieces) {
      Cluster cluster;
      cluster.hull = std::move(piece.hull);
      cluster.depth_m = piece.depth_m;
      cluster.box = {piece.lo, piece.hi};
      cluster.cells.push_back(cluster.box);
      clusters.push_back(std::move(cluster));
    }
    std::vector<bool> alive(clusters.size(), true);
    std::vector<MergeCandidate> candidates;
    for (size_t a = 0; a < clusters.size(); ++a) {
      for (size_t b = a + 1; b < clusters.size(); ++b) {
        if (Touch(clusters[a], clusters[b])) {
          candidates.push_back(Consider(clusters, static_cast<int>(a), static_cast<int>(b)));
        }
      }
    }
    int count = static_cast<int>(clusters.size());
    while (!candidates.empty()) {
      const bool over = count > options_.max_parts;
      int best = -1;
      if (over) {
        for (MergeCandidate& candidate : candidates) Measure(clusters, true, &candidate);
      }
      while (true) {
        best = -1;
        for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
          const MergeCandidate& candidate = candidates[c];
          if (!over && Beyond(candidate)) continue;
          if (best < 0) {
            best = c;
            continue;
          }
          const MergeCandidate& incumbent = candidates[best];
          const bool better = over ? (candidate.depth_m != incumbent.depth_m
                                          ? candidate.depth_m < incumbent.depth_m
                                          : candidate.added_m3 < incumbent.added_m3)
                                   : candidate.added_m3 < incumbent.added_m3;
          if (better) best = c;  // strict: ties keep the earlier (lower-index) pair
        }
        if (best < 0 || over) break;
        Measure(clusters, false, &candidates[best]);
        if (!Beyond(candidates[best])) break;
      }
      if (best < 0) break;
      MergeCandidate merge = std::move(candidates[best]);
      Cluster& target = clusters[merge.a];
      Cluster& source = clusters[merge.b];
      target.hull = std::move(merge.hull);
      target.depth_m = merge.depth_m;
      target.box = {target.box.min.cwiseMin(source.box.min),
                    target.box.max.cwiseMax(source.box.max)};
      target.cells.insert(target.cells.end(), source.cells.begin(), source.cells.end());
      alive[merge.b] = false;
      --count;
      candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                      [&](const MergeCandidate& c) {
                                        return c.a == merge.a || c.b == merge.a || c.a == merge.b ||
                                               c.b == merge.b;
                                      }),
                       candidates.end());
      for (int other = 0; other < static_cast<int>(clusters.size()); ++other) {
        if (other == merge.a || !alive[other] || !Touch(target, clusters[other])) continue;
        candidates.push_back(
            Consider(clusters, std::min(merge.a, other), std::max(merge.a, other)));
      }
    }
    std::vector<Cluster> result;
    for (size_t c = 0; c < clusters.size(); ++c) {
      if (alive[c]) result.push_back(std::move(clusters[c]));
    }
    return result;
  }

  static double VoxelSize(const AxisAlignedBox& box, const CollisionShapeOptions& options) {
    double h = options.voxel_size_m;
    const Eigen::Vector3d size = box.Size() + Eigen::Vector3d::Constant(2.0 * h);
    const double cells = size.prod() / (h * h * h);
    if (cells > options.max_voxels) h *= std::cbrt(cells / options.max_voxels);
    return h;
  }

  // Hull points of the piece in [lo, hi]: the surface inside it and the corners inside the solid.
  void HullPoints(const std::vector<Eigen::Vector3d>& surface_points, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi, std::vector<Eigen::Vector3d>* points) const {
    *points = surface_points;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                              (corner & 4) ? hi.z() : lo.z());
      if (voxels_.Inside(p)) points->push_back(p);
    }
  }

  // Voxel index range [first, end) of centres in [lo, hi) along each axis.
  void CellRange(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Eigen::Array3i* first,
                 Eigen::Array3i* end) const {
    for (int a = 0; a < 3; ++a) {
      (*first)[a] = std::max(0, voxels_.FirstCenterAtOrAbove(a, lo[a]));
      (*end)[a] = std::min(voxels_.n()[a], voxels_.FirstCenterAtOrAbove(a, hi[a]));
    }
  }

  void Evaluate(Piece* piece) {
    piece->id = next_id_++;
    std::vector<Eigen::Vector3d> points;
    HullPoints(piece->surface.vertices, piece->lo, piece->hi, &points);
    piece->hull = MakeHull(points);
    Eigen::Array3i first, end;
    CellRange(piece->lo, piece->hi, &first, &end);
    long solid = 0;
    for (int k = first[2]; k < end[2]; ++k) {
      for (int j = first[1]; j < end[1]; ++j) {
        for (int i = first[0]; i < end[0]; ++i) solid += voxels_.inside(voxels_.Index(i, j, k));
      }
    }
    const double h = voxels_.h();
    piece->solid_volume_m3 = solid * h * h * h;
    piece->depth_m = Depth(piece->hull, piece->lo, piece->hi);
  }

  // The deepest gap of `hull` over the solid: the largest distance from an empty voxel centre
  // in [lo, hi) inside the hull to the solid. Blocks of voxels are culled as a whole when they
  // cannot beat the deepest gap so far or lie outside one of the hull's planes. With
  // `give_up_above_m`, returns as soon as the gap is known to be deeper (a lower bound then).
  double Depth(const Hull& hull, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
               double give_up_above_m = std::numeric_limits<double>::infinity()) const {
    const std::vector<Eigen::Vector4d>& planes = hull.planes;
    if (planes.empty()) return 0.0;
    Eigen::Array3i first, end;
    CellRange(lo, hi, &first, &end);
    const int b = SolidVoxels::kBlock;
    const double h = voxels_.h();
    const double give_up_cells = give_up_above_m / h + 0.5;
    const float give_up2 = std::isfinite(give_up_cells)
                               ? static_cast<float>(give_up_cells * give_up_cells)
                               : std::numeric_limits<float>::infinity();
    float deepest2 = 0.0f;
    size_t last_plane = 0;  // neighbouring cells tend to fail on the same plane: try it first
    for (int bk = first[2] / b; bk * b < end[2]; ++bk) {
      for (int bj = first[1] / b; bj * b < end[1]; ++bj) {
        for (int bi = first[0] / b; bi * b < end[0]; ++bi) {
          if (deepest2 > give_up2) break;
          if (voxels_.block_distance2(bi, bj, bk) <= deepest2) continue;
          const Eigen::Array3i from = first.max(Eigen::Array3i(bi, bj, bk) * b);
          const Eigen::Array3i to = end.min(Eigen::Array3i(bi + 1, bj + 1, bk + 1) * b);
          // The box of the voxel centres in this block and range.
          Eigen::Vector3d centre, half;
          for (int a = 0; a < 3; ++a) {
            const double c0 = voxels_.Center(a, from[a]), c1 = voxels_.Center(a, to[a] - 1);
            centre[a] = 0.5 * (c0 + c1);
            half[a] = 0.5 * (c1 - c0);
          }
          bool outside = false, inside = true;
          for (const Eigen::Vector4d& plane : planes) {
            const double reach = plane.head<3>().cwiseAbs().dot(half);
            const double offset = plane.head<3>().dot(centre) - plane[3];
            if (offset - reach > 0.0) {
              outside = true;
              break;
            }
            if (offset + reach > 0.0) inside = false;
          }
          if (outside) continue;
          const bool whole_block = (from == Eigen::Array3i(bi, bj, bk) * b).all() &&
                                   (to == Eigen::Array3i(bi + 1, bj + 1, bk + 1) * b).all();
          if (inside && whole_block) {
            deepest2 = voxels_.block_distance2(bi, bj, bk);
            continue;
          }
          for (int k = from[2]; k < to[2]; ++k) {
            for (int j = from[1]; j < to[1]; ++j) {
              for (int i = from[0]; i < to[0]; ++i) {
                const long v = voxels_.Index(i, j, k);
                if (voxels_.inside(v) || voxels_.distance2(v) <= deepest2) continue;
                const Eigen::Vector3d c(voxels_.Center(0, i), voxels_.Center(1, j),
                                        voxels_.Center(2, k));
                if (!inside) {
                  const Eigen::Vector4d& hint = planes[last_plane];
                  if (hint.head<3>().dot(c) > hint[3]) continue;
                  bool in_hull = true;
                  for (size_t p = 0; p < planes.size(); ++p) {
                    if (planes[p].head<3>().dot(c) > planes[p][3]) {
                      in_hull = false;
                      last_plane = p;
                      break;
                    }
                  }
                  if (!in_hull) continue;
                }
                deepest2 = voxels_.distance2(v);
              }
            }
          }
        }
      }
    }
    // The distance to the nearest inside centre overstates the gap to the surface by about half
    // a cell.
    return deepest2 > 0.0f ? (std::sqrt(static_cast<double>(deepest2)) - 0.5) * h : 0.0;
  }

  // The piece's surface as unique points and unique edges: what the hulls on each side of a
  // candidate plane need (kept vertices and edge crossings), without the ~6 copies of every
  // vertex that the polygon soup holds.
  struct Wireframe {
    std::vector<Eigen::Vector3d> points;
    std::vector<std::pair<int, int>> edges;
  };

  static Wireframe MakeWireframe(const PolygonSoup& surface) {
    const std::vector<Eigen::Vector3d>& v = surface.vertices;
    std::vector<int> order(v.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    const auto less = [&v](int a, int b) {
      return std::lexicographical_compare(v[a].data(), v[a].data() + 3, v[b].data(),
                                          v[b].data() + 3);
    };
    std::sort(order.begin(), order.end(), less);
    Wireframe wireframe;
    std::vector<int> id(v.size());
    for (size_t i = 0; i < order.size(); ++i) {
      if (i == 0 || v[order[i]] != v[order[i - 1]]) wireframe.points.push_back(v[order[i]]);
      id[order[i]] = static_cast<int>(wireframe.points.size()) - 1;
    }
    for (int p = 0; p < surface.size(); ++p) {
      const int first = surface.starts[p], end = surface.starts[p + 1];
      for (int i = first; i < end; ++i) {
        const int a = id[i], b = id[i + 1 < end ? i + 1 : first];
        if (a != b) wireframe.edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    std::sort(wireframe.edges.begin(), wireframe.edges.end());
    wireframe.edges.erase(std::unique(wireframe.edges.begin(), wireframe.edges.end()),
                          wireframe.edges.end());
    return wireframe;
  }

  // Where segment a-b crosses x[axis] = position, computed from the lexicographically smaller
  // end so that both polygons sharing the edge get the bit-identical point.
  static Eigen::Vector3d Intersect(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int axis,
                                   double position) {
    const bool swap = std::lexicographical_compare(b.data(), b.data() + 3, a.data(), a.data() + 3);
    const Eigen::Vector3d& p = swap ? b : a;
    const Eigen::Vector3d& q = swap ? a : b;
    const double sp = p[axis] - position, sq = q[axis] - position;
    Eigen::Vector3d x = p + (sp / (sp - sq)) * (q - p);
    x[axis] = position;
    return x;
  }

  // Surface points on each side of the plane x[axis] = position (points on it go to both).
  static void SplitPoints(const Wireframe& surface, int axis, double position,
                          std::vector<Eigen::Vector3d>* below,
                          std::vector<Eigen::Vector3d>* above) {
    below->clear();
    above->clear();
    for (const Eigen::Vector3d& p : surface.points) {
      if (p[axis] <= position) below->push_back(p);
      if (p[axis] >= position) above->push_back(p);
    }
    for (const auto& [ia, ib] : surface.edges) {
      const Eigen::Vector3d& a = surface.points[ia];
      const Eigen::Vector3d& b = surface.points[ib];
      const double sa = a[axis] - position, sb = b[axis] - position;
      if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) {
        const Eigen::Vector3d x = Intersect(a, b, axis, position);
        below->push_back(x);
        above->push_back(x);
      }
    }
  }

  // Sutherland-Hodgman clip of every polygon to both sides of the plane.
  static void ClipSurface(const PolygonSoup& surface, int axis, double position, PolygonSoup* below,
                          PolygonSoup* above) {
    for (int p = 0; p < surface.size(); ++p) {
      const int first = surface.starts[p], end = surface.starts[p + 1];
      for (int side = 0; side < 2; ++side) {
        PolygonSoup* out = side == 0 ? below : above;
        const double sign = side == 0 ? 1.0 : -1.0;  // keep sign * (x - position) <= 0
        const size_t before = out->vertices.size();
        for (int i = first; i < end; ++i) {
          const Eigen::Vector3d& a = surface.vertices[i];
          const Eigen::Vector3d& b = surface.vertices[i + 1 < end ? i + 1 : first];
          const double sa = sign * (a[axis] - position), sb = sign * (b[axis] - position);
          if (sa <= 0.0) out->vertices.push_back(a);
          if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) {
            out->vertices.push_back(Intersect(a, b, axis, position));
          }
        }
        if (out->vertices.size() - before >= 3) {
          out->Close();
        } else {
          out->vertices.resize(before);
        }
      }
    }
  }

  // Splits at the plane that leaves the least hull volume over solid volume on its two sides,
  // with a small preference for balanced halves (when concavity cannot tell planes apart, as
  // for the first cuts of a cup, cutting near the middle beats slicing off thin slabs).
  bool Split(const Piece& piece, std::unique_ptr<Piece>* left, std::unique_ptr<Piece>* right) {
    const double h = voxels_.h();
    Eigen::Array3i first, end;
    CellRange(piece.lo, piece.hi, &first, &end);
    // Solid voxels per slab along each axis, for the volumes on each side of a plane.
    std::vector<long> slabs[3];
    for (int a = 0; a < 3; ++a) slabs[a].assign(std::max(0, end[a] - first[a]), 0);
    for (int k = first[2]; k < end[2]; ++k) {
      for (int j = first[1]; j < end[1]; ++j) {
        for (int i = first[0]; i < end[0]; ++i) {
          if (!voxels_.inside(voxels_.Index(i, j, k))) continue;
          ++slabs[0][i - first[0]];
          ++slabs[1][j - first[1]];
          ++slabs[2][k - first[2]];
        }
      }
    }
    const auto solid_below = [&](int axis, double position) {
      long count = 0;
      const int stop = std::min(end[axis], voxels_.FirstCenterAtOrAbove(axis, position));
      for (int s = first[axis]; s < stop; ++s) count += slabs[axis][s - first[axis]];
      return count * h * h * h;
    };
    std::vector<Eigen::Vector3d> below, above, points;
    const Wireframe wireframe = MakeWireframe(piece.surface);
    const auto cost = [&](int axis, double position) {
      SplitPoints(wireframe, axis, position, &below, &above);
      Eigen::Vector3d hi_below = piece.hi, lo_above = piece.lo;
      hi_below[axis] = position;
      lo_above[axis] = position;
      HullPoints(below, piece.lo, hi_below, &points);
      const double hull_below = MakeHull(points).volume_m3;
      HullPoints(above, lo_above, piece.hi, &points);
      const double hull_above = MakeHull(points).volume_m3;
      const double solid_b = solid_below(axis, position);
      const double solid_a = piece.solid_volume_m3 - solid_b;
      return (hull_below - solid_b) + (hull_above - solid_a) +
             kBalanceWeight * std::abs(solid_b - solid_a);
    };

    constexpr int kCoarse = 12;
    double best_cost = std::numeric_limits<double>::infinity();
    int best_axis = -1;
    double best_position = 0.0, best_step = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      const double extent = piece.hi[axis] - piece.lo[axis];
      if (extent < 3.0 * h) continue;  // too thin to cut again at the voxels' resolution
      const double step = extent / (kCoarse + 1);
      for (int c = 1; c <= kCoarse; ++c) {
        const double position = piece.lo[axis] + c * step;
        const double value = cost(axis, position);
        if (value < best_cost) {
          best_cost = value;
          best_axis = axis;
          best_position = position;
          best_step = step;
        }
      }
    }
    if (best_axis < 0) return false;
    // Refine between the best coarse plane's neighbours.
    constexpr int kFine = 6;
    const double centre = best_position;
    for (int f = -kFine / 2; f <= kFine / 2; ++f) {
      if (f == 0) continue;
      const double position = centre + f * best_step / (kFine / 2 + 1);
      if (position - piece.lo[best_axis] < h || piece.hi[best_axis] - position < h) continue;
      const double value = cost(best_axis, position);
      if (value < best_cost) {
        best_cost = value;
        best_position = position;
      }
    }

    *left = std::make_unique<Piece>();
    *right = std::make_unique<Piece>();
    (*left)->lo = piece.lo;
    (*left)->hi = piece.hi;
    (*left)->hi[best_axis] = best_position;
    (*right)->lo = piece.lo;
    (*right)->hi = piece.hi;
    (*right)->lo[best_axis] = best_position;
    ClipSurface(piece.surface, best_axis, best_position, &(*left)->surface, &(*right)->surface);
    Evaluate(left->get());
    Evaluate(right->get());
    return true;
  }

  static constexpr double kBalanceWeight = 0.05;

  const TriangleMesh& mesh_;
  const CollisionShapeOptions& options_;
  AxisAlignedBox box_;
  SolidVoxels voxels_;
  int next_id_ = 0;
};

// ------------------------------------------------------------------------------------------

// The body frame: centre of mass, principal axes of inertia (right-handed).
void PrincipalFrame(const MeshMassProperties& mass, Eigen::Isometry3d* X_OB,
                    Eigen::Vector3d* unit_inertia_B) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(mass.unit_inertia_O);
  Eigen::Matrix3d R_OB = solver.eigenvectors();
  if (R_OB.determinant() < 0.0) R_OB.col(2) = -R_OB.col(2);
  X_OB->setIdentity();
  X_OB->linear() = R_OB;
  X_OB->translation() = mass.p_OC;
  *unit_inertia_B = solver.eigenvalues();
}

// The hull in B, reduced to the vertex cap. Without polyhedral contacts it is shrunk by the
// margin first and reduced after, so that the cap holds for what Bullet gets (shrinking splits
// every vertex where more than three faces meet).
ConvexPart MakePart(const std::vector<Eigen::Vector3d>& hull_vertices_O,
                    const Eigen::Isometry3d& X_BO, int max_vertices,
                    const CollisionShapeOptions& options) {
  std::vector<Eigen::Vector3d> vertices_B;
  for (const Eigen::Vector3d& p_O : hull_vertices_O) vertices_B.push_back(X_BO * p_O);
  ConvexPart part;
  if (options.polyhedral_contacts) {
    part.margin_m = options.collision_margin_m;
    part.surface_offset_m = 0.0;
    part.vertices_B = ReduceHullVertices(vertices_B, max_vertices, options.hull_tolerance_m);
    return part;
  }
  Hull shrunk;
  part.margin_m = ComputeHull(vertices_B, options.collision_margin_m, &shrunk);
  part.surface_offset_m = part.margin_m;
  part.vertices_B = ReduceHullVertices(shrunk.vertices, max_vertices, options.hull_tolerance_m);
  return part;
}

void ValidateOptions(const CollisionShapeOptions& options) {
  MESHGRASP_DEMAND(options.collision_margin_m > 0.0);
  MESHGRASP_DEMAND(options.max_concavity_m > 0.0 && options.voxel_size_m > 0.0);
  MESHGRASP_DEMAND(options.max_hull_vertices >= 8 && options.max_part_vertices >= 8);
  MESHGRASP_DEMAND(options.max_parts >= 1 && options.max_voxels >= 1000);
}

}  // namespace

MeshMassProperties ComputeMeshMassProperties(const TriangleMesh& mesh) {
  // Integrals relative to the box centre, so large offsets do not cancel digits away.
  const Eigen::Vector3d r = ComputeBoundingBox(mesh).Center();
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // ∫ x dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ x xᵀ dV
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_O[t[0]] - r;
    const Eigen::Vector3d b = mesh.vertices_O[t[1]] - r;
    const Eigen::Vector3d c = mesh.vertices_O[t[2]] - r;
    // Tetrahedron (0, a, b, c): ∫ x xᵀ dV = V/20 (a aᵀ + b bᵀ + c cᵀ + s sᵀ), s = a + b + c.
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += (v / 20.0) *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MeshMassProperties mass;
  mass.volume_m3 = volume;
  if (!(volume > 0.0)) return mass;
  const Eigen::Vector3d centroid = first / volume;
  const Eigen::Matrix3d central = second - volume * centroid * centroid.transpose();
  mass.p_OC = centroid + r;
  mass.unit_inertia_O = (central.trace() * Eigen::Matrix3d::Identity() - central) / volume;
  return mass;
}

std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points) {
  return MakeHull(points).planes;
}

CollisionGeometry BuildCollisionGeometry(const TriangleMesh& mesh,
                                         const CollisionShapeOptions& options) {
  ValidateOptions(options);
  const auto start = std::chrono::steady_clock::now();
  if (mesh.triangles.empty() || mesh.vertices_O.empty()) {
    throw InputError("", "mesh", "a collision shape needs a mesh with triangles");
  }
  const MeshMassProperties mass = ComputeMeshMassProperties(mesh);
  if (!(mass.volume_m3 > 0.0)) {
    throw InputError("", "mesh",
                     "a collision shape needs a closed, outward-oriented mesh; its volume is " +
                         std::to_string(mass.volume_m3) + " m^3");
  }
  const AxisAlignedBox box = ComputeBoundingBox(mesh);
  const Hull hull = MakeHull(mesh.vertices_O);

  CollisionGeometry geometry;
  geometry.polyhedral_contacts = options.polyhedral_contacts;
  geometry.mesh_volume_m3 = mass.volume_m3;
  geometry.hull_volume_m3 = hull.volume_m3;
  const double box_volume = box.Size().prod();
  const bool is_box =
      std::abs(hull.volume_m3 - box_volume) <= options.box_volume_tolerance * box_volume &&
      std::abs(mass.volume_m3 - box_volume) <= options.box_volume_tolerance * box_volume;
  if (is_box) {
    // Bullet's box keeps its margin inside its extents, so the surface stays exact.
    geometry.kind = CollisionShapeKind::kBox;
    geometry.X_OB.setIdentity();
    geometry.X_OB.translation() = box.Center();
    const Eigen::Vector3d size = box.Size();
    geometry.box_half_extents_m = 0.5 * size;
    geometry.box_margin_m =
        std::min(options.collision_margin_m, 0.25 * geometry.box_half_extents_m.minCoeff());
    geometry.unit_inertia_B = Eigen::Vector3d(size.y() * size.y() + size.z() * size.z(),
                                              size.x() * size.x() + size.z() * size.z(),
                                              size.x() * size.x() + size.y() * size.y()) /
                              12.0;
    geometry.parts_volume_m3 = box_volume;
  } else {
    PrincipalFrame(mass, &geometry.X_OB, &geometry.unit_inertia_B);
    const Eigen::Isometry3d X_BO = geometry.X_OB.inverse();
    if (mass.volume_m3 >= options.convex_volume_ratio * hull.volume_m3) {
      geometry.kind = CollisionShapeKind::kConvexHull;
      geometry.parts.push_back(MakePart(hull.vertices, X_BO, options.max_hull_vertices, options));
      geometry.parts_volume_m3 = hull.volume_m3;
    } else {
      geometry.kind = CollisionShapeKind::kConvexDecomposition;
      Decomposer decomposer(mesh, options);
      for (const Cluster& cluster : decomposer.Run()) {
        // Slivers under a cubic millimetre carry no contact worth the cost of a child shape.
        if (cluster.hull.volume_m3 < 1e-9) continue;
        geometry.parts.push_back(
            MakePart(cluster.hull.vertices, X_BO, options.max_part_vertices, options));
        geometry.parts_volume_m3 += cluster.hull.volume_m3;
        geometry.max_concavity_m = std::max(geometry.max_concavity_m, cluster.depth_m);
      }
      MESHGRASP_DEMAND(!geometry.parts.empty());
    }
  }
  if (options.polyhedral_contacts) {
    for (const ConvexPart& part : geometry.parts) {
      btConvexHullShape shape(part.vertices_B.front().data(),
                              static_cast<int>(part.vertices_B.size()),
                              static_cast<int>(sizeof(Eigen::Vector3d)));
      shape.setMargin(part.margin_m);
      shape.initializePolyhedralFeatures();
      MESHGRASP_DEMAND(shape.getConvexPolyhedron() != nullptr);
      geometry.polyhedra.push_back(
          std::make_shared<btConvexPolyhedron>(*shape.getConvexPolyhedron()));
    }
  }
  geometry.build_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return geometry;
}

// ------------------------------------------------------------------------------------------
// The cache.

namespace {

struct CacheEntry {
  TriangleMesh mesh;
  CollisionShapeOptions options;
  std::shared_future<std::shared_ptr<const CollisionGeometry>> geometry;
  std::uint64_t last_used = 0;
};

// Bounded, least recently used out first: scenes make new distractor meshes every trial, and
// an unbounded cache would keep them all. The library's objects are used by every trial and stay.
constexpr size_t kCacheCapacity = 64;

struct Cache {
  std::mutex mutex;
  std::multimap<std::uint64_t, std::shared_ptr<CacheEntry>> entries;
  std::uint64_t clock = 0;
};

// Drops the least recently used finished entry while over capacity (worlds holding its
// geometry keep it alive; only the cache forgets it).
void Evict(Cache* cache) {
  while (cache->entries.size() > kCacheCapacity) {
    auto oldest = cache->entries.end();
    for (auto it = cache->entries.begin(); it != cache->entries.end(); ++it) {
      const bool ready =
          it->second->geometry.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
      if (ready &&
          (oldest == cache->entries.end() || it->second->last_used < oldest->second->last_used)) {
        oldest = it;
      }
    }
    if (oldest == cache->entries.end()) return;  // all still being built
    cache->entries.erase(oldest);
  }
}

Cache& TheCache() {
  static Cache* cache = new Cache();  // never destroyed: safe to use from static destructors
  return *cache;
}

void HashBytes(const void* data, size_t size, std::uint64_t* hash) {
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    *hash ^= bytes[i];
    *hash *= 1099511628211ull;  // FNV-1a
  }
}

bool SameOptions(const CollisionShapeOptions& a, const CollisionShapeOptions& b) {
  return a.collision_margin_m == b.collision_margin_m &&
         a.convex_volume_ratio == b.convex_volume_ratio &&
         a.box_volume_tolerance == b.box_volume_tolerance &&
         a.hull_tolerance_m == b.hull_tolerance_m && a.max_hull_vertices == b.max_hull_vertices &&
         a.max_part_vertices == b.max_part_vertices && a.max_concavity_m == b.max_concavity_m &&
         a.max_parts == b.max_parts && a.voxel_size_m == b.voxel_size_m &&
         a.polyhedral_contacts == b.polyhedral_contacts && a.max_voxels == b.max_voxels;
}

std::uint64_t HashKey(const TriangleMesh& mesh, const CollisionShapeOptions& options) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const Eigen::Vector3d& v : mesh.vertices_O) HashBytes(v.data(), 3 * sizeof(double), &hash);
  for (const Eigen::Vector3i& t : mesh.triangles) HashBytes(t.data(), 3 * sizeof(int), &hash);
  const double reals[] = {options.collision_margin_m,   options.convex_volume_ratio,
                          options.box_volume_tolerance, options.hull_tolerance_m,
                          options.max_concavity_m,      options.voxel_size_m};
  const int ints[] = {options.max_hull_vertices, options.max_part_vertices, options.max_parts,
                      options.max_voxels, options.polyhedral_contacts ? 1 : 0};
  HashBytes(reals, sizeof(reals), &hash);
  HashBytes(ints, sizeof(ints), &hash);
  return hash;
}

}  // namespace

std::shared_ptr<const CollisionGeometry> GetCollisionGeometry(
    const TriangleMesh& mesh, const CollisionShapeOptions& options) {
  const std::uint64_t key = HashKey(mesh, options);
  Cache& cache = TheCache();
  std::promise<std::shared_ptr<const CollisionGeometry>> promise;
  std::shared_future<std::shared_ptr<const CollisionGeometry>> geometry;
  bool build = false;
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    const auto range = cache.entries.equal_range(key);
    for (auto it = range.first; it != range.second && !geometry.valid(); ++it) {
      CacheEntry& entry = *it->second;
      // The full comparison makes a hash collision a miss instead of a wrong shape.
      if (SameOptions(entry.options, options) && entry.mesh.vertices_O == mesh.vertices_O &&
          entry.mesh.triangles == mesh.triangles) {
        geometry = entry.geometry;
        entry.last_used = ++cache.clock;
      }
    }
    if (!geometry.valid()) {
      Evict(&cache);
      auto entry = std::make_shared<CacheEntry>();
      entry->mesh = mesh;
      entry->options = options;
      entry->geometry = promise.get_future().share();
      entry->last_used = ++cache.clock;
      geometry = entry->geometry;
      cache.entries.emplace(key, std::move(entry));
      build = true;
    }
  }
  // Built outside the lock, so other meshes are served meanwhile; threads asking for this one
  // wait on the future. A failure is kept too: the same mesh would fail the same way again.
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

void ClearCollisionGeometryCache() {
  Cache& cache = TheCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  cache.entries.clear();
}

}  // namespace meshgrasp::sim
