// The simulated kitchen's physics (docs/simulated-kitchen.md, "Physics"): the kitchen as a
// fixed-base Bullet multibody, the Stretch as kinematic collision bodies, grasping as a
// point-to-point constraint, guarded contact, and the episode's outcome.

#include "whirl/sim/physics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "whirl/twin/collision_geometry.h"

namespace whirl::sim {
namespace {

// Collision filter groups: robot links collide with kitchen parts only, kitchen parts with robot
// links only (the kitchen's own stops are its joint limits; the robot is position-controlled and
// its self-collision is the screen's concern).
constexpr int kKitchenGroup = 1 << 6;
constexpr int kRobotGroup = 1 << 7;
// Bullet's collision margin for every shape (m). Boxes, cylinders and spheres keep their size
// (the margin lies inside them); a convex hull grows by it.
constexpr double kShapeMargin_m = 0.001;
// A grasp constraint counts as saturated (the pads slipping) at this fraction of its impulse cap.
constexpr double kSaturatedFraction = 0.999;
// A box is a bar when its longest edge is at least this many times its shortest (physics.h).
constexpr double kBarAspect = 2.0;
// Tags in btCollisionObject::m_userIndex2: which side of the world an object is on.
constexpr int kTagRobot = 1;
constexpr int kTagKitchen = 2;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

btTransform ToBt(const Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  const btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                          R(2, 2));
  return btTransform(basis, ToBt(X.translation()));
}

btQuaternion ToBtQuaternion(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

std::string Cm(double m) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << m * 100.0 << " cm";
  return s.str();
}

std::string Number(double v, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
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

// A compound of collision shapes and the children it owns.
struct OwnedCompound {
  std::unique_ptr<btCompoundShape> compound = std::make_unique<btCompoundShape>();
  std::vector<std::unique_ptr<btCollisionShape>> children;
  void Add(const twin::CollisionShape& s, const Pose& X_parent_shape) {
    children.push_back(MakeShape(s));
    compound->addChildShape(ToBt(X_parent_shape), children.back().get());
  }
};

// A robot link: a kinematic rigid body whose collisions with one object can be switched off
// (btRigidBody ignores btCollisionObject::setIgnoreCollisionCheck).
class RobotBody : public btRigidBody {
 public:
  explicit RobotBody(const btRigidBodyConstructionInfo& info) : btRigidBody(info) {
    m_checkCollideWith = 1;
  }
  bool checkCollideWithOverride(const btCollisionObject* other) const override {
    return other != ignored_;
  }
  void set_ignored(const btCollisionObject* other) { ignored_ = other; }

 private:
  const btCollisionObject* ignored_ = nullptr;
};

// Rigid-body inertia: mass, centre of mass and inertia about it, in a common frame.
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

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

struct KitchenPhysics::Impl {
  // One multibody link (a movable joint's child with every link fixed to it) or the base (-1).
  struct Body {
    int joint = -1;   // task.kitchen joint index, -1 for the base
    int parent = -1;  // parent body (multibody link index), -1 the base
    int q_index = -1;
    bool prismatic = false;
    Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();
    Pose X_RK = Pose::Identity();   // body frame K (centre of mass, principal axes) in root link R
    Pose X_KpJ = Pose::Identity();  // the joint frame in the parent body's frame
    double mass = 0.0;
    Eigen::Vector3d principal = Eigen::Vector3d::Zero();  // principal moments, in K
    JointDynamics dynamics;
    OwnedCompound shape;
    std::vector<int> child_link;  // task.kitchen link of each compound child
    std::unique_ptr<btMultiBodyLinkCollider> collider;
    std::unique_ptr<btMultiBodyJointMotor> friction;
    std::unique_ptr<btMultiBodyJointLimitConstraint> limit;
  };
  struct RobotLink {
    int link = -1;
    bool hand = false;
    OwnedCompound shape;
    std::unique_ptr<RobotBody> body;
  };
  // Contact bookkeeping per (robot link body, kitchen link) pair.
  struct PairState {
    int record = -1;            // index in contacts, -1 before the first contact
    double filtered_n = 0.0;    // low-pass filtered contact force (N)
    double step_force_n = 0.0;  // this step's sum of impulses / dt
    double step_penetration_m = 0.0;
    bool touched = false;
  };

  const Task& task;
  const twin::RobotModel& robot;
  PhysicsOptions options;
  KitchenDynamics dynamics;

  // Bullet's world; declared first, destroyed last (the destructor removes every object first).
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;

  std::vector<Body> bodies;  // bodies[0] is the base; bodies[i + 1] is multibody link i
  std::vector<int> link_body;   // per task.kitchen link: index in bodies
  std::vector<Pose> X_RL;       // per task.kitchen link: pose in its body's root link
  std::unique_ptr<btMultiBody> multibody;
  std::vector<RobotLink> robot_links;
  btAlignedObjectArray<btQuaternion> scratch_rotations;
  btAlignedObjectArray<btVector3> scratch_origins;

  // The handle and its prepared collision shapes (for the grasp test).
  int handle_link = -1;
  std::vector<twin::ShapeGeometry> handle_shapes;
  int object_q = -1;
  int grasp_link = -1;

  // State.
  Eigen::VectorXd q_robot;
  std::vector<Pose> X_BL;
  std::int64_t steps = 0;
  bool gripper_closed = false;
  bool stopped = false;
  std::unique_ptr<btMultiBodyPoint2Point> grasp;
  int grasp_body = -1;
  int hand_ignores = -1;  // the body the hand's links do not collide with, -1 none
  Eigen::Vector3d grasp_pivot_K = Eigen::Vector3d::Zero();
  EpisodeOutcome outcome;
  std::vector<PairState> pairs;  // robot_links.size() x kitchen links
  std::vector<int> touched_pairs;
  // Per body, for PhysicsOptions::max_push_force_n: its joint before the step, and this step's
  // robot contact impulses (their sum, and their sum resolved onto the joint).
  std::vector<double> q_before, v_before, push_total, push_joint;
  // Per body, this step: the factor its contact forces are scaled by (CapPushes; 1 when not
  // capped), and its touched pair pushing hardest (-1 none).
  std::vector<double> push_scale;
  std::vector<int> strongest_pair;
  // Per body: the robot's whole push on it, low-pass filtered -- what the guarded contact tests
  // (stretch_body watches a joint's effort, the sum of every contact's load, not one contact's).
  std::vector<double> body_filtered_n;

  Impl(const Task& t, const twin::RobotModel& r, const KitchenDynamics& d, const PhysicsOptions& o)
      : task(t), robot(r), options(o), dynamics(d) {}

  ~Impl() {
    if (world == nullptr) return;
    RemoveGrasp();
    for (Body& b : bodies) {
      if (b.friction) world->removeMultiBodyConstraint(b.friction.get());
      if (b.limit) world->removeMultiBodyConstraint(b.limit.get());
      if (b.collider) world->removeCollisionObject(b.collider.get());
    }
    if (multibody) world->removeMultiBody(multibody.get());
    for (RobotLink& l : robot_links) world->removeRigidBody(l.body.get());
  }

  double dt() const { return options.time_step_s; }
  double time() const { return static_cast<double>(steps) * options.time_step_s; }

  void Build();
  void BuildKitchen();
  void BuildRobot();

  // X_WK of every body (bodies order) from the kitchen joint positions (`q`, per body, when
  // given; the multibody's otherwise).
  std::vector<Pose> BodyPoses(const std::vector<double>* q_body = nullptr) const {
    std::vector<Pose> X_WK(bodies.size(), Pose::Identity());
    for (size_t b = 1; b < bodies.size(); ++b) {
      const Body& body = bodies[b];
      const double q = q_body != nullptr ? (*q_body)[b] : multibody->getJointPos(static_cast<int>(b) - 1);
      Pose motion = Pose::Identity();
      if (body.prismatic) {
        motion.translation() = q * body.axis_J;
      } else {
        motion.linear() = Eigen::AngleAxisd(q, body.axis_J).toRotationMatrix();
      }
      X_WK[b] = X_WK[body.parent + 1] * body.X_KpJ * motion * body.X_RK;
    }
    return X_WK;
  }
  Pose LinkPose(const std::vector<Pose>& X_WK, int link) const {
    const int b = link_body[link];
    return X_WK[b] * bodies[b].X_RK.inverse() * X_RL[link];
  }
  Pose GraspPose_W() const { return task.X_WB * X_BL[grasp_link]; }

  void PlaceRobot(bool at_rest) {
    robot.ForwardKinematics(q_robot, &X_BL);
    for (RobotLink& l : robot_links) {
      const btTransform X = ToBt(task.X_WB * X_BL[l.link]);
      l.body->setWorldTransform(X);
      if (at_rest) {
        l.body->setInterpolationWorldTransform(X);
        l.body->setLinearVelocity(btVector3(0, 0, 0));
        l.body->setAngularVelocity(btVector3(0, 0, 0));
        l.body->setInterpolationLinearVelocity(btVector3(0, 0, 0));
        l.body->setInterpolationAngularVelocity(btVector3(0, 0, 0));
      }
    }
  }

  // While a grasp holds, the hand's links do not collide with the grasped body: the open-finger
  // boxes are an envelope of the closed fingers, which touch the handle only where the grasp
  // constraint holds it. After the grasp ends they keep ignoring it until they are clear of it.
  void SetHandIgnores(int body) {
    hand_ignores = body;
    const btCollisionObject* other = body >= 0 ? bodies[body].collider.get() : nullptr;
    btOverlappingPairCache* cache = world->getBroadphase()->getOverlappingPairCache();
    for (RobotLink& l : robot_links) {
      if (!l.hand) continue;
      l.body->set_ignored(other);
      // Drop the pair's contact points so none of them acts after the switch.
      cache->cleanProxyFromPairs(l.body->getBroadphaseHandle(), dispatcher.get());
    }
  }

  // The deepest penetration (m) of a hand link into `body`, computed on demand (the world's
  // collision detection ignores the pair; the query lifts that for its own duration).
  double HandPenetration(int body) {
    struct Deepest : btCollisionWorld::ContactResultCallback {
      double penetration_m = 0.0;
      btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                               const btCollisionObjectWrapper*, int, int) override {
        penetration_m = std::max(penetration_m, -static_cast<double>(cp.getDistance()));
        return 0;
      }
    };
    Deepest deepest;
    deepest.m_collisionFilterGroup = kRobotGroup;
    deepest.m_collisionFilterMask = kKitchenGroup;
    for (RobotLink& l : robot_links) {
      if (!l.hand) continue;
      l.body->set_ignored(nullptr);
      world->contactPairTest(l.body.get(), bodies[body].collider.get(), deepest);
      l.body->set_ignored(bodies[body].collider.get());
    }
    return deepest.penetration_m;
  }

  void RemoveGrasp() {
    if (!grasp) return;
    world->removeMultiBodyConstraint(grasp.get());
    grasp.reset();
    grasp_body = -1;
  }

  void EndGrasp(GraspEnd how) {
    if (!grasp) return;
    RemoveGrasp();
    outcome.grasp_end = how;
    outcome.grasp_end_t_s = time();
  }

  void TryGrasp();
  void SingleStep();
  void AfterStep();
  // Body b's joint frame J in W (its origin on the axis) and axis in W.
  Pose JointFrame_W(const std::vector<Pose>& X_WK, int b, Eigen::Vector3d* axis_W) const {
    const Pose X_WJ = X_WK[bodies[b].parent + 1] * bodies[b].X_KpJ;
    *axis_W = X_WJ.linear() * bodies[b].axis_J;
    return X_WJ;
  }
  // The joint coordinate's share of a unit push along f_W at p_W on body b (m for a revolute
  // joint, 1 for a prismatic one), and the body's inertia about (mass along) its joint.
  double JointShare(const std::vector<Pose>& X_WK, int b, const Eigen::Vector3d& p_W,
                    const Eigen::Vector3d& f_W) const;
  double JointInertia(const std::vector<Pose>& X_WK, int b) const;
  // Replaces this step's motion of every body whose robot contact impulses exceeded the cap,
  // and sets push_scale.
  void CapPushes(const std::vector<Pose>& X_WK);
};

double KitchenPhysics::Impl::JointShare(const std::vector<Pose>& X_WK, int b,
                                        const Eigen::Vector3d& p_W,
                                        const Eigen::Vector3d& f_W) const {
  Eigen::Vector3d axis_W;
  const Pose X_WJ = JointFrame_W(X_WK, b, &axis_W);
  if (bodies[b].prismatic) return axis_W.dot(f_W);
  return axis_W.dot((p_W - X_WJ.translation()).cross(f_W));
}

double KitchenPhysics::Impl::JointInertia(const std::vector<Pose>& X_WK, int b) const {
  const Body& body = bodies[b];
  if (body.prismatic) return body.mass;
  Eigen::Vector3d axis_W;
  const Pose X_WJ = JointFrame_W(X_WK, b, &axis_W);
  const Eigen::Vector3d axis_K = X_WK[b].linear().transpose() * axis_W;
  Eigen::Vector3d r = X_WK[b].translation() - X_WJ.translation();
  r -= axis_W * axis_W.dot(r);
  return axis_K.dot(body.principal.cwiseProduct(axis_K)) + body.mass * r.squaredNorm();
}

void KitchenPhysics::Impl::CapPushes(const std::vector<Pose>& X_WK) {
  const double cap = options.max_push_force_n * dt();
  bool moved = false;
  for (size_t b = 1; b < bodies.size(); ++b) {
    if (!(push_total[b] > cap)) continue;
    push_scale[b] = cap / push_total[b];
    // The capped impulses act on the joint as it was before the step. The step's other forces
    // (damping, friction, springs, gravity; a grasp's pull) are left out: on the shipped parts
    // they change a joint's speed by at most ~0.05 rad/s in one step.
    const int link = static_cast<int>(b) - 1;
    double v = v_before[b] + push_scale[b] * push_joint[b] / JointInertia(X_WK, static_cast<int>(b));
    double q = q_before[b] + v * dt();
    const twin::Joint& joint = task.kitchen.joints()[bodies[b].joint];
    if (bodies[b].limit && (q < joint.lower || q > joint.upper)) {
      q = std::clamp(q, joint.lower, joint.upper);
      v = 0.0;
    }
    multibody->setJointPos(link, q);
    multibody->setJointVel(link, v);
    ++outcome.push_capped_steps;
    moved = true;
  }
  if (moved) multibody->updateCollisionObjectWorldTransforms(scratch_rotations, scratch_origins);
}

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
  // Bodies: the root, and each movable joint's child with the links fixed below it.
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
  // Mass properties of each body, in its root link's frame.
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

  // Collision compounds, in each body's frame K.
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
  // Coulomb friction (a velocity motor holding the joint still, up to friction * dt per step)
  // and limits; damping and springs are joint torques each step (SingleStep).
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

  // The handle.
  handle_link = kitchen.LinkIndex(task.handle_link);
  for (const twin::CollisionShape& s : kitchen.links()[handle_link].collisions) {
    handle_shapes.push_back(twin::PrepareShape(s));
  }
  if (link_body[handle_link] == 0) {
    throw std::invalid_argument(task.file.string() + ": handle_link '" + task.handle_link +
                                "' does not move");
  }
  object_q = kitchen.joints()[kitchen.JointIndex(task.object_joint)].q_index;
  scratch_rotations.resize(num_movable + 1);
  scratch_origins.resize(num_movable + 1);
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

void KitchenPhysics::Impl::TryGrasp() {
  const std::vector<Pose> X_WK = BodyPoses();
  const Pose X_WH = LinkPose(X_WK, handle_link);
  const Pose X_WG = GraspPose_W();
  const Eigen::Vector3d p_WG = X_WG.translation();
  const Eigen::Vector3d closing_W = X_WG.linear().col(0);
  // The handle's shape nearest to the grasp centre.
  const std::vector<twin::CollisionShape>& shapes = task.kitchen.links()[handle_link].collisions;
  int nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < shapes.size(); ++i) {
    const Eigen::Vector3d p_S = (X_WH * shapes[i].X_LS).inverse() * p_WG;
    const double d = handle_shapes[i].SignedDistance(p_S);
    if (d < best) {
      best = d;
      nearest = static_cast<int>(i);
    }
  }
  const twin::CollisionShape& s = shapes[nearest];
  const Pose X_WS = X_WH * s.X_LS;
  // A bar's axis and half length in S, or none for a knob.
  std::optional<Eigen::Vector3d> bar_S;
  double half_length = 0.0;
  Eigen::Vector3d centre_S = Eigen::Vector3d::Zero();
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox: {
      int longest = 0, shortest = 0;
      s.size.maxCoeff(&longest);
      s.size.minCoeff(&shortest);
      if (s.size[longest] >= kBarAspect * s.size[shortest]) {
        bar_S = Eigen::Vector3d::Unit(longest);
        half_length = 0.5 * s.size[longest];
      }
      break;
    }
    case twin::CollisionShape::Kind::kCylinder:
      if (s.size.y() >= kBarAspect * 2.0 * s.size.x()) {
        bar_S = Eigen::Vector3d::UnitZ();
        half_length = 0.5 * s.size.y();
      }
      break;
    case twin::CollisionShape::Kind::kSphere:
      break;
    case twin::CollisionShape::Kind::kConvexHull:
      for (const Eigen::Vector3d& v : s.hull_vertices) centre_S += v;
      if (!s.hull_vertices.empty()) centre_S /= static_cast<double>(s.hull_vertices.size());
      break;
  }
  const GraspOptions& g = options.grasp;
  Eigen::Vector3d d_W;  // from the bar's centre line (or the knob's centre) to the grasp centre
  const std::string part = bar_S ? "bar" : "knob";
  if (bar_S) {
    const Eigen::Vector3d bar_W = X_WS.linear() * *bar_S;
    const double cross = std::acos(std::min(1.0, std::abs(bar_W.dot(closing_W))));
    if (cross < g.min_cross_angle_rad) {
      outcome.grasp_miss = "the fingers close at " + Number(cross * 180.0 / M_PI, 1) +
                           " deg to the handle's bar (at least " +
                           Number(g.min_cross_angle_rad * 180.0 / M_PI, 1) + " deg across it)";
      return;
    }
    const Eigen::Vector3d c_W = X_WS.translation();
    const double t = std::clamp((p_WG - c_W).dot(bar_W), -half_length, half_length);
    d_W = p_WG - (c_W + t * bar_W);
  } else {
    d_W = p_WG - X_WS * centre_S;
  }
  const double along = d_W.dot(closing_W);
  const double across = (d_W - along * closing_W).norm();
  if (std::abs(along) > g.aperture_half_m) {
    outcome.grasp_miss = "the handle's " + part + " is " + Cm(std::abs(along)) +
                         " from the grasp centre along the closing axis (at most " +
                         Cm(g.aperture_half_m) + ": it is not between the fingers)";
    return;
  }
  if (across > g.pad_reach_m) {
    outcome.grasp_miss = "the handle's " + part + " is " + Cm(across) +
                         " from the grasp centre across the closing axis (at most " +
                         Cm(g.pad_reach_m) + ": the pads do not reach it)";
    return;
  }
  // Taken: the grasp centre's point on the handle's body is pinned to the grasp centre.
  grasp_body = link_body[handle_link];
  grasp_pivot_K = X_WK[grasp_body].inverse() * p_WG;
  grasp = std::make_unique<btMultiBodyPoint2Point>(multibody.get(), grasp_body - 1, nullptr,
                                                   ToBt(grasp_pivot_K), ToBt(p_WG));
  grasp->setMaxAppliedImpulse(g.break_force_n * dt());
  world->addMultiBodyConstraint(grasp.get());
  SetHandIgnores(grasp_body);
  outcome.grasp_miss.clear();
  if (!outcome.grasped) {
    outcome.grasped = true;
    outcome.grasp_t_s = time();
  }
  outcome.grasp_end = GraspEnd::kNever;
  outcome.grasp_end_t_s = -1.0;
}

void KitchenPhysics::Impl::SingleStep() {
  PlaceRobot(/*at_rest=*/false);
  if (grasp) grasp->setPivotInB(ToBt(GraspPose_W().translation()));
  for (size_t b = 1; b < bodies.size(); ++b) {
    const JointDynamics& d = bodies[b].dynamics;
    const int link = static_cast<int>(b) - 1;
    const double q = multibody->getJointPos(link), v = multibody->getJointVel(link);
    q_before[b] = q;
    v_before[b] = v;
    const double torque = -d.damping * v - d.spring_stiffness * (q - d.spring_reference);
    if (torque != 0.0) multibody->addJointTorque(link, torque);
  }
  world->stepSimulation(dt(), 0, dt());
  ++steps;
  AfterStep();
}

void KitchenPhysics::Impl::AfterStep() {
  const double t = time();
  // The grasp: drift of the handle's pinned point from the grasp centre.
  if (grasp) {
    const std::vector<Pose> X_WK = BodyPoses();
    const Eigen::Vector3d pivot_W = X_WK[grasp_body] * grasp_pivot_K;
    const double drift = (pivot_W - GraspPose_W().translation()).norm();
    if (drift > options.grasp.drift_limit_m) {
      const double cap = grasp->getMaxAppliedImpulse();
      bool saturated = false;
      for (int row = 0; row < grasp->getNumRows(); ++row) {
        saturated |= std::abs(grasp->getAppliedImpulse(row)) >= kSaturatedFraction * cap;
      }
      EndGrasp(saturated ? GraspEnd::kBrokeForce : GraspEnd::kBrokeDrift);
    }
  }
  if (!grasp && hand_ignores >= 0 && HandPenetration(hand_ignores) <= options.contact_record_depth_m) {
    SetHandIgnores(-1);
  }
  // Contacts between robot links and kitchen parts.
  const int num_kitchen_links = static_cast<int>(task.kitchen.links().size());
  std::fill(push_total.begin(), push_total.end(), 0.0);
  std::fill(push_joint.begin(), push_joint.end(), 0.0);
  std::fill(push_scale.begin(), push_scale.end(), 1.0);
  std::fill(strongest_pair.begin(), strongest_pair.end(), -1);
  std::vector<Pose> X_WK;  // computed at the first push
  for (int i = 0, n = dispatcher->getNumManifolds(); i < n; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    const btCollisionObject* a = m->getBody0();
    const btCollisionObject* b = m->getBody1();
    const bool robot_first = a->getUserIndex2() == kTagRobot;
    const btCollisionObject* r = robot_first ? a : b;
    const btCollisionObject* k = robot_first ? b : a;
    if (r->getUserIndex2() != kTagRobot || k->getUserIndex2() != kTagKitchen) continue;
    const int kb = k->getUserIndex();
    const Body& body = bodies[kb];
    for (int c = 0; c < m->getNumContacts(); ++c) {
      const btManifoldPoint& pt = m->getContactPoint(c);
      const double penetration = -pt.getDistance();
      // The fixed carcass does not move: the solver's impulses between it and the kinematic
      // robot carry no force (both sides are immovable), so its contacts count by penetration.
      const double impulse = body.joint >= 0 ? pt.getAppliedImpulse() : 0.0;
      if (penetration < options.contact_record_depth_m && !(impulse > 0)) continue;
      const int child = robot_first ? pt.m_index1 : pt.m_index0;
      const int kitchen_link =
          child >= 0 && child < static_cast<int>(body.child_link.size()) ? body.child_link[child]
                                                                          : body.child_link.front();
      const int p = r->getUserIndex() * num_kitchen_links + kitchen_link;
      PairState& s = pairs[p];
      if (!s.touched) {
        s.touched = true;
        s.step_force_n = 0.0;
        s.step_penetration_m = 0.0;
        touched_pairs.push_back(p);
      }
      if (impulse > 0) {
        s.step_force_n += impulse / dt();
        // Bullet's normal points from B to A, and the impulse pushes A along it.
        const btVector3 n_W = robot_first ? -pt.m_normalWorldOnB : pt.m_normalWorldOnB;
        const btVector3 p_W = robot_first ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA();
        if (X_WK.empty()) X_WK = BodyPoses(&q_before);  // where the contacts were found
        push_total[kb] += impulse;
        push_joint[kb] += impulse * JointShare(X_WK, kb, Eigen::Vector3d(p_W.x(), p_W.y(), p_W.z()),
                                               Eigen::Vector3d(n_W.x(), n_W.y(), n_W.z()));
      }
      s.step_penetration_m = std::max(s.step_penetration_m, penetration);
    }
  }
  if (!X_WK.empty()) {
    CapPushes(X_WK);
    for (int p : touched_pairs) pairs[p].step_force_n *= push_scale[link_body[p % num_kitchen_links]];
  }
  // Filter the forces (a first-order low-pass: the robot's contact sensing is not an impulse
  // meter), update the records, and check the guarded-contact limits.
  const double alpha = std::min(1.0, dt() / options.stop_force_filter_s);
  for (PairState& s : pairs) {
    if (s.record >= 0 || s.touched) {
      s.filtered_n += alpha * ((s.touched ? s.step_force_n : 0.0) - s.filtered_n);
    }
  }
  for (size_t b = 1; b < bodies.size(); ++b) {
    body_filtered_n[b] += alpha * (push_scale[b] * push_total[b] / dt() - body_filtered_n[b]);
  }
  for (int p : touched_pairs) {
    int& strongest = strongest_pair[link_body[p % num_kitchen_links]];
    if (strongest < 0 || pairs[p].step_force_n > pairs[strongest].step_force_n) strongest = p;
  }
  for (int p : touched_pairs) {
    PairState& s = pairs[p];
    const RobotLink& rl = robot_links[p / num_kitchen_links];
    const int kitchen_link = p % num_kitchen_links;
    if (s.record < 0) {
      s.record = static_cast<int>(outcome.contacts.size());
      ContactRecord rec;
      rec.robot_link = robot.links()[rl.link].name;
      rec.kitchen_link = task.kitchen.links()[kitchen_link].name;
      rec.first_t_s = t;
      outcome.contacts.push_back(rec);
    }
    ContactRecord& rec = outcome.contacts[s.record];
    rec.last_t_s = t;
    rec.max_force_n = std::max(rec.max_force_n, s.filtered_n);
    rec.max_penetration_m = std::max(rec.max_penetration_m, s.step_penetration_m);
    const int b = link_body[kitchen_link];
    const bool fixed_part = bodies[b].joint < 0;
    if (!stopped && !fixed_part && strongest_pair[b] == p && body_filtered_n[b] > options.stop_force_n) {
      stopped = true;
      outcome.stop_reason = rec.robot_link + " pressed on " + rec.kitchen_link + " with " +
                            Number(body_filtered_n[b], 1) + " N (stop_force_n " +
                            Number(options.stop_force_n, 1) + " N)";
    }
    if (!stopped && fixed_part && s.step_penetration_m > options.stop_penetration_m) {
      stopped = true;
      outcome.stop_reason = rec.robot_link + " penetrated " + rec.kitchen_link + " by " +
                            Cm(s.step_penetration_m) + " (stop_penetration_m " +
                            Cm(options.stop_penetration_m) + ")";
    }
    if (stopped && outcome.stop_t_s < 0) {
      outcome.stopped = true;
      outcome.stop_t_s = t;
    }
    s.touched = false;
  }
  touched_pairs.clear();
}

KitchenPhysics::KitchenPhysics(const Task& task, const twin::RobotModel& robot, const PhysicsOptions& options)
    : KitchenPhysics(task, robot, LoadKitchenDynamics(task.kitchen_urdf), options) {}

KitchenPhysics::KitchenPhysics(const Task& task, const twin::RobotModel& robot,
                               const KitchenDynamics& dynamics, const PhysicsOptions& options)
    : impl_(std::make_unique<Impl>(task, robot, dynamics, options)) {
  impl_->Build();
  Reset(KitchenPositions(task, task.object_start), StartPositions(task, robot));
}

KitchenPhysics::~KitchenPhysics() = default;

void KitchenPhysics::Reset(const Eigen::VectorXd& q_kitchen, const Eigen::VectorXd& q_robot,
                           const Eigen::VectorXd& v_kitchen) {
  Impl& m = *impl_;
  if (q_kitchen.size() != m.task.kitchen.num_positions()) {
    throw std::invalid_argument("physics: Reset: q_kitchen has " + std::to_string(q_kitchen.size()) +
                                " positions, the kitchen " +
                                std::to_string(m.task.kitchen.num_positions()));
  }
  if (v_kitchen.size() != 0 && v_kitchen.size() != q_kitchen.size()) {
    throw std::invalid_argument("physics: Reset: v_kitchen has " + std::to_string(v_kitchen.size()) +
                                " velocities, the kitchen " + std::to_string(q_kitchen.size()));
  }
  if (q_robot.size() != m.robot.num_positions()) {
    throw std::invalid_argument("physics: Reset: q_robot has " + std::to_string(q_robot.size()) +
                                " positions, the robot " + std::to_string(m.robot.num_positions()));
  }
  m.RemoveGrasp();
  if (m.hand_ignores >= 0) m.SetHandIgnores(-1);
  for (size_t b = 1; b < m.bodies.size(); ++b) {
    const int link = static_cast<int>(b) - 1, q = m.bodies[b].q_index;
    m.multibody->setJointPos(link, q_kitchen[q]);
    m.multibody->setJointVel(link, v_kitchen.size() == 0 ? 0.0 : v_kitchen[q]);
  }
  m.multibody->clearForcesAndTorques();
  m.multibody->forwardKinematics(m.scratch_rotations, m.scratch_origins);
  m.multibody->updateCollisionObjectWorldTransforms(m.scratch_rotations, m.scratch_origins);
  m.q_robot = q_robot;
  m.PlaceRobot(/*at_rest=*/true);
  for (int i = 0; i < m.dispatcher->getNumManifolds(); ++i) {
    m.dispatcher->getManifoldByIndexInternal(i)->clearManifold();
  }
  m.steps = 0;
  m.gripper_closed = false;
  m.stopped = false;
  std::fill(m.pairs.begin(), m.pairs.end(), Impl::PairState{});
  std::fill(m.body_filtered_n.begin(), m.body_filtered_n.end(), 0.0);
  m.touched_pairs.clear();
  m.outcome = EpisodeOutcome{};
  const Eigen::VectorXd q = kitchen_positions();
  for (const twin::Joint& j : m.task.kitchen.joints()) {
    if (j.q_index >= 0) m.outcome.joint_start[j.name] = q[j.q_index];
  }
}

void KitchenPhysics::Step(const Eigen::VectorXd& q_robot, bool gripper_closed, double duration_s) {
  Impl& m = *impl_;
  if (q_robot.size() != m.robot.num_positions()) {
    throw std::invalid_argument("physics: Step: q_robot has " + std::to_string(q_robot.size()) +
                                " positions, the robot " + std::to_string(m.robot.num_positions()));
  }
  if (!std::isfinite(duration_s) || duration_s < 0) {
    throw std::invalid_argument("physics: Step: duration_s must be >= 0 and finite");
  }
  const bool command = !m.stopped;
  if (command && !gripper_closed && m.gripper_closed) {
    m.gripper_closed = false;
    m.EndGrasp(GraspEnd::kReleased);
  }
  const std::int64_t end = std::llround((m.time() + duration_s) / m.dt());
  const std::int64_t n = end - m.steps;
  const Eigen::VectorXd q0 = m.q_robot;
  for (std::int64_t k = 1; k <= n; ++k) {
    if (!m.stopped) m.q_robot = q0 + (q_robot - q0) * (static_cast<double>(k) / static_cast<double>(n));
    m.SingleStep();
  }
  if (n <= 0 && !m.stopped) {
    m.q_robot = q_robot;
    m.PlaceRobot(/*at_rest=*/false);
  }
  if (!m.stopped && gripper_closed && !m.gripper_closed) {
    m.gripper_closed = true;
    m.TryGrasp();
  }
}

Eigen::VectorXd KitchenPhysics::kitchen_positions() const {
  const Impl& m = *impl_;
  Eigen::VectorXd q = m.task.kitchen.ZeroPositions();
  for (size_t b = 1; b < m.bodies.size(); ++b) {
    q[m.bodies[b].q_index] = m.multibody->getJointPos(static_cast<int>(b) - 1);
  }
  return q;
}

Eigen::VectorXd KitchenPhysics::kitchen_velocities() const {
  const Impl& m = *impl_;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.task.kitchen.num_positions());
  for (size_t b = 1; b < m.bodies.size(); ++b) {
    v[m.bodies[b].q_index] = m.multibody->getJointVel(static_cast<int>(b) - 1);
  }
  return v;
}

const Eigen::VectorXd& KitchenPhysics::robot_positions() const { return impl_->q_robot; }
double KitchenPhysics::time_s() const { return impl_->time(); }
bool KitchenPhysics::gripper_closed() const { return impl_->gripper_closed; }
bool KitchenPhysics::grasping() const { return impl_->grasp != nullptr; }
bool KitchenPhysics::stopped() const { return impl_->stopped; }

EpisodeOutcome KitchenPhysics::outcome() const {
  const Impl& m = *impl_;
  EpisodeOutcome out = m.outcome;
  const Eigen::VectorXd q = kitchen_positions();
  for (const twin::Joint& j : m.task.kitchen.joints()) {
    if (j.q_index >= 0) out.joint_end[j.name] = q[j.q_index];
  }
  const double start = out.joint_start.at(m.task.object_joint);
  const double end = q[m.object_q];
  out.object_displacement = m.task.goal == TaskGoal::kOpen ? end - start : start - end;
  out.success = IsSuccess(m.task, end);
  out.duration_s = m.time();
  return out;
}

EpisodeOutcome RunEpisode(const Task& task, const twin::RobotModel& robot, const twin::Trajectory& trajectory,
                          const PhysicsOptions& options,
                          const std::function<void(const EpisodeFrame&)>& on_frame,
                          double frame_period_s, double settle_s) {
  if (trajectory.steps.empty()) {
    throw std::invalid_argument("RunEpisode: task '" + task.name + "': the trajectory has no steps" +
                                (trajectory.ik_failure ? " (IK: " + *trajectory.ik_failure + ")" : ""));
  }
  if (!(frame_period_s > 0)) throw std::invalid_argument("RunEpisode: frame_period_s must be > 0");
  if (!(settle_s >= 0)) throw std::invalid_argument("RunEpisode: settle_s must be >= 0");
  KitchenPhysics physics(task, robot, options);
  physics.Reset(KitchenPositions(task, task.object_start), trajectory.steps.front().q);
  double next_frame_s = 0.0;
  double last_emitted_s = -1.0;
  auto emit = [&]() {
    if (!on_frame) return;
    EpisodeFrame f;
    f.t_s = physics.time_s();
    f.q_robot = physics.robot_positions();
    f.q_kitchen = physics.kitchen_positions();
    f.gripper_closed = physics.gripper_closed();
    f.grasped = physics.grasping();
    on_frame(f);
    last_emitted_s = f.t_s;
  };
  // Moves to q (gripper command `closed`) by time t_end, emitting frames on the way; a closing
  // takes effect at the end of the whole move.
  auto advance = [&](const Eigen::VectorXd& q, bool closed, double t_end) {
    constexpr double kEps = 1e-9;
    const Eigen::VectorXd q_from = physics.robot_positions();
    const double t_from = physics.time_s();
    const bool was_closed = physics.gripper_closed();
    for (;;) {
      const double t_frame = next_frame_s + frame_period_s;
      if (!on_frame || t_frame > t_end + kEps) {
        physics.Step(q, closed, std::max(0.0, t_end - physics.time_s()));
        return;
      }
      const bool last = t_frame >= t_end - kEps;
      const double f = last ? 1.0 : (t_frame - t_from) / (t_end - t_from);
      physics.Step(last ? q : Eigen::VectorXd(q_from + f * (q - q_from)), last ? closed : closed && was_closed,
                   std::max(0.0, t_frame - physics.time_s()));
      next_frame_s = t_frame;
      emit();
      if (last) return;
    }
  };
  emit();
  physics.Step(trajectory.steps.front().q, trajectory.steps.front().gripper_closed, 0.0);
  for (size_t k = 1; k < trajectory.steps.size() && !physics.stopped(); ++k) {
    const twin::TrajectoryStep& s = trajectory.steps[k];
    advance(s.q, s.gripper_closed, s.t_s);
  }
  // Settle: the robot still, settle_s after the trajectory's end or the guarded stop.
  const double stop_t_s = physics.stopped() ? physics.outcome().stop_t_s : physics.time_s();
  advance(physics.robot_positions(), physics.gripper_closed(),
          std::max(physics.time_s(), stop_t_s + settle_s));
  if (physics.time_s() > last_emitted_s + 1e-9) emit();
  return physics.outcome();
}

}  // namespace whirl::sim
