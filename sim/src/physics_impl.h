#pragma once
// Private to the kitchen's physics (physics.h; docs/simulated-kitchen.md, "Physics"):
// KitchenPhysics::Impl and what its files share. Impl's member functions are defined in three
// files: building the Bullet world — the kitchen multibody and the robot's collision bodies —
// (physics_kitchen.cc), the grasp constraint — taking, watching and releasing it —
// (physics_grasp.cc), and the step loop, the guarded contact, KitchenPhysics's public methods and
// RunEpisode (physics.cc). The files and options are physics_io.cc's.

#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "whirl/sim/physics.h"
#include "whirl/twin/collision_geometry.h"

namespace whirl::sim {
namespace internal {

// Collision filter groups: robot links collide with kitchen parts only, kitchen parts with robot
// links only (the kitchen's own stops are its joint limits; the robot is position-controlled and
// its self-collision is the screen's concern).
inline constexpr int kKitchenGroup = 1 << 6;
inline constexpr int kRobotGroup = 1 << 7;
// Tags in btCollisionObject::m_userIndex2: which side of the world an object is on.
inline constexpr int kTagRobot = 1;
inline constexpr int kTagKitchen = 2;

inline btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

inline btTransform ToBt(const Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  const btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                          R(2, 2));
  return btTransform(basis, ToBt(X.translation()));
}

inline std::string Cm(double m) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << m * 100.0 << " cm";
  return s.str();
}

inline std::string Number(double v, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

// A compound of collision shapes and the children it owns.
struct OwnedCompound {
  std::unique_ptr<btCompoundShape> compound = std::make_unique<btCompoundShape>();
  std::vector<std::unique_ptr<btCollisionShape>> children;
  void Add(const twin::CollisionShape& s, const Pose& X_parent_shape);  // physics_kitchen.cc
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

// Rigid-body inertia (physics_kitchen.cc).
struct MassProperties;

}  // namespace internal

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
    internal::OwnedCompound shape;
    std::vector<int> child_link;  // task.kitchen link of each compound child
    std::unique_ptr<btMultiBodyLinkCollider> collider;
    std::unique_ptr<btMultiBodyJointMotor> friction;
    std::unique_ptr<btMultiBodyJointLimitConstraint> limit;
  };
  struct RobotLink {
    int link = -1;
    bool hand = false;
    internal::OwnedCompound shape;
    std::unique_ptr<internal::RobotBody> body;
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

  // --- Building the world (physics_kitchen.cc). ---
  void Build();
  void BuildKitchen();
  // BuildKitchen's phases, in the order it runs them.
  void AddKitchenBodies(const std::string& where);
  std::vector<std::vector<internal::MassProperties>> KitchenMassParts() const;
  void BuildMultiBody(const std::vector<std::vector<internal::MassProperties>>& parts,
                      const std::string& where);
  void AddKitchenColliders();
  void AddJointConstraints();
  void FindHandle();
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
      const btTransform X = internal::ToBt(task.X_WB * X_BL[l.link]);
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

  // --- The grasp (physics_grasp.cc). ---
  // While a grasp holds, the hand's links do not collide with the grasped body: the open-finger
  // boxes are an envelope of the closed fingers, which touch the handle only where the grasp
  // constraint holds it. After the grasp ends they keep ignoring it until they are clear of it.
  void SetHandIgnores(int body);
  // The deepest penetration (m) of a hand link into `body`, computed on demand (the world's
  // collision detection ignores the pair; the query lifts that for its own duration).
  double HandPenetration(int body);
  void RemoveGrasp();
  void EndGrasp(GraspEnd how);
  void TryGrasp();
  // TryGrasp's first phase: the handle's shape nearest to the grasp centre.
  int NearestHandleShape(const Pose& X_WH, const Eigen::Vector3d& p_WG) const;
  // AfterStep's first phase: ends a grasp that drifted, and lets the hand collide again with the
  // body it ignored once it is clear of it.
  void WatchGrasp();

  // --- The step loop and the guarded contact (physics.cc). ---
  void SingleStep();
  void AfterStep();
  // AfterStep's phases after WatchGrasp, in the order it runs them.
  void GatherContacts();
  void FilterContactForces();
  void RecordContacts(double t);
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

}  // namespace whirl::sim
