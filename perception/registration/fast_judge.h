#pragma once
// The fast form's judge: how well a pose of the model explains the view. Scene-to-model fitness
// on a probe of the scene, times the agreement of the model's seen side with the view (the
// free-space test against the depth image when the frame is given, else coverage of the
// segment), times the upright prior's plausibility, times (with the view's colour holes) how well
// the posed model's silhouette explains the pixels without depth that the colour image labels.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "perception/registration/fast_problem.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// Built once per round (its probes are drawn from the round's seed); every score is a pure
/// function of the pose.
class HypothesisJudge {
 public:
  /// `problem` and the view's frame must outlive the judge.
  HypothesisJudge(const FastProblem& problem, const RegistrationView& view, std::uint64_t seed);

  /// The share of the probe's scene points with a model point within mad under X_CM. The probe
  /// (probe_points scene points spread by a seeded draw) is fixed, so that with flat or
  /// symmetric shapes (a box's faces), where most pairs are wrong and the pair count alone
  /// prefers a wrong pose that agrees with many of them, the scene decides.
  double ProbeFitness(const Eigen::Isometry3d& X_CM) const;

  /// Scene-to-model fitness alone cannot tell a segment lying on a face of the model from one
  /// that is that face: a box's narrow side fits inside its large face. So the model points
  /// that would face the camera under X_CM (of the model probe) must be seen too: the share of
  /// them with a scene point within 2 mad.
  double Coverage(const Eigen::Isometry3d& X_CM) const;

  /// The free-space test, with the frame: a model point of `points` that faces the camera and
  /// projects onto a reading more than free_space_m behind it says the camera sees through where
  /// the model claims surface; a reading in front of it is an occluder (another object, or the
  /// model itself) and says nothing. Returns supported / (supported + violated + 1). It tells a
  /// cup's handle turned to the seen side (it would hide the table), an upside-down cup (its
  /// base would hide its inside) and a teapot with handle and spout swapped from the right pose,
  /// where coverage of the segment cannot. Needs the frame.
  double FreeSpaceConsistency(const Eigen::Isometry3d& X_CM, const std::vector<int>& points) const;

  /// How well the model's seen side agrees with the view: FreeSpaceConsistency when the frame is
  /// given and free_space_check holds, else Coverage. `all` = every model point, else the model
  /// probe (a spread sample of 2 x probe_points).
  double Agreement(const Eigen::Isometry3d& X_CM, bool all) const;

  /// With the view's colour_holes (pixels without depth that the colour image gives to the
  /// object, a cup's handle in the projector's shadow, or to the background): 1 - (the object
  /// holes the model's silhouette under X_CM leaves uncovered + the background holes it covers)
  /// / (the segment's pixels + the object holes), at least 0. The silhouette is every point of
  /// the dense surface (else of the model cloud), splatted over the pixels its spacing spans.
  /// Depth says nothing of a part that is in the shadow; a pose that leaves the colour image's
  /// object pixels there unexplained (the handle turned behind the body) loses to one that puts
  /// the part where the camera sees it. 1 without colour holes.
  double ColourExplained(const Eigen::Isometry3d& X_CM) const;
  /// The view has colour holes that ColourExplained reads.
  bool HasColourHoles() const { return !object_holes_.empty(); }

  /// The upright prior: 1 for a pose whose model z axis is within upright_tolerance_rad of the
  /// view's upright axis (or with no axis given), else 0.
  double Plausible(const Eigen::Isometry3d& X_CM) const;

  /// A hypothesis's score on the probes, from its ProbeFitness: fitness x Agreement (model probe)
  /// x Plausible.
  double ProbeScore(const Eigen::Isometry3d& X_CM, double probe_fitness) const {
    return probe_fitness * Agreement(X_CM, false) * Plausible(X_CM);
  }

  /// A refined result's score: its fitness x Agreement (every model point) x Plausible x
  /// ColourExplained; -1 unless its status is kOk.
  double Judge(const RegistrationResult& refined) const;

  /// The probe: indices into FastProblem::scene_C.
  const std::vector<int>& probe() const { return probe_; }

 private:
  const FastProblem& problem_;
  const RegistrationView view_;   ///< a copy: a pointer and a vector
  std::vector<int> probe_;        ///< into problem_.scene_C
  CloudKdTree scene_tree_;        ///< over problem_.scene_C
  std::vector<int> model_probe_;  ///< into problem_.model_M
  std::vector<int> all_model_points_;
  bool use_view_ = false;
  /// The view's colour holes: their pixels (row-major indices) and bounding box; the silhouette's
  /// points and their mean spacing (m), which sets the splat.
  std::vector<int> object_holes_, background_holes_;
  int holes_x0_ = 0, holes_y0_ = 0, holes_w_ = 0, holes_h_ = 0;
  const PointCloud* silhouette_ = nullptr;
  double silhouette_spacing_m_ = 0.0;
  bool has_up_ = false;
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ();
  double min_up_cos_ = 1.0;
};

}  // namespace meshgrasp
