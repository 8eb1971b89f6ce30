#pragma once
// Objects and poses for physics tests: the committed library's objects by name, and an
// orientation lifted so that the mesh's lowest vertex sits at a chosen height above the table
// top.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "perception/model/object_library.h"
#include "perception/model/object_model.h"

namespace meshgrasp::testing {

/// The committed library's objects (objects_test checks it equals the generator's output),
/// loaded once.
inline const std::vector<ObjectModel>& Objects() {
  static const std::vector<ObjectModel>* objects =
      new std::vector<ObjectModel>(LoadDefaultObjectLibrary().objects());
  return *objects;
}

/// The library's object `name`; a test failure (and the first object) when there is none.
inline const ObjectModel& Object(const std::string& name) {
  for (const ObjectModel& object : Objects()) {
    if (object.name == name) return object;
  }
  ADD_FAILURE() << "no object " << name;
  return Objects().front();
}

/// The lowest world z of the model's vertices under X_WO.
inline double MinZ(const ObjectModel& model, const Eigen::Isometry3d& X_WO) {
  double z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p_O : model.mesh.vertices_O) z = std::min(z, (X_WO * p_O).z());
  return z;
}

/// Orientation R_WO at xy_m, lifted so that the lowest vertex is `height_m` above the table top.
inline Eigen::Isometry3d Above(const ObjectModel& model, const Eigen::Matrix3d& R_WO,
                               const Eigen::Vector2d& xy_m, double height_m,
                               double table_top_z_m = 0.0) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = R_WO;
  X_WO.translation() << xy_m, 0.0;
  X_WO.translation().z() = table_top_z_m + height_m - MinZ(model, X_WO);
  return X_WO;
}

}  // namespace meshgrasp::testing
