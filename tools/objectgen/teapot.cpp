#include "tools/objectgen/teapot.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "perception/core/error.h"

namespace meshgrasp::objectgen {
namespace {

#include "tools/objectgen/newell_teapot_data.inc"

// Welding runs in Newell's units, before scaling, so that it does not depend on the scale. Points
// that should coincide (shared patch edges, duplicated control points, poles) differ only by
// rounding, ~1e-15 units; the closest distinct grid points, next to the poles, are ~4/n^2 units
// apart, which stays far above this tolerance for every allowed patch_divisions.
constexpr double kWeldToleranceUnits = 1e-9;

// Keeps the vertex count ((n + 1)^2 per patch) well inside int and the mesh inside memory.
constexpr int kMaxPatchDivisions = 1000;

struct PartPatches {
  TeapotPart part;
  std::vector<int> patches;
};

// Rim, body and bottom form one surface, so they are welded together. The handle and spout are
// welded on their own: the handle's lower end shares control point 68, (-2, 0, 0.9), with the
// body, and welding across parts would pinch the two surfaces together at that one vertex.
std::vector<PartPatches> TeapotParts() {
  return {{TeapotPart::kBody, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 28, 29, 30, 31}},
          {TeapotPart::kLid, {20, 21, 22, 23, 24, 25, 26, 27}},
          {TeapotPart::kHandle, {12, 13, 14, 15}},
          {TeapotPart::kSpout, {16, 17, 18, 19}}};
}

std::array<double, 4> CubicBernstein(double t) {
  const double s = 1.0 - t;
  return {s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t};
}

// Evaluates every patch of `patches` on an (n + 1) x (n + 1) grid and triangulates each cell so
// that triangle normals follow dP/du x dP/dv (u along a control row, v across rows), then welds
// shared edges. Degenerate triangles at the poles, where a whole control row is one point, are
// dropped by the weld.
TriangleMesh TessellatePatches(const std::vector<int>& patches, int n) {
  std::vector<std::array<double, 4>> basis(n + 1);
  for (int k = 0; k <= n; ++k) basis[k] = CubicBernstein(static_cast<double>(k) / n);

  TriangleMesh mesh;
  const int row = n + 1;
  for (int patch : patches) {
    const int first = static_cast<int>(mesh.vertices_O.size());
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) {
            const double* control = kTeapotVertices[kTeapotPatches[patch][4 * r + c]];
            p += basis[j][r] * basis[i][c] * Eigen::Vector3d(control[0], control[1], control[2]);
          }
        }
        mesh.vertices_O.push_back(p);
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const int a = first + j * row + i;
        const int b = a + 1;
        const int c = a + row + 1;
        const int d = a + row;
        mesh.triangles.emplace_back(a, b, c);
        mesh.triangles.emplace_back(a, c, d);
      }
    }
  }
  WeldVertices(&mesh, kWeldToleranceUnits);
  return mesh;
}

using Edge = std::pair<int, int>;

Edge Undirected(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

void FlipTriangle(Eigen::Vector3i* t) { std::swap((*t)[1], (*t)[2]); }

// Triangles of `mesh` sharing each undirected edge, in triangle order.
std::map<Edge, std::vector<int>> EdgeTriangles(const TriangleMesh& mesh) {
  std::map<Edge, std::vector<int>> edges;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) edges[Undirected(tri[k], tri[(k + 1) % 3])].push_back(t);
  }
  return edges;
}

// True when triangle `tri` traverses a -> b (rather than b -> a).
bool Traverses(const Eigen::Vector3i& tri, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    if (tri[k] == a && tri[(k + 1) % 3] == b) return true;
  }
  return false;
}

// Makes every edge-connected piece of `mesh` consistently oriented by a breadth-first walk over
// shared edges, keeping the first triangle of each piece as it is. With dP/du x dP/dv all 32 of
// Newell's patches happen to face outwards (measured: nothing is flipped), but the closing steps
// below depend on consistency, so it is established here rather than taken from the data's
// layout. Returns the number of triangles flipped.
int OrientConsistently(TriangleMesh* mesh) {
  const std::map<Edge, std::vector<int>> edges = EdgeTriangles(*mesh);
  for (const auto& [edge, users] : edges) MESHGRASP_DEMAND(users.size() <= 2);
  const int count = static_cast<int>(mesh->triangles.size());
  std::vector<bool> visited(count, false);
  int flipped = 0;
  for (int seed = 0; seed < count; ++seed) {
    if (visited[seed]) continue;
    visited[seed] = true;
    std::deque<int> queue = {seed};
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      const Eigen::Vector3i tri = mesh->triangles[t];
      for (int k = 0; k < 3; ++k) {
        const int a = tri[k];
        const int b = tri[(k + 1) % 3];
        for (int u : edges.at(Undirected(a, b))) {
          if (u == t) continue;
          // Consistent neighbours traverse the shared edge the other way, b -> a.
          const bool same_direction = Traverses(mesh->triangles[u], a, b);
          if (visited[u]) {
            MESHGRASP_DEMAND(!same_direction);  // a non-orientable piece: broken patch data
            continue;
          }
          if (same_direction) {
            FlipTriangle(&mesh->triangles[u]);
            ++flipped;
          }
          visited[u] = true;
          queue.push_back(u);
        }
      }
    }
  }
  return flipped;
}

struct BoundaryLoop {
  std::vector<int> vertices;  ///< in the direction the mesh's own triangles traverse them
  TeapotPart part = TeapotPart::kBody;
};

// Loops of edges used by one triangle only, found from the mesh itself. Each loop runs the way its
// triangles traverse its edges; loops start at their lowest vertex index, in increasing order.
std::vector<BoundaryLoop> FindBoundaryLoops(const TriangleMesh& mesh,
                                            const std::vector<TeapotPart>& parts) {
  const std::map<Edge, std::vector<int>> edges = EdgeTriangles(mesh);
  std::map<int, std::pair<int, int>> next;  // vertex -> (next vertex, triangle owning the edge)
  for (const auto& [edge, users] : edges) {
    if (users.size() != 1) continue;
    const int t = users[0];
    const bool forward = Traverses(mesh.triangles[t], edge.first, edge.second);
    const int from = forward ? edge.first : edge.second;
    const int to = forward ? edge.second : edge.first;
    // One outgoing boundary edge per vertex: the loops are simple, so tracing is unambiguous.
    MESHGRASP_DEMAND(next.emplace(from, std::make_pair(to, t)).second);
  }
  std::vector<BoundaryLoop> loops;
  std::map<int, bool> used;
  for (const auto& [start, step] : next) {
    if (used[start]) continue;
    BoundaryLoop loop;
    loop.part = parts[step.second];
    int v = start;
    do {
      used[v] = true;
      loop.vertices.push_back(v);
      const auto it = next.find(v);
      MESHGRASP_DEMAND(it != next.end());  // every boundary path must close on itself
      v = it->second.first;
    } while (v != start);
    loops.push_back(std::move(loop));
  }
  return loops;
}

// The vector area 1/2 sum v_i x v_{i+1} of a closed polygon; its direction says which way the
// polygon turns.
Eigen::Vector3d VectorArea(const TriangleMesh& mesh, const std::vector<int>& loop) {
  Eigen::Vector3d area = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < loop.size(); ++i) {
    area += mesh.vertices_O[loop[i]].cross(mesh.vertices_O[loop[(i + 1) % loop.size()]]);
  }
  return 0.5 * area;
}

void AddTriangle(int a, int b, int c, TriangleMesh* mesh, std::vector<TeapotPart>* parts) {
  mesh->triangles.emplace_back(a, b, c);
  parts->push_back(TeapotPart::kClosure);
}

// Joins two boundary loops that run in opposite senses around a common band (the rim's inner edge
// and the lid's lower edge) with a strip of triangles. The strip walks `outer` backwards and
// `inner` forwards, so both advance the same way around and every strip edge on a loop is
// traversed opposite to the loop's own triangles. At each step it advances along whichever loop
// gives the shorter new diagonal, so loops with different vertex counts also close.
void ZipLoops(const std::vector<int>& outer, const std::vector<int>& inner, TriangleMesh* mesh,
              std::vector<TeapotPart>* parts) {
  std::vector<int> p(outer.rbegin(), outer.rend());
  const auto& v = mesh->vertices_O;
  // Start the inner walk at the vertex nearest the outer walk's start (first one on ties).
  int start = 0;
  for (int i = 1; i < static_cast<int>(inner.size()); ++i) {
    if ((v[inner[i]] - v[p[0]]).norm() < (v[inner[start]] - v[p[0]]).norm()) start = i;
  }
  std::vector<int> q(inner.begin() + start, inner.end());
  q.insert(q.end(), inner.begin(), inner.begin() + start);

  const int n = static_cast<int>(p.size());
  const int m = static_cast<int>(q.size());
  int k = 0;
  int l = 0;
  while (k < n || l < m) {
    const int pk = p[k % n];
    const int pk1 = p[(k + 1) % n];
    const int ql = q[l % m];
    const int ql1 = q[(l + 1) % m];
    const bool advance_p = l == m || (k < n && (v[pk1] - v[ql]).norm() <= (v[pk] - v[ql1]).norm());
    if (advance_p) {
      AddTriangle(pk, pk1, ql, mesh, parts);
      ++k;
    } else {
      AddTriangle(ql, pk, ql1, mesh, parts);
      ++l;
    }
  }
}

// Closes an open tube end with a fan around the loop's vertex centroid; the fan traverses the
// loop's edges opposite to the tube's triangles, so it is oriented like the tube. The tube ends
// here are planar and convex, so the fan does not fold.
void CapLoop(const std::vector<int>& loop, TriangleMesh* mesh, std::vector<TeapotPart>* parts) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int v : loop) centroid += mesh->vertices_O[v];
  centroid /= static_cast<double>(loop.size());
  const int c = static_cast<int>(mesh->vertices_O.size());
  mesh->vertices_O.push_back(centroid);
  for (size_t i = 0; i < loop.size(); ++i) {
    AddTriangle(c, loop[(i + 1) % loop.size()], loop[i], mesh, parts);
  }
}

// Labels each triangle with its edge-connected component (union-find over shared edges; a vertex
// shared by two closed surfaces does not join them). Components are numbered by first triangle.
std::vector<int> EdgeComponents(const TriangleMesh& mesh, int* component_count) {
  const int count = static_cast<int>(mesh.triangles.size());
  std::vector<int> parent(count);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&parent](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [edge, users] : EdgeTriangles(mesh)) {
    for (size_t i = 1; i < users.size(); ++i) {
      const int a = find(users[0]);
      const int b = find(users[i]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> component(count);
  std::map<int, int> number;
  for (int t = 0; t < count; ++t) {
    const auto it = number.emplace(find(t), static_cast<int>(number.size())).first;
    component[t] = it->second;
  }
  *component_count = static_cast<int>(number.size());
  return component;
}

}  // namespace

TeapotMesh MakeUtahTeapot(const TeapotParams& params) {
  if (!(std::isfinite(params.scale_m_per_unit) && params.scale_m_per_unit > 0.0)) {
    throw InputError("", "TeapotParams.scale_m_per_unit",
                     "must be a finite number > 0, got " + std::to_string(params.scale_m_per_unit));
  }
  if (params.patch_divisions < 2 || params.patch_divisions > kMaxPatchDivisions) {
    throw InputError("", "TeapotParams.patch_divisions",
                     "must be in [2, " + std::to_string(kMaxPatchDivisions) + "], got " +
                         std::to_string(params.patch_divisions));
  }

  TeapotMesh result;
  TriangleMesh& mesh = result.mesh;
  std::vector<TeapotPart>& parts = result.parts;
  std::map<TeapotPart, std::pair<int, int>> triangle_range;  // part -> [first, end)
  for (const PartPatches& part : TeapotParts()) {
    TriangleMesh piece = TessellatePatches(part.patches, params.patch_divisions);
    OrientConsistently(&piece);
    const int first = AppendMesh(piece, &mesh);
    parts.resize(mesh.triangles.size(), part.part);
    triangle_range[part.part] = {first, static_cast<int>(mesh.triangles.size())};
  }

  // Expected openings: the rim's inner edge, the lid's lower edge, both ends of the handle and of
  // the spout. Anything else means the data or the tessellation is broken.
  std::vector<BoundaryLoop> loops = FindBoundaryLoops(mesh, parts);
  std::map<TeapotPart, std::vector<int>> loops_of_part;
  for (int i = 0; i < static_cast<int>(loops.size()); ++i) {
    loops_of_part[loops[i].part].push_back(i);
  }
  MESHGRASP_DEMAND(loops.size() == 6);
  MESHGRASP_DEMAND(loops_of_part[TeapotPart::kBody].size() == 1);
  MESHGRASP_DEMAND(loops_of_part[TeapotPart::kLid].size() == 1);
  MESHGRASP_DEMAND(loops_of_part[TeapotPart::kHandle].size() == 2);
  MESHGRASP_DEMAND(loops_of_part[TeapotPart::kSpout].size() == 2);

  // The rim loop and the lid loop are coaxial circles at z = 2.4. Stitched into one outward
  // surface they must turn in opposite senses; if they turn the same way, the lid (still a
  // separate surface) is flipped as a whole.
  std::vector<int>& rim_loop = loops[loops_of_part[TeapotPart::kBody][0]].vertices;
  std::vector<int>& lid_loop = loops[loops_of_part[TeapotPart::kLid][0]].vertices;
  if (VectorArea(mesh, rim_loop).dot(VectorArea(mesh, lid_loop)) > 0.0) {
    const auto [first, end] = triangle_range[TeapotPart::kLid];
    for (int t = first; t < end; ++t) FlipTriangle(&mesh.triangles[t]);
    std::reverse(lid_loop.begin(), lid_loop.end());
  }
  ZipLoops(rim_loop, lid_loop, &mesh, &parts);
  for (TeapotPart tube : {TeapotPart::kHandle, TeapotPart::kSpout}) {
    for (int i : loops_of_part[tube]) CapLoop(loops[i].vertices, &mesh, &parts);
  }

  // Every component is now closed and consistently oriented; make each one face outwards.
  int component_count = 0;
  const std::vector<int> component = EdgeComponents(mesh, &component_count);
  std::vector<double> six_volume(component_count, 0.0);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    six_volume[component[t]] +=
        mesh.vertices_O[tri[0]].dot(mesh.vertices_O[tri[1]].cross(mesh.vertices_O[tri[2]]));
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (six_volume[component[t]] < 0.0) FlipTriangle(&mesh.triangles[t]);
  }

  for (Eigen::Vector3d& v : mesh.vertices_O) v *= params.scale_m_per_unit;
  MESHGRASP_DEMAND(parts.size() == mesh.triangles.size());
  MESHGRASP_DEMAND(CheckWatertight(mesh).watertight);
  return result;
}

}  // namespace meshgrasp::objectgen
