// Building the kitchen physics' Bullet world (docs/simulated-kitchen.md, "The kitchen" and "The
// Stretch"): the kitchen as a fixed-base Bullet multibody, the Stretch as kinematic collision
// bodies.

#include <cmath>
#include <stdexcept>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <Eigen/Eigenvalues>

#include "physics_impl.h"

namespace whirl::sim {

using internal::kKitchenGroup;
using internal::kRobotGroup;
using internal::kTagKitchen;
using internal::kTagRobot;
using internal::MassProperties;
using internal::RobotBody;
using internal::ToBt;

namespace {

// Bullet's collision margin for every shape (m). Boxes, cylinders and spheres keep their size
// (the margin lies inside them); a convex hull grows by it.
constexpr double kShapeMargin_m = 0.001;

btQuaternion ToBtQuaternion(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

std::unique_ptr<btCollisionShape> MakeShape(const twin::CollisionShape& s) {
  std::unique_ptr<btConvexInternalShape> out;
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox:
      out = std::make_unique<btBoxShape>(ToBt(0.5 * s.size));
      break;
    case twin::CollisionShape::Kind::kCylinder:
      out = std::make_unique<btCylinderShapeZ>(btVector3(s.size.x(), s.size.x(), 0.5 * s.size.y()));
      break;
    case twin::CollisionShape::Kind::kSphere:
      return std::make_unique<btSphereShape>(s.size.x());
    case twin::CollisionShape::Kind::kConvexHull: {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Eigen::Vector3d& v : s.hull_vertices) hull->addPoint(ToBt(v), false);
      hull->recalcLocalAabb();
      out = std::move(hull);
      break;
    }
  }
  out->setMargin(kShapeMargin_m);
  return out;
}

}  // namespace

namespace internal {

void OwnedCompound::Add(const twin::CollisionShape& s, const Pose& X_parent_shape) {
  children.push_back(MakeShape(s));
  compound->addChildShape(ToBt(X_parent_shape), children.back().get());
}

// Rigid-body inertia: mass, centre of mass and inertia about it, in a common frame.
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

}  // namespace internal

namespace {

// Combines bodies rigidly joined: parallel-axis theorem about the combined centre of mass.
MassProperties Combine(const std::vector<MassProperties>& parts) {
  MassProperties out;
  for (const MassProperties& p : parts) {
    out.mass += p.mass;
    out.com += p.mass * p.com;
  }
  if (out.mass <= 0) return out;
  out.com /= out.mass;
  for (const MassProperties& p : parts) {
    const Eigen::Vector3d r = p.com - out.com;
    out.inertia += p.inertia + p.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return out;
}

}  // namespace

void KitchenPhysics::Impl::Build() {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("physics options: " + why);
  config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                     config.get());
  world->setGravity(btVector3(0, 0, -options.gravity_m_s2));
  BuildKitchen();
  BuildRobot();
}

void KitchenPhysics::Impl::BuildKitchen() {
  const twin::RobotModel& kitchen = task.kitchen;
  const std::string where = task.kitchen_urdf.string() + ": ";
  const int num_links = static_cast<int>(kitchen.links().size());
  link_body.assign(num_links, 0);
  X_RL.assign(num_links, Pose::Identity());
  bodies.clear();
  bodies.emplace_back();  // the base
  AddKitchenBodies(where);
  BuildMultiBody(KitchenMassParts(), where);
  AddKitchenColliders();
  AddJointConstraints();
  FindHandle();
  const int num_movable = static_cast<int>(bodies.size()) - 1;
  scratch_rotations.resize(num_movable + 1);
  scratch_origins.resize(num_movable + 1);
}

// Bodies: the root, and each movable joint's child with the links fixed below it.
void KitchenPhysics::Impl::AddKitchenBodies(const std::string& where) {
  const twin::RobotModel& kitchen = task.kitchen;
  for (int l : kitchen.topological_order()) {
    const int j = kitchen.links()[l].parent_joint;
    if (j < 0) continue;
    const twin::Joint& joint = kitchen.joints()[j];
    const int parent_link = joint.parent_link;
    if (joint.type == twin::JointType::kFixed) {
      link_body[l] = link_body[parent_link];
      X_RL[l] = X_RL[parent_link] * joint.X_PJ;
      continue;
    }
    if (joint.type == twin::JointType::kPlanar) {
      throw std::invalid_argument(where + "joint '" + joint.name +
                                  "' is planar; the kitchen physics models prismatic, revolute "
                                  "and continuous joints");
    }
    Body body;
    body.joint = j;
    body.parent = link_body[parent_link] - 1;
    body.q_index = joint.q_index;
    body.prismatic = joint.type == twin::JointType::kPrismatic;
    body.axis_J = joint.axis.normalized();
    const auto it = dynamics.joints.find(joint.name);
    if (it == dynamics.joints.end()) {
      throw std::invalid_argument(where + "no dynamics for joint '" + joint.name + "'");
    }
    body.dynamics = it->second;
    link_body[l] = static_cast<int>(bodies.size());
    X_RL[l] = Pose::Identity();
    bodies.push_back(std::move(body));
  }
}

// Mass properties of each body, in its root link's frame.
std::vector<std::vector<MassProperties>> KitchenPhysics::Impl::KitchenMassParts() const {
  const twin::RobotModel& kitchen = task.kitchen;
  const int num_links = static_cast<int>(kitchen.links().size());
  std::vector<std::vector<MassProperties>> parts(bodies.size());
  for (int l = 0; l < num_links; ++l) {
    const auto it = dynamics.links.find(kitchen.links()[l].name);
    if (it == dynamics.links.end() || it->second.mass_kg <= 0) continue;
    const Pose X_RCom = X_RL[l] * it->second.X_LCom;
    MassProperties p;
    p.mass = it->second.mass_kg;
    p.com = X_RCom.translation();
    p.inertia = X_RCom.linear() * it->second.inertia * X_RCom.linear().transpose();
    parts[link_body[l]].push_back(p);
  }
  return parts;
}

// The multibody: each body a link on its joint, with its combined mass properties.
void KitchenPhysics::Impl::BuildMultiBody(const std::vector<std::vector<MassProperties>>& parts,
                                          const std::string& where) {
  const twin::RobotModel& kitchen = task.kitchen;
  const int num_movable = static_cast<int>(bodies.size()) - 1;
  multibody = std::make_unique<btMultiBody>(num_movable, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                            /*canSleep=*/false);
  multibody->setBaseWorldTransform(btTransform::getIdentity());
  for (size_t b = 1; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    const twin::Joint& joint = kitchen.joints()[body.joint];
    const MassProperties m = Combine(parts[b]);
    if (!(m.mass > 0)) {
      throw std::invalid_argument(where + "link '" + kitchen.links()[joint.child_link].name +
                                  "' (moved by joint '" + joint.name +
                                  "') and the links fixed to it have no <inertial> mass");
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(m.inertia);
    Eigen::Matrix3d R_RK = eigen.eigenvectors();
    if (R_RK.determinant() < 0) R_RK.col(2) *= -1.0;
    body.X_RK = Pose::Identity();
    body.X_RK.linear() = R_RK;
    body.X_RK.translation() = m.com;
    // Principal moments, kept off zero (a point mass) for Bullet's inverse.
    const Eigen::Vector3d principal = eigen.eigenvalues().cwiseMax(1e-9 * m.mass);
    body.mass = m.mass;
    body.principal = principal;
    // The joint frame J in the parent body's frame Kp; the child's root link R is J at q = 0.
    const Body& parent = bodies[body.parent + 1];
    body.X_KpJ = parent.X_RK.inverse() * X_RL[joint.parent_link] * joint.X_PJ;
    // Bullet's conventions (btMultibodyLink): the rotation takes parent-frame vectors to this
    // frame; the pivot (J's origin, on the axis) is given from the parent's centre of mass in the
    // parent frame, and the centre of mass from the pivot in this frame; the axis in this frame.
    const Eigen::Matrix3d R_KpK = body.X_KpJ.linear() * R_RK;
    const btQuaternion rot_parent_to_this = ToBtQuaternion(R_KpK.transpose());
    const Eigen::Vector3d axis_K = R_RK.transpose() * body.axis_J;
    const Eigen::Vector3d pivot_Kp = body.X_KpJ.translation();
    const Eigen::Vector3d com_K = R_RK.transpose() * m.com;
    if (body.prismatic) {
      multibody->setupPrismatic(static_cast<int>(b) - 1, m.mass, ToBt(principal), body.parent,
                                rot_parent_to_this, ToBt(axis_K), ToBt(pivot_Kp), ToBt(com_K),
                                /*disableParentCollision=*/true);
    } else {
      multibody->setupRevolute(static_cast<int>(b) - 1, m.mass, ToBt(principal), body.parent,
                               rot_parent_to_this, ToBt(axis_K), ToBt(pivot_Kp), ToBt(com_K),
                               /*disableParentCollision=*/true);
    }
  }
  multibody->finalizeMultiDof();
  // Only the URDF's damping acts (physics.h): Bullet's default velocity damping is off.
  multibody->setLinearDamping(0.0);
  multibody->setAngularDamping(0.0);
  multibody->setHasSelfCollision(false);
  world->addMultiBody(multibody.get(), kKitchenGroup, kRobotGroup);
}

// Collision compounds, in each body's frame K.
void KitchenPhysics::Impl::AddKitchenColliders() {
  const twin::RobotModel& kitchen = task.kitchen;
  const int num_links = static_cast<int>(kitchen.links().size());
  for (int l = 0; l < num_links; ++l) {
    Body& body = bodies[link_body[l]];
    const Pose X_KL = body.X_RK.inverse() * X_RL[l];
    for (const twin::CollisionShape& s : kitchen.links()[l].collisions) {
      body.shape.Add(s, X_KL * s.X_LS);
      body.child_link.push_back(l);
    }
  }
  for (size_t b = 0; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    if (body.child_link.empty()) continue;
    const int link = static_cast<int>(b) - 1;
    body.collider = std::make_unique<btMultiBodyLinkCollider>(multibody.get(), link);
    body.collider->setCollisionShape(body.shape.compound.get());
    body.collider->setActivationState(DISABLE_DEACTIVATION);
    body.collider->setUserIndex(static_cast<int>(b));
    body.collider->setUserIndex2(kTagKitchen);
    world->addCollisionObject(body.collider.get(), kKitchenGroup, kRobotGroup);
    if (link < 0) {
      multibody->setBaseCollider(body.collider.get());
    } else {
      multibody->getLink(link).m_collider = body.collider.get();
    }
  }
}

// Coulomb friction (a velocity motor holding the joint still, up to friction * dt per step)
// and limits; damping and springs are joint torques each step (SingleStep).
void KitchenPhysics::Impl::AddJointConstraints() {
  const twin::RobotModel& kitchen = task.kitchen;
  for (size_t b = 1; b < bodies.size(); ++b) {
    Body& body = bodies[b];
    const twin::Joint& joint = kitchen.joints()[body.joint];
    const int link = static_cast<int>(b) - 1;
    if (body.dynamics.friction > 0) {
      body.friction = std::make_unique<btMultiBodyJointMotor>(multibody.get(), link, 0.0,
                                                              body.dynamics.friction * dt());
      world->addMultiBodyConstraint(body.friction.get());
    }
    if (std::isfinite(joint.lower) && std::isfinite(joint.upper) && joint.type != twin::JointType::kContinuous) {
      body.limit = std::make_unique<btMultiBodyJointLimitConstraint>(multibody.get(), link, joint.lower,
                                                                     joint.upper);
      world->addMultiBodyConstraint(body.limit.get());
    }
  }
}

// The handle.
void KitchenPhysics::Impl::FindHandle() {
  const twin::RobotModel& kitchen = task.kitchen;
  handle_link = kitchen.LinkIndex(task.handle_link);
  for (const twin::CollisionShape& s : kitchen.links()[handle_link].collisions) {
    handle_shapes.push_back(twin::PrepareShape(s));
  }
  if (link_body[handle_link] == 0) {
    throw std::invalid_argument(task.file.string() + ": handle_link '" + task.handle_link +
                                "' does not move");
  }
  object_q = kitchen.joints()[kitchen.JointIndex(task.object_joint)].q_index;
}

void KitchenPhysics::Impl::BuildRobot() {
  const int num_links = static_cast<int>(robot.links().size());
  for (int l = 0; l < num_links; ++l) {
    if (robot.links()[l].name == "link_grasp_center") grasp_link = l;
  }
  if (grasp_link < 0) {
    throw std::invalid_argument("physics: the robot '" + robot.name() +
                                "' has no link 'link_grasp_center' (the grasp centre G)");
  }
  // The hand: the link the last movable joint above G moves, and every link below it.
  int hand_root = grasp_link;
  while (robot.links()[hand_root].parent_joint >= 0 &&
         robot.joints()[robot.links()[hand_root].parent_joint].type == twin::JointType::kFixed) {
    hand_root = robot.joints()[robot.links()[hand_root].parent_joint].parent_link;
  }
  std::vector<bool> hand(num_links, false);
  hand[hand_root] = true;
  for (int l : robot.topological_order()) {
    const int j = robot.links()[l].parent_joint;
    if (j >= 0 && hand[robot.joints()[j].parent_link]) hand[l] = true;
  }
  for (int l = 0; l < num_links; ++l) {
    if (robot.links()[l].collisions.empty()) continue;
    RobotLink link;
    link.link = l;
    link.hand = hand[l];
    for (const twin::CollisionShape& s : robot.links()[l].collisions) link.shape.Add(s, s.X_LS);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, link.shape.compound.get(),
                                                  btVector3(0, 0, 0));
    link.body = std::make_unique<RobotBody>(info);
    link.body->setCollisionFlags(link.body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    link.body->setActivationState(DISABLE_DEACTIVATION);
    link.body->setUserIndex(static_cast<int>(robot_links.size()));
    link.body->setUserIndex2(kTagRobot);
    robot_links.push_back(std::move(link));
  }
  for (RobotLink& l : robot_links) world->addRigidBody(l.body.get(), kRobotGroup, kKitchenGroup);
  X_BL.resize(num_links);
  pairs.assign(robot_links.size() * task.kitchen.links().size(), PairState{});
  for (auto* v : {&q_before, &v_before, &push_total, &push_joint, &push_scale, &body_filtered_n}) {
    v->assign(bodies.size(), 0.0);
  }
  strongest_pair.assign(bodies.size(), -1);
}

}  // namespace whirl::sim
