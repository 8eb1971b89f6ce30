#include "sim/physics/convex_decomposition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <utility>

#include "sim/physics/solid_voxels.h"
#include "sim/physics/surface_clipping.h"

namespace meshgrasp::sim {
namespace {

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

// A merge of clusters a < b under consideration.
struct MergeCandidate {
  int a = 0, b = 0;
  Hull hull;
  double added_m3 = 0.0;  // empty space the merged hull adds
  // The gap is only measured when the candidate comes up, and first only against
  // max_concavity_m: kUnknown, then kWithin or kBeyond (depth_m a lower bound), or kExact.
  enum class Depth { kUnknown, kWithin, kBeyond, kExact } state = Depth::kUnknown;
  double depth_m = 0.0;
};

// A cutting plane x[axis] = position and what it costs.
struct Cut {
  int axis = -1;
  double position = 0.0;
  double step = 0.0;  // the spacing of the coarse planes it was chosen among
  double cost = std::numeric_limits<double>::infinity();
};

// Cells whose boxes touch or overlap (within rounding) make the clusters adjacent.
bool Touch(const Cluster& a, const Cluster& b) {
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

// The voxel size: options.voxel_size_m, coarsened so that the grid has at most max_voxels cells.
double VoxelSize(const AxisAlignedBox& box, const CollisionShapeOptions& options) {
  double h = options.voxel_size_m;
  const Eigen::Vector3d size = box.Size() + Eigen::Vector3d::Constant(2.0 * h);
  const double cells = size.prod() / (h * h * h);
  if (cells > options.max_voxels) h *= std::cbrt(cells / options.max_voxels);
  return h;
}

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
  static constexpr double kBalanceWeight = 0.05;

  // ---- Splitting -------------------------------------------------------------------------------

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

  // Splits at the plane that leaves the least hull volume over solid volume on its two sides,
  // with a small preference for balanced halves (when concavity cannot tell planes apart, as
  // for the first cuts of a cup, cutting near the middle beats slicing off thin slabs).
  bool Split(const Piece& piece, std::unique_ptr<Piece>* left, std::unique_ptr<Piece>* right) {
    CutCost cost(*this, piece);
    Cut cut = BestCoarseCut(piece, cost);
    if (cut.axis < 0) return false;
    RefineCut(piece, cost, &cut);

    *left = std::make_unique<Piece>();
    *right = std::make_unique<Piece>();
    (*left)->lo = piece.lo;
    (*left)->hi = piece.hi;
    (*left)->hi[cut.axis] = cut.position;
    (*right)->lo = piece.lo;
    (*right)->hi = piece.hi;
    (*right)->lo[cut.axis] = cut.position;
    ClipSurface(piece.surface, cut.axis, cut.position, &(*left)->surface, &(*right)->surface);
    Evaluate(left->get());
    Evaluate(right->get());
    return true;
  }

  // The cost of cutting one piece at x[axis] = position: the empty space the hulls on its two
  // sides add over the solid there, plus kBalanceWeight times the solid volumes' difference.
  class CutCost {
   public:
    CutCost(const Decomposer& decomposer, const Piece& piece)
        : decomposer_(decomposer), piece_(piece), wireframe_(MakeWireframe(piece.surface)) {
      const SolidVoxels& voxels = decomposer.voxels_;
      decomposer.CellRange(piece.lo, piece.hi, &first_, &end_);
      // Solid voxels per slab along each axis, for the volumes on each side of a plane.
      for (int a = 0; a < 3; ++a) slabs_[a].assign(std::max(0, end_[a] - first_[a]), 0);
      for (int k = first_[2]; k < end_[2]; ++k) {
        for (int j = first_[1]; j < end_[1]; ++j) {
          for (int i = first_[0]; i < end_[0]; ++i) {
            if (!voxels.inside(voxels.Index(i, j, k))) continue;
            ++slabs_[0][i - first_[0]];
            ++slabs_[1][j - first_[1]];
            ++slabs_[2][k - first_[2]];
          }
        }
      }
    }

    double operator()(int axis, double position) {
      SplitPoints(wireframe_, axis, position, &below_, &above_);
      Eigen::Vector3d hi_below = piece_.hi, lo_above = piece_.lo;
      hi_below[axis] = position;
      lo_above[axis] = position;
      decomposer_.HullPoints(below_, piece_.lo, hi_below, &points_);
      const double hull_below = MakeHull(points_).volume_m3;
      decomposer_.HullPoints(above_, lo_above, piece_.hi, &points_);
      const double hull_above = MakeHull(points_).volume_m3;
      const double solid_b = SolidBelow(axis, position);
      const double solid_a = piece_.solid_volume_m3 - solid_b;
      return (hull_below - solid_b) + (hull_above - solid_a) +
             kBalanceWeight * std::abs(solid_b - solid_a);
    }

   private:
    double SolidBelow(int axis, double position) const {
      const SolidVoxels& voxels = decomposer_.voxels_;
      const double h = voxels.h();
      long count = 0;
      const int stop = std::min(end_[axis], voxels.FirstCenterAtOrAbove(axis, position));
      for (int s = first_[axis]; s < stop; ++s) count += slabs_[axis][s - first_[axis]];
      return count * h * h * h;
    }

    const Decomposer& decomposer_;
    const Piece& piece_;
    const Wireframe wireframe_;
    Eigen::Array3i first_, end_;
    std::vector<long> slabs_[3];
    std::vector<Eigen::Vector3d> below_, above_, points_;  // scratch
  };

  // The cheapest of kCoarse evenly spaced planes along each axis the piece is thick enough to
  // cut; axis -1 when it is too thin along all three.
  Cut BestCoarseCut(const Piece& piece, CutCost& cost) const {
    constexpr int kCoarse = 12;
    const double h = voxels_.h();
    Cut best;
    for (int axis = 0; axis < 3; ++axis) {
      const double extent = piece.hi[axis] - piece.lo[axis];
      if (extent < 3.0 * h) continue;  // too thin to cut again at the voxels' resolution
      const double step = extent / (kCoarse + 1);
      for (int c = 1; c <= kCoarse; ++c) {
        const double position = piece.lo[axis] + c * step;
        const double value = cost(axis, position);
        if (value < best.cost) {
          best.cost = value;
          best.axis = axis;
          best.position = position;
          best.step = step;
        }
      }
    }
    return best;
  }

  // Refines the cut between the best coarse plane's neighbours, on the same axis.
  void RefineCut(const Piece& piece, CutCost& cost, Cut* cut) const {
    constexpr int kFine = 6;
    const double h = voxels_.h();
    const double centre = cut->position;
    for (int f = -kFine / 2; f <= kFine / 2; ++f) {
      if (f == 0) continue;
      const double position = centre + f * cut->step / (kFine / 2 + 1);
      if (position - piece.lo[cut->axis] < h || piece.hi[cut->axis] - position < h) continue;
      const double value = cost(cut->axis, position);
      if (value < cut->cost) {
        cut->cost = value;
        cut->position = position;
      }
    }
  }

  // ---- Merging ---------------------------------------------------------------------------------

  // Greedy merging of touching clusters: while there are more than max_parts, the merges with
  // the shallowest gaps; then every merge that keeps the gap within max_concavity_m, cheapest
  // (least added empty volume) first.
  std::vector<Cluster> Merge(std::vector<Piece> pieces) const {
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
      const int best = ChooseMerge(clusters, count > options_.max_parts, &candidates);
      if (best < 0) break;
      MergeCandidate merge = std::move(candidates[best]);
      ApplyMerge(std::move(merge), &clusters, &alive, &candidates);
      --count;
    }
    std::vector<Cluster> result;
    for (size_t c = 0; c < clusters.size(); ++c) {
      if (alive[c]) result.push_back(std::move(clusters[c]));
    }
    return result;
  }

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

  // The index of the next merge, or -1 for none. Over the part budget (`over`), every gap is
  // measured exactly and the shallowest wins (ties: the least added volume); else the cheapest
  // candidate whose gap, measured when it comes up, stays within max_concavity_m.
  int ChooseMerge(const std::vector<Cluster>& clusters, bool over,
                  std::vector<MergeCandidate>* candidates) const {
    if (over) {
      for (MergeCandidate& candidate : *candidates) Measure(clusters, true, &candidate);
    }
    while (true) {
      int best = -1;
      for (int c = 0; c < static_cast<int>(candidates->size()); ++c) {
        const MergeCandidate& candidate = (*candidates)[c];
        if (!over && Beyond(candidate)) continue;
        if (best < 0) {
          best = c;
          continue;
        }
        const MergeCandidate& incumbent = (*candidates)[best];
        const bool better = over ? (candidate.depth_m != incumbent.depth_m
                                        ? candidate.depth_m < incumbent.depth_m
                                        : candidate.added_m3 < incumbent.added_m3)
                                 : candidate.added_m3 < incumbent.added_m3;
        if (better) best = c;  // strict: ties keep the earlier (lower-index) pair
      }
      if (best < 0 || over) return best;
      Measure(clusters, false, &(*candidates)[best]);
      if (!Beyond((*candidates)[best])) return best;
    }
  }

  // Merges cluster merge.b into merge.a, drops the candidates of either and considers the merged
  // cluster with each live cluster it touches.
  void ApplyMerge(MergeCandidate merge, std::vector<Cluster>* clusters, std::vector<bool>* alive,
                  std::vector<MergeCandidate>* candidates) const {
    Cluster& target = (*clusters)[merge.a];
    Cluster& source = (*clusters)[merge.b];
    target.hull = std::move(merge.hull);
    target.depth_m = merge.depth_m;
    target.box = {target.box.min.cwiseMin(source.box.min), target.box.max.cwiseMax(source.box.max)};
    target.cells.insert(target.cells.end(), source.cells.begin(), source.cells.end());
    (*alive)[merge.b] = false;
    candidates->erase(std::remove_if(candidates->begin(), candidates->end(),
                                     [&](const MergeCandidate& c) {
                                       return c.a == merge.a || c.b == merge.a || c.a == merge.b ||
                                              c.b == merge.b;
                                     }),
                      candidates->end());
    for (int other = 0; other < static_cast<int>(clusters->size()); ++other) {
      if (other == merge.a || !(*alive)[other] || !Touch(target, (*clusters)[other])) continue;
      candidates->push_back(
          Consider(*clusters, std::min(merge.a, other), std::max(merge.a, other)));
    }
  }

  // ---- Judging a piece -------------------------------------------------------------------------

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
          const Eigen::Array3i block(bi, bj, bk);
          const Eigen::Array3i from = first.max(block * b);
          const Eigen::Array3i to = end.min((block + 1) * b);
          bool inside = true;
          if (BlockOutside(planes, from, to, &inside)) continue;
          const bool whole_block = (from == block * b).all() && (to == (block + 1) * b).all();
          if (inside && whole_block) {
            deepest2 = voxels_.block_distance2(bi, bj, bk);
            continue;
          }
          DeepestInRange(planes, from, to, inside, &deepest2, &last_plane);
        }
      }
    }
    // The distance to the nearest inside centre overstates the gap to the surface by about half
    // a cell.
    return deepest2 > 0.0f ? (std::sqrt(static_cast<double>(deepest2)) - 0.5) * h : 0.0;
  }

  // Whether the box of the voxel centres in [from, to) lies outside one of the hull's planes;
  // if not, `inside` says whether it lies inside all of them.
  bool BlockOutside(const std::vector<Eigen::Vector4d>& planes, const Eigen::Array3i& from,
                    const Eigen::Array3i& to, bool* inside) const {
    Eigen::Vector3d centre, half;
    for (int a = 0; a < 3; ++a) {
      const double c0 = voxels_.Center(a, from[a]), c1 = voxels_.Center(a, to[a] - 1);
      centre[a] = 0.5 * (c0 + c1);
      half[a] = 0.5 * (c1 - c0);
    }
    *inside = true;
    for (const Eigen::Vector4d& plane : planes) {
      const double reach = plane.head<3>().cwiseAbs().dot(half);
      const double offset = plane.head<3>().dot(centre) - plane[3];
      if (offset - reach > 0.0) return true;
      if (offset + reach > 0.0) *inside = false;
    }
    return false;
  }

  // Raises `deepest2` to the largest distance2 of an empty voxel centre in [from, to) inside the
  // hull (all of them when `inside`), trying the plane that rejected the last centre first.
  void DeepestInRange(const std::vector<Eigen::Vector4d>& planes, const Eigen::Array3i& from,
                      const Eigen::Array3i& to, bool inside, float* deepest2,
                      size_t* last_plane) const {
    for (int k = from[2]; k < to[2]; ++k) {
      for (int j = from[1]; j < to[1]; ++j) {
        for (int i = from[0]; i < to[0]; ++i) {
          const long v = voxels_.Index(i, j, k);
          if (voxels_.inside(v) || voxels_.distance2(v) <= *deepest2) continue;
          const Eigen::Vector3d c(voxels_.Center(0, i), voxels_.Center(1, j), voxels_.Center(2, k));
          if (!inside) {
            const Eigen::Vector4d& hint = planes[*last_plane];
            if (hint.head<3>().dot(c) > hint[3]) continue;
            bool in_hull = true;
            for (size_t p = 0; p < planes.size(); ++p) {
              if (planes[p].head<3>().dot(c) > planes[p][3]) {
                in_hull = false;
                *last_plane = p;
                break;
              }
            }
            if (!in_hull) continue;
          }
          *deepest2 = voxels_.distance2(v);
        }
      }
    }
  }

  const TriangleMesh& mesh_;
  const CollisionShapeOptions& options_;
  AxisAlignedBox box_;
  SolidVoxels voxels_;
  int next_id_ = 0;
};

}  // namespace

std::vector<DecompositionPart> DecomposeConvex(const TriangleMesh& mesh,
                                               const CollisionShapeOptions& options) {
  std::vector<DecompositionPart> parts;
  for (Cluster& cluster : Decomposer(mesh, options).Run()) {
    DecompositionPart part;
    part.hull = std::move(cluster.hull);
    part.depth_m = cluster.depth_m;
    parts.push_back(std::move(part));
  }
  return parts;
}

}  // namespace meshgrasp::sim
