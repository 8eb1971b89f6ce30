#include "sim/physics/solid_voxels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace meshgrasp::sim {
namespace {

// Felzenszwalb & Huttenlocher's 1D squared distance transform of `f` into `d` (`v` and `z` are
// scratch of the lower envelope's parabolas and their boundaries).
void DistanceTransform1D(const std::vector<float>& f, std::vector<int>* v, std::vector<float>* z,
                         std::vector<float>* d) {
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

}  // namespace

SolidVoxels::SolidVoxels(const TriangleMesh& mesh, const AxisAlignedBox& box, double h)
    : mesh_(mesh), h_(h) {
  origin_ = box.min - Eigen::Vector3d::Constant(h);
  for (int a = 0; a < 3; ++a) {
    n_[a] = static_cast<int>(std::ceil((box.max[a] - box.min[a]) / h)) + 2;
  }
  BinTriangles();
  Fill();
  ComputeDistances();
  ComputeBlockMaxima();
}

bool SolidVoxels::Inside(const Eigen::Vector3d& p) const {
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

bool SolidVoxels::Crossing(int t, double x, double y, double* z, int* sign) const {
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

void SolidVoxels::BinTriangles() {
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

void SolidVoxels::Fill() {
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
void SolidVoxels::ComputeDistances() {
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

void SolidVoxels::ComputeBlockMaxima() {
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

}  // namespace meshgrasp::sim
