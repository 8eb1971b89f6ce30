// The paper's Algorithm 2 (RANSAC over FPFH correspondences, then classic ICP) in its written
// form and in a faster form, and PCL's SampleConsensusPrerejective for comparison.
// GCC 12 reports a false -Warray-bounds inside Eigen's float Umeyama, instantiated here by PCL's
// SampleConsensusPrerejective (an SSE load of a 3-vector); it is not in our code.
#pragma GCC diagnostic ignored "-Warray-bounds"
#include <pcl/registration/sample_consensus_prerejective.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/core/stopwatch.h"
#include "perception/registration/registration.h"
#include "perception/registration/registration_internal.h"

namespace meshgrasp {
namespace {

using internal::CloudKdTree;

// Row-normalised descriptors as a matrix, so cosine similarities of all pairs are one product.
Eigen::MatrixXf NormalisedFeatures(const std::vector<FpfhDescriptor>& features) {
  Eigen::MatrixXf matrix(33, static_cast<Eigen::Index>(features.size()));
  for (size_t i = 0; i < features.size(); ++i) {
    const float norm = features[i].norm();
    matrix.col(static_cast<Eigen::Index>(i)) =
        norm > 0.0f ? Eigen::VectorXf(features[i] / norm) : Eigen::VectorXf::Zero(33);
  }
  return matrix;
}

struct Pair {
  int model = -1;
  int scene = -1;
};

// A hypothesis with its count of also-inliers.
struct Hypothesis {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  int also_inliers = -1;
};

// Final stage shared by both variants: refine the best hypothesis with classic ICP (the paper's
// Classic-ICP(R * Model, PointCloud); R <- R_icp R, t <- R_icp t + t_icp is the composition ICP
// returns), then judge the result.
RegistrationResult Finish(const CloudKdTree& model_tree, const PointCloud& scene,
                          const Hypothesis& best, int iterations, int correspondences,
                          double ransac_ms, const RansacOptions& ransac, const IcpOptions& icp,
                          bool point_to_plane = false) {
  RegistrationResult result;
  result.ransac_iterations = iterations;
  result.correspondences = correspondences;
  result.ransac_ms = ransac_ms;
  if (best.also_inliers < 3) {
    // No transform found: the paper's identity case, reported as such.
    result.status = RegistrationStatus::kNeedsNewViewpoint;
    return result;
  }
  IcpOptions classic = icp;
  classic.variant =
      point_to_plane ? IcpOptions::Variant::kWithNormals : IcpOptions::Variant::kClassic;
  const RegistrationResult refined =
      internal::RefineIcpWithTree(model_tree, scene, best.X_CM, classic);
  result.status = refined.status;
  result.X_CM = refined.X_CM;
  result.fitness = refined.fitness;
  result.inlier_rmse_m = refined.inlier_rmse_m;
  result.icp_iterations = refined.icp_iterations;
  result.icp_ms = refined.icp_ms;
  if (result.status == RegistrationStatus::kOk && result.fitness < ransac.min_fitness) {
    result.status = RegistrationStatus::kNeedsNewViewpoint;
  }
  return result;
}

// Algorithm 2 as written.
RegistrationResult RegisterPaper(const ModelFeatures& model, const PointCloud& scene,
                                 const std::vector<FpfhDescriptor>& scene_features,
                                 const RansacOptions& ransac, const IcpOptions& icp) {
  const auto start = std::chrono::steady_clock::now();
  const CloudKdTree model_tree(model.cloud);
  const Eigen::MatrixXf model_f = NormalisedFeatures(model.features);
  const Eigen::MatrixXf scene_f = NormalisedFeatures(scene_features);
  const int n_model = static_cast<int>(model.cloud.size());
  const int n_scene = static_cast<int>(scene.size());
  const int subset = std::min({ransac.subset_size, n_model, n_scene});
  const int an = ransac.an > 0 ? ransac.an : std::max(3, static_cast<int>(0.3 * subset));
  Random random(ransac.seed);
  Hypothesis best;
  int iteration = 0;
  std::vector<int> mrs(subset), pcrs(subset);
  std::vector<Eigen::Vector3d> from, to;
  for (; iteration < ransac.mi; ++iteration) {
    // mrs <- Random-Select(Model); pcrs <- Random-Select(PointCloud).
    for (int& index : mrs) index = random.Index(n_model);
    for (int& index : pcrs) index = random.Index(n_scene);
    // similar-pairs: each model point with its most similar scene point, if above sim.
    from.clear();
    to.clear();
    std::vector<char> paired(subset, 0);
    for (int a = 0; a < subset; ++a) {
      float best_similarity = static_cast<float>(ransac.sim);
      int best_b = -1;
      for (int b = 0; b < subset; ++b) {
        const float similarity = model_f.col(mrs[a]).dot(scene_f.col(pcrs[b]));
        if (similarity > best_similarity) {
          best_similarity = similarity;
          best_b = b;
        }
      }
      if (best_b < 0) continue;
      paired[a] = 1;
      from.push_back(model.cloud.points[mrs[a]]);
      to.push_back(scene.points[pcrs[best_b]]);
    }
    if (from.size() < 3) continue;
    const Eigen::Isometry3d X_CM = EstimateRigidTransform(from, to);
    if (!internal::IsFinite(X_CM)) continue;
    // alsoinliers: points of mrs - inliers within mad of pcrs under (R, t).
    int also = 0;
    for (int a = 0; a < subset; ++a) {
      if (paired[a]) continue;
      const Eigen::Vector3d p = X_CM * model.cloud.points[mrs[a]];
      for (int b = 0; b < subset; ++b) {
        if ((p - scene.points[pcrs[b]]).squaredNorm() < ransac.mad * ransac.mad) {
          ++also;
          break;
        }
      }
    }
    if (also > best.also_inliers) best = {X_CM, also};
    if (also > an) {
      ++iteration;
      break;
    }
  }
  return Finish(model_tree, scene, best, iteration, 0, MillisecondsSince(start), ransac, icp);
}

// Indices of at most `count` points of a cloud of `size`, spread by a seeded draw (all of them
// when the cloud is small enough). Sorted, so the subset keeps the cloud's order.
std::vector<int> SpreadSubset(int size, int count, std::uint64_t seed) {
  std::vector<int> indices(size);
  for (int i = 0; i < size; ++i) indices[i] = i;
  if (size <= count) return indices;
  Random random(seed);
  for (int i = 0; i < count; ++i) std::swap(indices[i], indices[i + random.Index(size - i)]);
  indices.resize(count);
  std::sort(indices.begin(), indices.end());
  return indices;
}

// The turns a refined pose is tried at, about the model's centroid: the 23 quarter-turn
// rotations of a cube other than identity (a box's faces, an object on its side or upside down),
// and the eighth-turns about z, upright and upside down (a cup's handle, a teapot's spout; the
// annotated models stand on z). 31 in all.
const std::vector<Eigen::Matrix3d>& TurnSet() {
  static const std::vector<Eigen::Matrix3d> turns = [] {
    std::vector<Eigen::Matrix3d> out;
    const auto add = [&](const Eigen::Matrix3d& R) {
      for (const Eigen::Matrix3d& other : out) {
        if ((other - R).cwiseAbs().maxCoeff() < 1e-6) return;
      }
      out.push_back(R);
    };
    const Eigen::Matrix3d flip =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    // Cube group: any z direction (six), then four quarter-turns about it.
    const Eigen::Matrix3d to_z[6] = {
        Eigen::Matrix3d::Identity(),
        flip,
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
        Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
        Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix()};
    for (const Eigen::Matrix3d& base : to_z) {
      for (int k = 0; k < 4; ++k) {
        add(base * Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix());
      }
    }
    for (int k = 0; k < 4; ++k) {
      const Eigen::Matrix3d eighth =
          Eigen::AngleAxisd(M_PI / 4 + k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      add(eighth);
      add(flip * eighth);
    }
    out.erase(out.begin());  // identity: the pose itself
    return out;
  }();
  return turns;
}

PointCloud Select(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  for (int i : indices) {
    out.points.push_back(cloud.points[i]);
    if (cloud.HasNormals()) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

// What every round of the fast form shares: retries draw new samples from the same pairs.
struct FastInputs {
  FastInputs(const ModelFeatures& model, const PointCloud& scene,
             const std::vector<FpfhDescriptor>& scene_features, const RansacOptions& ransac)
      : model_tree(model.cloud) {
    const std::vector<int> subset = RegistrationPoints(static_cast<int>(scene.size()), ransac);
    scene_subset = Select(scene, subset);
    thinned = subset.size() < scene.size();
    std::vector<FpfhDescriptor> subset_features;
    for (int i : subset) subset_features.push_back(scene_features[i]);
    // Each scene point's most similar model point: products of normalised descriptors, a block
    // of scene points at a time so that each block's similarities (a column per scene point)
    // stay in cache while their maxima are read.
    const Eigen::MatrixXf model_features = NormalisedFeatures(model.features);  // 33 x model
    const Eigen::MatrixXf scene_features_n = NormalisedFeatures(subset_features);
    constexpr Eigen::Index kBlock = 32;
    Eigen::MatrixXf similarity;
    for (Eigen::Index first = 0; first < scene_features_n.cols(); first += kBlock) {
      const Eigen::Index count = std::min(kBlock, scene_features_n.cols() - first);
      similarity.noalias() = model_features.transpose() * scene_features_n.middleCols(first, count);
      for (Eigen::Index c = 0; c < count; ++c) {
        Eigen::Index m = 0;
        const float best = similarity.col(c).maxCoeff(&m);
        if (best > ransac.sim) {
          pairs.push_back({static_cast<int>(m), static_cast<int>(first + c)});
        }
      }
    }
  }
  CloudKdTree model_tree;
  PointCloud scene_subset;  ///< the RegistrationPoints of the caller's seed (retries keep them)
  bool thinned = false;     ///< scene_subset is smaller than the scene
  std::vector<Pair> pairs;
};

// One round of the faster form: 3-point samples of the correspondences with edge-length
// prerejection, the promising hypotheses judged by how much of the scene they explain, then the
// competing ICP starts. `score` (optional) receives the winner's fitness x agreement.
RegistrationResult RegisterFast(const ModelFeatures& model, const PointCloud& scene,
                                const FastInputs& inputs, const RansacOptions& ransac,
                                const IcpOptions& icp, const RgbdFrame* view,
                                double* score = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  const CloudKdTree& model_tree = inputs.model_tree;
  const PointCloud& scene_subset = inputs.scene_subset;
  const std::vector<Pair>& pairs = inputs.pairs;
  const int n_pairs = static_cast<int>(pairs.size());
  // Hypotheses that explain many pairs are then scored on a fixed spread sample of the scene:
  // with flat or symmetric shapes (a box's faces) most pairs are wrong, and the pair count alone
  // prefers a wrong pose that happens to agree with many of them.
  const std::vector<int> probe = SpreadSubset(static_cast<int>(scene_subset.size()),
                                              ransac.probe_points, ransac.seed ^ 0x9e37);
  const auto probe_fitness = [&](const Eigen::Isometry3d& X_CM) {
    const Eigen::Isometry3d X_MC = X_CM.inverse();
    int inliers = 0;
    int index = 0;
    double squared = 0.0;
    for (int i : probe) {
      if (model_tree.Nearest(X_MC * scene_subset.points[i], &index, &squared) &&
          squared < ransac.mad * ransac.mad) {
        ++inliers;
      }
    }
    return static_cast<double>(inliers) / std::max<size_t>(1, probe.size());
  };
  // Scene-to-model fitness alone cannot tell a segment lying on a face of the model from one that
  // is that face: a box's narrow side fits inside its large face. So the model points that would
  // face the camera under a hypothesis must be seen too (coverage); the score is the product.
  const CloudKdTree scene_tree(scene_subset);
  const std::vector<int> model_probe = SpreadSubset(static_cast<int>(model.cloud.size()),
                                                    ransac.probe_points * 2, ransac.seed ^ 0x7f4a);
  const auto coverage = [&](const Eigen::Isometry3d& X_CM) {
    int facing = 0, seen = 0, index = 0;
    double squared = 0.0;
    for (int i : model_probe) {
      const Eigen::Vector3d p = X_CM * model.cloud.points[i];
      if (model.cloud.HasNormals() && (X_CM.linear() * model.cloud.normals[i]).dot(-p) <= 0.0)
        continue;
      ++facing;
      seen += scene_tree.Nearest(p, &index, &squared) && squared < 4.0 * ransac.mad * ransac.mad;
    }
    return facing > 0 ? static_cast<double>(seen) / facing : 0.0;
  };
  // With the frame at hand, the model is held against the depth image instead (a free-space
  // test): a model point that faces the camera and projects onto a reading more than
  // free_space_m behind it says the camera sees through where the model claims surface. A
  // reading in front of it is an occluder (another object, or the model itself) and says
  // nothing. The share of points the readings confirm tells a cup's handle turned to the seen
  // side (it would hide the table), an upside-down cup (its base would hide its inside) and a
  // teapot with handle and spout swapped from the right pose, where coverage of the segment
  // within 2 mad cannot.
  std::vector<int> all_model_points(model.cloud.size());
  for (size_t i = 0; i < all_model_points.size(); ++i) all_model_points[i] = static_cast<int>(i);
  const auto consistency = [&](const Eigen::Isometry3d& X_CM, const std::vector<int>& points) {
    const CameraIntrinsics& K = view->intrinsics;
    int supported = 0, violated = 0;
    for (int i : points) {
      const Eigen::Vector3d p = X_CM * model.cloud.points[i];
      if (!(p.z() > 0.0)) continue;
      if (model.cloud.HasNormals() && (X_CM.linear() * model.cloud.normals[i]).dot(-p) <= 0.0) {
        continue;  // faces away
      }
      const Eigen::Vector2d uv = K.Project(p);
      const long u = std::lround(uv.x()), v = std::lround(uv.y());
      if (u < 0 || v < 0 || u >= K.width_px || v >= K.height_px) continue;
      const float z = view->Depth(static_cast<int>(u), static_cast<int>(v));
      if (!(z > 0.0f)) continue;  // no reading (0 or NaN)
      const double behind = z - p.z();
      if (behind > ransac.free_space_m) {
        ++violated;
      } else if (behind >= -ransac.free_space_m) {
        ++supported;
      }
    }
    return static_cast<double>(supported) / (supported + violated + 1.0);
  };
  const bool use_view = view != nullptr && ransac.free_space_check;
  // How well the model's seen side agrees with the view: the free-space test when the frame is
  // given, else coverage of the segment. `all` = every model point, else the spread probe.
  const auto agreement = [&](const Eigen::Isometry3d& X_CM, bool all) {
    if (!use_view) return coverage(X_CM);
    return consistency(X_CM, all ? all_model_points : model_probe);
  };
  // The upright prior: 1 for a pose whose model z axis is within the tolerance of up, else 0.
  const bool has_up = ransac.upright_axis_C.squaredNorm() > 0.0;
  const Eigen::Vector3d up = has_up ? ransac.upright_axis_C.normalized() : Eigen::Vector3d::UnitZ();
  const double min_up_cos = std::cos(ransac.upright_tolerance_rad);
  const auto plausible = [&](const Eigen::Isometry3d& X_CM) {
    return !has_up || X_CM.linear().col(2).dot(up) >= min_up_cos ? 1.0 : 0.0;
  };
  Hypothesis best;
  double best_fitness = -1.0;
  double best_score = -1.0;
  int best_pair_inliers = 0;
  // The few best distinct hypotheses: each is refined by ICP and the refined poses compete, since
  // ICP can turn the second-best sample into the better pose (a box's faces make several nearly
  // equal starts).
  struct Scored {
    Hypothesis hypothesis;
    double score = 0.0;
  };
  std::vector<Scored> top;
  const auto remember = [&](const Hypothesis& hypothesis, double score) {
    for (Scored& other : top) {
      const double angle =
          Eigen::AngleAxisd(other.hypothesis.X_CM.linear().transpose() * hypothesis.X_CM.linear())
              .angle();
      if (angle < 0.2 &&
          (other.hypothesis.X_CM.translation() - hypothesis.X_CM.translation()).norm() < 0.02) {
        if (score > other.score) other = {hypothesis, score};
        return;
      }
    }
    top.push_back({hypothesis, score});
    std::sort(top.begin(), top.end(),
              [](const Scored& a, const Scored& b) { return a.score > b.score; });
    if (static_cast<int>(top.size()) > ransac.refined_hypotheses) top.pop_back();
  };
  int iteration = 0;
  if (n_pairs >= 3) {
    const int an = ransac.an > 0 ? ransac.an : std::max(3, static_cast<int>(0.3 * n_pairs));
    const double mad_squared = ransac.mad * ransac.mad;
    Random random(ransac.seed);
    int needed = ransac.mi;  // shrinks with the standard RANSAC bound as the inlier ratio grows
    std::vector<Eigen::Vector3d> from(3), to(3);
    for (; iteration < std::min(ransac.mi, needed); ++iteration) {
      const int i0 = random.Index(n_pairs), i1 = random.Index(n_pairs), i2 = random.Index(n_pairs);
      if (i0 == i1 || i1 == i2 || i0 == i2) continue;
      const Pair sample[3] = {pairs[i0], pairs[i1], pairs[i2]};
      for (int a = 0; a < 3; ++a) {
        from[a] = model.cloud.points[sample[a].model];
        to[a] = scene_subset.points[sample[a].scene];
      }
      bool consistent = true;
      for (int a = 0; a < 3 && consistent; ++a) {
        const int b = (a + 1) % 3;
        const double edge_model = (from[a] - from[b]).norm();
        const double edge_scene = (to[a] - to[b]).norm();
        const double shorter = std::min(edge_model, edge_scene);
        const double longer = std::max(edge_model, edge_scene);
        // A rigid motion keeps lengths; also reject nearly coincident points (no stable fit).
        consistent = longer > 2.0 * ransac.mad && shorter >= ransac.edge_similarity * longer;
      }
      if (!consistent) continue;
      const Eigen::Isometry3d X_CM = EstimateRigidTransform(from, to);
      if (!internal::IsFinite(X_CM)) continue;
      int also = -3;  // the three sampled pairs are inliers, not also-inliers
      for (const Pair& pair : pairs) {
        also += (X_CM * model.cloud.points[pair.model] - scene_subset.points[pair.scene])
                    .squaredNorm() < mad_squared;
      }
      if (also < 3 || also + 3 < ransac.probe_ratio * best_pair_inliers) continue;
      const double fitness = probe_fitness(X_CM);
      if (also + 3 > best_pair_inliers) {
        best_pair_inliers = also + 3;
        const double ratio = static_cast<double>(best_pair_inliers) / n_pairs;
        const double miss = 1.0 - ratio * ratio * ratio;
        if (miss <= 0.0) {
          needed = 0;
        } else if (miss < 1.0) {
          needed = static_cast<int>(std::ceil(std::log(1.0 - ransac.confidence) / std::log(miss)));
        }
      }
      if (fitness >= ransac.probe_ratio * best_fitness) {
        best_fitness = std::max(best_fitness, fitness);
        const double score = fitness * agreement(X_CM, false) * plausible(X_CM);
        remember({X_CM, also}, score);
        if (score > best_score) {
          best_score = score;
          best = {X_CM, also};
        }
      }
      if (also > an) {
        ++iteration;
        break;
      }
    }
  }
  const double ransac_ms = MillisecondsSince(start);
  // The starts that compete: the best distinct RANSAC hypotheses refined by the paper's classic
  // ICP (and by point-to-plane ICP), and the centroid start.
  struct Start {
    Hypothesis hypothesis;
    bool point_to_plane = false;
  };
  std::vector<Start> starts;
  for (const Scored& scored : top) starts.push_back({scored.hypothesis, false});
  if (ransac.point_to_plane_too) {
    for (const Scored& scored : top) starts.push_back({scored.hypothesis, true});
  }
  const CentroidSphere model_sphere = ComputeCentroidSphere(model.cloud);
  const Eigen::Vector3d& model_centroid = model_sphere.centroid;
  // The centroid start and the turns compete even when RANSAC found no transform: on a cup's
  // smooth body every scene descriptor's best match falls on a dozen model points (475 pairs, 13
  // distinct model points), so no three pairs agree, yet the shape is plain to ICP. Their fits
  // are judged by min_fitness like any other.
  const int start_support = std::max(3, best.also_inliers);
  std::vector<Start> deeper_starts;  // tried only when the others fit poorly (below)
  if (ransac.centroid_start) {
    Eigen::Vector3d scene_centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : scene_subset.points) scene_centroid += p;
    scene_centroid /= static_cast<double>(std::max<size_t>(1, scene_subset.size()));
    Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
    X_CM.translation() = scene_centroid - model_centroid;
    starts.push_back({{X_CM, start_support}, true});
    // The camera sees the near side only, so the object's centre lies behind the centroid of what
    // it sees, by up to its radius (a can seen from above: its top, 61 mm above its centre).
    const double radius = model_sphere.radius_m;
    const Eigen::Vector3d ray = scene_centroid.normalized();
    for (int k = 1; k <= ransac.centroid_depth_starts && ray.allFinite(); ++k) {
      Eigen::Isometry3d X_deeper = X_CM;
      X_deeper.translation() += ray * (radius * k / ransac.centroid_depth_starts);
      deeper_starts.push_back({{X_deeper, start_support}, true});
    }
  }
  RegistrationResult result;  // kNeedsNewViewpoint until a start refines to a fit
  result.ransac_iterations = iteration;
  result.correspondences = n_pairs;
  result.ransac_ms = ransac_ms;
  double result_score = -1.0;
  double icp_ms = 0.0;  // every refinement, screened or not
  const auto judge = [&](const RegistrationResult& r) {
    return r.status == RegistrationStatus::kOk
               ? r.fitness * agreement(r.X_CM, true) * plausible(r.X_CM)
               : -1.0;
  };
  // Refines one start to convergence and keeps it when it scores better.
  const auto compete = [&](const Hypothesis& hypothesis, bool point_to_plane,
                           const IcpOptions& options) {
    RegistrationResult other = Finish(model_tree, scene_subset, hypothesis, iteration, n_pairs,
                                      ransac_ms, ransac, options, point_to_plane);
    icp_ms += other.icp_ms;
    const double other_score = judge(other);
    if (other_score > result_score) {
      result = other;
      result_score = other_score;
    }
  };
  // Refines `candidates`: each in full when there are no more than `finalists` of them (or no
  // screening), else a few ICP iterations on the probe points from every one tell the promising
  // ones, and only those go on to converge (a start that ends far off tends to use all
  // max_iterations getting there).
  IcpOptions screen = icp;
  screen.max_iterations = std::max(1, ransac.screen_iterations);
  IcpOptions converge = icp;
  if (ransac.converge_iterations > 0) {
    converge.max_iterations = std::min(icp.max_iterations, ransac.converge_iterations);
  }
  const PointCloud probe_cloud = Select(scene_subset, probe);
  const auto refine = [&](const std::vector<Start>& candidates, int finalists) {
    if (ransac.screen_iterations <= 0 || static_cast<int>(candidates.size()) <= finalists) {
      for (const Start& s : candidates) compete(s.hypothesis, s.point_to_plane, converge);
      return;
    }
    std::vector<std::pair<double, Start>> screened;
    for (const Start& s : candidates) {
      const RegistrationResult early = Finish(model_tree, probe_cloud, s.hypothesis, iteration,
                                              n_pairs, ransac_ms, ransac, screen, s.point_to_plane);
      icp_ms += early.icp_ms;
      if (early.status != RegistrationStatus::kOk) continue;
      screened.push_back(
          {judge(early), {{early.X_CM, s.hypothesis.also_inliers}, s.point_to_plane}});
    }
    std::stable_sort(screened.begin(), screened.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (int k = 0; k < std::min<int>(finalists, screened.size()); ++k) {
      compete(screened[k].second.hypothesis, screened[k].second.point_to_plane, converge);
    }
  };
  refine(starts, ransac.screen_finalists);
  // Only when no start fits the segment: on a cup with its handle hidden, the deeper starts' turn
  // of the body scores as well as the right one and cost 2 of 12 views their turn.
  if (result.status != RegistrationStatus::kOk || result.fitness < ransac.retry_below_fitness) {
    refine(deeper_starts, 1);
  }
  if (ransac.turned_hypotheses > 0 && result.status == RegistrationStatus::kOk) {
    const Eigen::Vector3d& centroid = model_centroid;
    std::vector<Scored> turned;
    // Every third probe point is enough to settle a translation.
    constexpr size_t kSettleStride = 3;
    const auto settle_on_probe = [&](Eigen::Isometry3d X_CM) {
      std::vector<Eigen::Vector3d> from, to;
      const double reach_squared = 9.0 * ransac.mad * ransac.mad;
      for (int step = 0; step < ransac.turn_settle_steps; ++step) {
        const Eigen::Isometry3d X_MC = X_CM.inverse();
        from.clear();
        to.clear();
        int index = 0;
        double squared = 0.0;
        for (size_t k = 0; k < probe.size(); k += kSettleStride) {
          const Eigen::Vector3d& p = scene_subset.points[probe[k]];
          if (model_tree.Nearest(X_MC * p, &index, &squared) && squared < reach_squared) {
            from.push_back(model.cloud.points[index]);
            to.push_back(p);
          }
        }
        if (from.size() < 3) break;
        const Eigen::Isometry3d next = EstimateRigidTransform(from, to);
        if (!internal::IsFinite(next)) break;
        const Eigen::Isometry3d step_motion = next * X_CM.inverse();
        X_CM = next;
        if (step_motion.translation().norm() < 0.1 * ransac.mad &&
            Eigen::AngleAxisd(step_motion.linear()).angle() < 0.01) {
          break;  // settled
        }
      }
      return X_CM;
    };
    const auto add_turn = [&](const Eigen::Matrix3d& R) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = R;
      T.translation() = centroid - R * centroid;
      // A turn about the centroid leaves the translation as it suited the old pose (a box's
      // centre sits elsewhere once its sides swap), so a few cheap point-to-point steps on the
      // probe settle it before the turn is judged.
      const Eigen::Isometry3d X_CM = settle_on_probe(result.X_CM * T);
      turned.push_back(
          {{X_CM, start_support}, probe_fitness(X_CM) * agreement(X_CM, false) * plausible(X_CM)});
    };
    for (const Eigen::Matrix3d& R : TurnSet()) add_turn(R);
    std::stable_sort(turned.begin(), turned.end(),
                     [](const Scored& a, const Scored& b) { return a.score > b.score; });
    std::vector<Start> turn_starts;
    for (int k = 0; k < std::min<int>(ransac.turned_hypotheses, turned.size()); ++k) {
      turn_starts.push_back({turned[k].hypothesis, ransac.point_to_plane_too});
    }
    refine(turn_starts, 1);
  }
  if (result.status == RegistrationStatus::kOk ||
      result.status == RegistrationStatus::kNeedsNewViewpoint) {
    if (result.fitness > 0.0 && inputs.thinned) {
      // Judge the refined pose on the whole segment.
      const internal::AlignmentScore score =
          internal::ScoreAlignment(model_tree, scene, result.X_CM, icp.inlier_distance_m);
      result.fitness = score.fitness;
      result.inlier_rmse_m = score.inlier_rmse_m;
      result.status = result.fitness < ransac.min_fitness ? RegistrationStatus::kNeedsNewViewpoint
                                                          : RegistrationStatus::kOk;
    }
  }
  result.icp_ms = icp_ms;
  result.correspondences = n_pairs;
  result.ransac_iterations = iteration;
  result.ransac_ms = ransac_ms;
  if (score != nullptr) *score = result.status == RegistrationStatus::kOk ? result_score : 0.0;
  return result;
}

bool CheckInputs(const ModelFeatures& model, const PointCloud& scene,
                 const std::vector<FpfhDescriptor>& scene_features, RegistrationResult* result) {
  MESHGRASP_DEMAND(model.features.size() == model.cloud.size());
  MESHGRASP_DEMAND(scene_features.size() == scene.size());
  if (static_cast<int>(model.cloud.size()) < internal::kMinRegistrationPoints ||
      static_cast<int>(scene.size()) < internal::kMinRegistrationPoints) {
    result->status = RegistrationStatus::kTooFewPoints;
    return false;
  }
  return true;
}

}  // namespace

std::vector<int> RegistrationPoints(int scene_size, const RansacOptions& ransac) {
  if (ransac.variant == RansacOptions::Variant::kPaper)
    return SpreadSubset(scene_size, scene_size, 0);
  // A large segment (a box seen close up: thousands of points) is thinned to a spread subset
  // for correspondences and ICP; the final score uses every point.
  return SpreadSubset(scene_size, ransac.max_scene_points, ransac.seed ^ 0x51ce);
}

void RansacOptions::Validate() const {
  const auto fail = [](const char* field, const std::string& message) {
    throw InputError("", std::string("RansacOptions.") + field, message);
  };
  if (!(sim >= -1.0 && sim < 1.0)) fail("sim", "must be in [-1, 1), got " + std::to_string(sim));
  if (!(std::isfinite(mad) && mad > 0.0))
    fail("mad", "must be positive, got " + std::to_string(mad));
  if (mi < 1) fail("mi", "must be at least 1, got " + std::to_string(mi));
  if (an < 0) fail("an", "must not be negative, got " + std::to_string(an));
  if (subset_size < 3) fail("subset_size", "must be at least 3");
  if (!(edge_similarity > 0.0 && edge_similarity <= 1.0))
    fail("edge_similarity", "must be in (0, 1]");
  if (!(confidence > 0.0 && confidence < 1.0)) fail("confidence", "must be in (0, 1)");
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) fail("min_fitness", "must be in [0, 1]");
  if (max_scene_points < 3) fail("max_scene_points", "must be at least 3");
  if (probe_points < 3) fail("probe_points", "must be at least 3");
  if (!(probe_ratio >= 0.0 && probe_ratio <= 1.0)) fail("probe_ratio", "must be in [0, 1]");
  if (refined_hypotheses < 1) fail("refined_hypotheses", "must be at least 1");
  if (turned_hypotheses < 0 || turned_hypotheses > 31) fail("turned_hypotheses", "must be 0..31");
  if (retries < 0 || retries > 10) fail("retries", "must be 0..10");
  if (!(std::isfinite(free_space_m) && free_space_m > 0.0)) {
    fail("free_space_m", "must be positive, got " + std::to_string(free_space_m));
  }
  if (screen_iterations < 0) fail("screen_iterations", "must not be negative");
  if (screen_finalists < 1) fail("screen_finalists", "must be at least 1");
  if (converge_iterations < 0) fail("converge_iterations", "must not be negative");
  if (centroid_depth_starts < 0 || centroid_depth_starts > 10) {
    fail("centroid_depth_starts", "must be 0..10");
  }
  if (turn_settle_steps < 0 || turn_settle_steps > 50) fail("turn_settle_steps", "must be 0..50");
  if (!upright_axis_C.allFinite()) fail("upright_axis_C", "must be finite");
  if (!(upright_tolerance_rad > 0.0 && upright_tolerance_rad <= M_PI)) {
    fail("upright_tolerance_rad", "must be in (0, pi]");
  }
  if (!(retry_below_score >= 0.0 && retry_below_score <= 1.0)) {
    fail("retry_below_score", "must be in [0, 1]");
  }
  if (!(retry_below_fitness >= 0.0 && retry_below_fitness <= 1.0)) {
    fail("retry_below_fitness", "must be in [0, 1]");
  }
}

RegistrationResult RegisterFpfhRansac(const ModelFeatures& model, const PointCloud& scene,
                                      const std::vector<FpfhDescriptor>& scene_features,
                                      const RansacOptions& ransac, const IcpOptions& icp,
                                      const RgbdFrame* view) {
  ransac.Validate();
  icp.Validate();
  RegistrationResult result;
  if (!CheckInputs(model, scene, scene_features, &result)) return result;
  if (view != nullptr) {
    MESHGRASP_DEMAND(view->depth_m.size() ==
                     static_cast<size_t>(view->width()) * static_cast<size_t>(view->height()));
  }
  if (ransac.variant == RansacOptions::Variant::kPaper) {
    return RegisterPaper(model, scene, scene_features, ransac, icp);
  }
  double score = 0.0;
  const auto start = std::chrono::steady_clock::now();
  const FastInputs inputs(model, scene, scene_features, ransac);
  const double inputs_ms = MillisecondsSince(start);  // the pairs: counted as RANSAC time
  result = RegisterFast(model, scene, inputs, ransac, icp, view, &score);
  // A poor fit is often a RANSAC round that stopped on a wrong consensus: draw again.
  Random reseed(ransac.seed ^ 0x2545f4914f6cdd1dULL);
  // With the frame, a fit that leaves much of the model unconfirmed by the depth image is poor
  // too (a cup fitted across its body: fitness 0.98, two thirds of its seen side confirmed).
  const bool scored_on_view = view != nullptr && ransac.free_space_check;
  const auto poor = [&](const RegistrationResult& r, double s) {
    return r.fitness < ransac.retry_below_fitness ||
           (scored_on_view && s < ransac.retry_below_score);
  };
  for (int retry = 0; retry < ransac.retries && poor(result, score); ++retry) {
    RansacOptions again = ransac;
    again.seed = reseed.Fork();
    double other_score = 0.0;
    RegistrationResult other = RegisterFast(model, scene, inputs, again, icp, view, &other_score);
    other.ransac_ms += result.ransac_ms;
    other.icp_ms += result.icp_ms;
    other.ransac_iterations += result.ransac_iterations;
    if (other_score > score) {
      result = other;
      score = other_score;
    } else {
      result.ransac_ms = other.ransac_ms;
      result.icp_ms = other.icp_ms;
      result.ransac_iterations = other.ransac_iterations;
    }
  }
  result.ransac_ms += inputs_ms;
  result.score = result.status == RegistrationStatus::kOk ? score : 0.0;
  return result;
}

RegistrationResult RegisterPrerejective(const ModelFeatures& model, const PointCloud& scene,
                                        const std::vector<FpfhDescriptor>& scene_features,
                                        const RansacOptions& ransac, const IcpOptions& icp) {
  ransac.Validate();
  icp.Validate();
  RegistrationResult result;
  if (!CheckInputs(model, scene, scene_features, &result)) return result;
  const auto start = std::chrono::steady_clock::now();
  const CloudKdTree model_tree(model.cloud);
  // Model (source) onto scene (target): the estimate is X_CM directly.
  pcl::SampleConsensusPrerejective<internal::PclPoint, internal::PclPoint, pcl::FPFHSignature33>
      align;
  align.setInputSource(internal::ToPcl(model.cloud));
  align.setSourceFeatures(internal::ToPclFeatures(model.features));
  align.setInputTarget(internal::ToPcl(scene));
  align.setTargetFeatures(internal::ToPclFeatures(scene_features));
  align.setMaximumIterations(ransac.mi);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(3);
  align.setSimilarityThreshold(static_cast<float>(ransac.edge_similarity));
  align.setMaxCorrespondenceDistance(ransac.mad);
  align.setInlierFraction(0.25f);
  internal::PclCloud aligned;
  // PCL draws with std::rand: seed it from the caller's seed so runs repeat.
  std::srand(static_cast<unsigned>(ransac.seed));
  align.align(aligned);
  Hypothesis best;
  if (align.hasConverged()) {
    const Eigen::Isometry3d X_CM = internal::ToIsometry(align.getFinalTransformation());
    if (internal::IsFinite(X_CM)) best = {X_CM, static_cast<int>(align.getInliers().size())};
  }
  return Finish(model_tree, scene, best, ransac.mi, static_cast<int>(scene.size()),
                MillisecondsSince(start), ransac, icp);
}

}  // namespace meshgrasp
