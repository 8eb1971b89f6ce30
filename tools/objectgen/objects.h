#pragma once
// The five object models of the paper (cup, can, teapot, box, bottle) generated from parameters,
// with their grasp regions and grasp frames. Sizes are real-world, in metres, chosen so each object
// has grasps that an 85 mm parallel-jaw gripper can take. Every object's frame O has z up and its
// base on z = 0; the body axis of the round objects is the z axis.

#include <string>
#include <vector>

#include "perception/model/object_model.h"
#include "tools/objectgen/teapot.h"

namespace meshgrasp::objectgen {

struct CupParams {
  double outer_radius_bottom_m = 0.036;
  double outer_radius_top_m = 0.040;
  double height_m = 0.095;
  double wall_m = 0.004;    ///< wall thickness, horizontal
  double bottom_m = 0.007;  ///< floor thickness
  double handle_tube_radius_m = 0.006;
  double handle_outreach_m = 0.032;   ///< furthest the handle's centreline gets from the wall
  double handle_half_span_m = 0.030;  ///< half the vertical distance between its attachments
  double handle_center_z_m = 0.052;
  int angular_segments = 72;
};

struct CanParams {
  double radius_m = 0.033;  ///< a 330 ml can: 66 mm across
  double height_m = 0.122;
  double chamfer_m = 0.004;
  int angular_segments = 72;
};

struct BoxParams {
  // A cracker box: thin enough (60 mm) for the gripper across its large faces.
  double thickness_m = 0.060;  ///< along x
  double width_m = 0.160;      ///< along y
  double height_m = 0.210;     ///< along z
  double cell_m = 0.010;
};

struct BottleParams {
  double body_radius_m = 0.034;
  double body_height_m = 0.150;   ///< top of the cylindrical body
  double shoulder_top_m = 0.195;  ///< where the shoulder meets the neck
  double neck_radius_m = 0.013;
  double neck_top_m = 0.222;
  double cap_radius_m = 0.0155;
  double height_m = 0.245;  ///< top of the cap
  int angular_segments = 72;
};

struct ObjectParams {
  CupParams cup;
  CanParams can;
  TeapotParams teapot;
  BoxParams box;
  BottleParams bottle;
};

/// A generated object: the model (mesh, regions, frames, mass, friction, symmetry; class id and
/// name set) and the bounding box its parameters imply, for checking the mesh against them.
struct GeneratedObject {
  ObjectModel model;
  AxisAlignedBox expected_box;
};

GeneratedObject MakeCup(const CupParams& params);
GeneratedObject MakeCan(const CanParams& params);
GeneratedObject MakeTeapot(const TeapotParams& params);
GeneratedObject MakeBox(const BoxParams& params);
GeneratedObject MakeBottle(const BottleParams& params);

/// All five, in class-id order: cup 1, can 2, teapot 3, box 4, bottle 5.
std::vector<GeneratedObject> MakeAllObjects(const ObjectParams& params = {});

/// Writes NAME.ply and NAME.json for each object into `directory` (created if missing).
void WriteObjects(const std::vector<GeneratedObject>& objects, const std::string& directory);

}  // namespace meshgrasp::objectgen
