#include "sim/physics/physics_world.h"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "perception/core/error.h"
#include "sim/physics/bullet_world_internal.h"
#include "sim/physics/collision_geometry_cache.h"
#include "sim/physics/collision_shapes.h"

namespace meshgrasp::sim {
namespace {

std::string Show(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void Require(bool ok, const std::string& field, const std::string& what, double value) {
  if (!ok) {
    throw InputError("", field, "must be " + what + ", got " + Show(value));
  }
}

void ValidateTable(const TableDescription& table) {
  Require(std::isfinite(table.size_m.x()) && table.size_m.x() > 0.0 &&
              std::isfinite(table.size_m.y()) && table.size_m.y() > 0.0,
          "TableDescription.size_m", "positive and finite",
          std::min(table.size_m.x(), table.size_m.y()));
  Require(std::isfinite(table.thickness_m) && table.thickness_m > 0.0,
          "TableDescription.thickness_m", "positive and finite", table.thickness_m);
  Require(std::isfinite(table.top_z_m), "TableDescription.top_z_m", "finite", table.top_z_m);
  Require(std::isfinite(table.friction) && table.friction >= 0.0, "TableDescription.friction",
          "non-negative and finite", table.friction);
}

// The Bullet shape of one object from its cached geometry. Shapes are made per world (cheap:
// they copy at most a few thousand vertices) rather than shared, so that no two worlds, perhaps
// on different threads, ever touch the same Bullet object.
void MakeShapes(const CollisionGeometry& geometry, PhysicsWorld::Impl::Object* object) {
  const bool polyhedral = geometry.polyhedral_contacts;
  const auto make_hull = [&geometry](int index) {
    const ConvexPart& part = geometry.parts[index];
    auto hull = std::make_unique<btConvexHullShape>(part.vertices_B.front().data(),
                                                    static_cast<int>(part.vertices_B.size()),
                                                    static_cast<int>(sizeof(Eigen::Vector3d)));
    hull->setMargin(part.margin_m);
    hull->recalcLocalAabb();
    // A copy of the features computed once with the geometry.
    if (geometry.polyhedral_contacts) hull->setPolyhedralFeatures(*geometry.polyhedra[index]);
    return hull;
  };
  switch (geometry.kind) {
    case CollisionShapeKind::kBox: {
      auto box = std::make_unique<btBoxShape>(ToBullet(geometry.box_half_extents_m));
      box->setMargin(geometry.box_margin_m);  // inside the extents: the faces stay exact
      if (polyhedral) box->initializePolyhedralFeatures();
      object->shapes.push_back(std::move(box));
      break;
    }
    case CollisionShapeKind::kConvexHull:
      object->shapes.push_back(make_hull(0));
      break;
    case CollisionShapeKind::kConvexDecomposition: {
      auto compound =
          std::make_unique<btCompoundShape>(true, static_cast<int>(geometry.parts.size()));
      for (int part = 0; part < static_cast<int>(geometry.parts.size()); ++part) {
        object->shapes.push_back(make_hull(part));
        // Part vertices are already in B: no child offset.
        btTransform identity;
        identity.setIdentity();
        compound->addChildShape(identity, object->shapes.back().get());
      }
      object->shapes.push_back(std::move(compound));
      break;
    }
  }
  object->shape = object->shapes.back().get();
}

}  // namespace

void PhysicsOptions::Validate() const {
  Require(std::isfinite(time_step_s) && time_step_s > 0.0, "PhysicsOptions.time_step_s",
          "positive and finite", time_step_s);
  Require(std::isfinite(gravity_mps2) && gravity_mps2 >= 0.0, "PhysicsOptions.gravity_mps2",
          "non-negative and finite", gravity_mps2);
  // Over a centimetre, margins round off the cup's 4 mm wall and the gripper's pads.
  Require(
      std::isfinite(collision_margin_m) && collision_margin_m > 0.0 && collision_margin_m <= 0.01,
      "PhysicsOptions.collision_margin_m", "in (0, 0.01] m", collision_margin_m);
  Require(solver_iterations >= 1, "PhysicsOptions.solver_iterations", "at least 1",
          solver_iterations);
  Require(
      std::isfinite(rolling_friction_m) && rolling_friction_m >= 0.0 && rolling_friction_m <= 0.01,
      "PhysicsOptions.rolling_friction_m", "in [0, 0.01] m", rolling_friction_m);
  Require(std::isfinite(settle_speed_mps) && settle_speed_mps > 0.0,
          "PhysicsOptions.settle_speed_mps", "positive and finite", settle_speed_mps);
  Require(std::isfinite(settle_angular_speed_radps) && settle_angular_speed_radps > 0.0,
          "PhysicsOptions.settle_angular_speed_radps", "positive and finite",
          settle_angular_speed_radps);
  Require(std::isfinite(settle_hold_s) && settle_hold_s >= 0.0, "PhysicsOptions.settle_hold_s",
          "non-negative and finite", settle_hold_s);
  Require(std::isfinite(max_settle_time_s) && max_settle_time_s >= 0.0,
          "PhysicsOptions.max_settle_time_s", "non-negative and finite", max_settle_time_s);
}

namespace {

// The collision geometry AddObject gives `model` under `options`, from `cache`.
std::shared_ptr<const CollisionGeometry> GeometryOf(const ObjectModel& model,
                                                    const PhysicsOptions& options,
                                                    CollisionGeometryCache* cache) {
  CollisionShapeOptions shape_options;
  shape_options.collision_margin_m = options.collision_margin_m;
  try {
    return cache->Get(model.mesh, shape_options);
  } catch (const InputError& error) {
    throw InputError(model.mesh_path.empty() ? model.annotation_path : model.mesh_path, "mesh",
                     "object '" + model.name + "': " + error.what());
  }
}

}  // namespace

void PhysicsWorld::PrepareGeometry(const ObjectModel& model, const PhysicsOptions& options,
                                   CollisionGeometryCache* geometry_cache) {
  GeometryOf(model, options, geometry_cache);
}

PhysicsWorld::Impl::Impl(const TableDescription& table_in, const PhysicsOptions& options_in)
    : options(options_in), table(table_in) {
  // Contacts: every hull, box and the table carry polyhedral features, so that Bullet clips
  // face against face and a flat contact gets all its corner points in one step (the hulls are
  // the exact, unshrunk surface; the margin only steadies GJK). A can dropped on its side spun up
  // and rolled off the table with Bullet's default one GJK point per step (on margin-shrunk
  // hulls), and with multipoint perturbation (setConvexConvexMultipointIterations); polyhedral
  // clipping alone left it rocking from facet to facet, which PhysicsOptions'
  // rolling_friction_m damps.
  collision_configuration = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_configuration.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                    solver.get(), collision_configuration.get());
  world->setGravity(btVector3(0.0, 0.0, -options.gravity_mps2));

  btContactSolverInfo& info = world->getSolverInfo();
  info.m_numIterations = options.solver_iterations;
  // Split impulse for every penetration, not only those deeper than Bullet's default 4 cm:
  // position correction then adds no velocity, so resting objects do not hop or creep.
  info.m_splitImpulse = 1;
  info.m_splitImpulsePenetrationThreshold = 0.0;
  // Two friction directions per contact (and cached between steps): isotropic Coulomb friction,
  // which resting on a table and holding between two pads both need. SOLVER_RANDMIZE_ORDER
  // stays off: same inputs, same bits.
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING;

  const Eigen::Vector3d half_extents(0.5 * table.size_m.x(), 0.5 * table.size_m.y(),
                                     0.5 * table.thickness_m);
  table_shape = std::make_unique<btBoxShape>(ToBullet(half_extents));
  table_shape->setMargin(std::min(options.collision_margin_m, 0.25 * half_extents.minCoeff()));
  table_shape->initializePolyhedralFeatures();
  btRigidBody::btRigidBodyConstructionInfo table_info(0.0, nullptr, table_shape.get());
  table_info.m_startWorldTransform.setIdentity();
  table_info.m_startWorldTransform.setOrigin(
      btVector3(0.0, 0.0, table.top_z_m - 0.5 * table.thickness_m));
  table_info.m_friction = table.friction;
  table_info.m_restitution = 0.0;
  table_body = std::make_unique<btRigidBody>(table_info);
  world->addRigidBody(table_body.get(), kTableGroup, -1);
}

PhysicsWorld::Impl::~Impl() {
  if (world != nullptr) {
    for (int i = world->getNumConstraints() - 1; i >= 0; --i) {
      world->removeConstraint(world->getConstraint(i));
    }
    btCollisionObjectArray& array = world->getCollisionObjectArray();
    for (int i = array.size() - 1; i >= 0; --i) {
      btCollisionObject* object = array[i];
      if (btRigidBody* body = btRigidBody::upcast(object)) {
        world->removeRigidBody(body);
      } else {
        world->removeCollisionObject(object);
      }
    }
  }
  owned_constraints.clear();
  owned_bodies.clear();
  objects.clear();
  table_body.reset();
  owned_shapes.clear();
  table_shape.reset();
  world.reset();
  solver.reset();
  broadphase.reset();
  dispatcher.reset();
  collision_configuration.reset();
}

int PhysicsWorld::Impl::BodyIndex(const btCollisionObject* object) const {
  if (object == table_body.get()) return -1;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (object == objects[i].body.get()) return static_cast<int>(i);
  }
  return -2;
}

PhysicsWorld::PhysicsWorld(const TableDescription& table, const PhysicsOptions& options,
                           CollisionGeometryCache* geometry_cache) {
  MESHGRASP_DEMAND(geometry_cache != nullptr);
  options.Validate();
  ValidateTable(table);
  impl_ = std::make_unique<Impl>(table, options);
  impl_->geometry_cache = geometry_cache;
}

PhysicsWorld::~PhysicsWorld() = default;

int PhysicsWorld::AddObject(const ObjectModel& model, const Eigen::Isometry3d& X_WO) {
  if (!(std::isfinite(model.mass_kg) && model.mass_kg > 0.0)) {
    throw InputError(model.annotation_path, "mass_kg",
                     "object '" + model.name +
                         "' needs a positive, finite mass to be simulated, "
                         "got " +
                         Show(model.mass_kg));
  }
  if (!(std::isfinite(model.friction) && model.friction >= 0.0)) {
    throw InputError(model.annotation_path, "friction",
                     "object '" + model.name + "' needs a non-negative, finite friction, got " +
                         Show(model.friction));
  }
  if (!X_WO.matrix().allFinite()) {
    throw InputError("", "X_WO", "the pose of object '" + model.name + "' is not finite");
  }
  Impl::Object object;
  object.model = &model;
  object.geometry = GeometryOf(model, impl_->options, impl_->geometry_cache);
  const CollisionGeometry& geometry = *object.geometry;
  MakeShapes(geometry, &object);
  object.X_BO = geometry.X_OB.inverse();

  const btVector3 inertia = ToBullet(model.mass_kg * geometry.unit_inertia_B);
  btRigidBody::btRigidBodyConstructionInfo info(model.mass_kg, nullptr, object.shape, inertia);
  info.m_startWorldTransform = ToBullet(X_WO * geometry.X_OB);
  info.m_friction = model.friction;
  info.m_restitution = 0.0;
  // Bullet combines it with the other body's friction: rolling = this * table friction.
  info.m_rollingFriction = impl_->options.rolling_friction_m;
  object.body = std::make_unique<btRigidBody>(info);
  // Never asleep: a body that Bullet put to sleep would ignore the gripper until woken, and the
  // wake-up rules would be one more thing for determinism to depend on.
  object.body->setActivationState(DISABLE_DEACTIVATION);
  impl_->world->addRigidBody(object.body.get(), kObjectGroup, -1);
  impl_->objects.push_back(std::move(object));
  return static_cast<int>(impl_->objects.size()) - 1;
}

void PhysicsWorld::Step(int steps) {
  MESHGRASP_DEMAND(steps >= 0);
  for (int i = 0; i < steps; ++i) {
    // maxSubSteps = 0: exactly one step of exactly time_step_s, no interpolation.
    impl_->world->stepSimulation(impl_->options.time_step_s, 0);
    ++impl_->step_count;
  }
}

int PhysicsWorld::object_count() const { return static_cast<int>(impl_->objects.size()); }

Eigen::Isometry3d PhysicsWorld::Pose(int body) const {
  const Impl::Object& object = impl_->objects.at(body);
  return FromBullet(object.body->getWorldTransform()) * object.X_BO;
}

Eigen::Vector3d PhysicsWorld::CenterOfMass(int body) const {
  return FromBullet(impl_->objects.at(body).body->getCenterOfMassPosition());
}

double PhysicsWorld::LinearSpeed(int body) const {
  return impl_->objects.at(body).body->getLinearVelocity().length();
}

double PhysicsWorld::AngularSpeed(int body) const {
  return impl_->objects.at(body).body->getAngularVelocity().length();
}

CollisionShapeKind PhysicsWorld::ShapeKind(int body) const {
  return impl_->objects.at(body).geometry->kind;
}

int PhysicsWorld::ConvexPartCount(int body) const {
  const CollisionGeometry& geometry = *impl_->objects.at(body).geometry;
  return geometry.kind == CollisionShapeKind::kBox ? 1 : static_cast<int>(geometry.parts.size());
}

double PhysicsWorld::MaxPenetration(int body_a, int body_b) const {
  MESHGRASP_DEMAND(body_a >= -1 && body_a < object_count());
  MESHGRASP_DEMAND(body_b >= -1 && body_b < object_count());
  double deepest = 0.0;
  btDispatcher* dispatcher = impl_->world->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const int a = impl_->BodyIndex(manifold->getBody0());
    const int b = impl_->BodyIndex(manifold->getBody1());
    if (!((a == body_a && b == body_b) || (a == body_b && b == body_a))) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      deepest = std::max(deepest, -manifold->getContactPoint(c).getDistance());
    }
  }
  return deepest;
}

double PhysicsWorld::time_s() const {
  return static_cast<double>(impl_->step_count) * impl_->options.time_step_s;
}

const PhysicsOptions& PhysicsWorld::options() const { return impl_->options; }

PhysicsWorld::Impl& PhysicsWorld::impl() { return *impl_; }

SettleReport SettleObjects(PhysicsWorld* world) {
  MESHGRASP_DEMAND(world != nullptr);
  const PhysicsOptions& options = world->options();
  const double dt = options.time_step_s;
  // Counted in whole steps so that the rule does not depend on accumulated rounding.
  const long hold_steps =
      std::max(1L, static_cast<long>(std::ceil(options.settle_hold_s / dt - 1e-9)));
  const long max_steps = static_cast<long>(std::floor(options.max_settle_time_s / dt + 1e-9));
  SettleReport report;
  long calm_steps = 0;
  while (report.steps < max_steps) {
    world->Step(1);
    ++report.steps;
    bool at_rest = true;
    for (int body = 0; body < world->object_count() && at_rest; ++body) {
      at_rest = world->LinearSpeed(body) < options.settle_speed_mps &&
                world->AngularSpeed(body) < options.settle_angular_speed_radps;
    }
    calm_steps = at_rest ? calm_steps + 1 : 0;
    if (calm_steps >= hold_steps) {
      report.settled = true;
      break;
    }
  }
  report.time_s = report.steps * dt;
  for (int body = 0; body < world->object_count(); ++body) {
    report.max_linear_speed_mps = std::max(report.max_linear_speed_mps, world->LinearSpeed(body));
  }
  return report;
}

}  // namespace meshgrasp::sim
