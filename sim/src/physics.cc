// The simulated kitchen's physics (docs/simulated-kitchen.md, "Physics"): the kitchen as a
// fixed-base Bullet multibody, the Stretch as kinematic collision bodies, grasping as a
// point-to-point constraint, guarded contact, and the episode's outcome. This file: the step
// loop, the guarded contact and the robot's bounded push ("Guarded contact and contact records",
// "The robot's push is bounded"), KitchenPhysics's public methods and RunEpisode ("An
// episode"); building the world is physics_kitchen.cc's, the grasp physics_grasp.cc's, Impl is
// in physics_impl.h.

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "physics_impl.h"

namespace whirl::sim {

using internal::Cm;
using internal::kTagKitchen;
using internal::kTagRobot;
using internal::Number;
using internal::ToBt;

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
  WatchGrasp();
  GatherContacts();
  FilterContactForces();
  RecordContacts(t);
}

// Contacts between robot links and kitchen parts.
void KitchenPhysics::Impl::GatherContacts() {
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
}

// Filter the forces (a first-order low-pass: the robot's contact sensing is not an impulse
// meter), update the records, and check the guarded-contact limits (RecordContacts).
void KitchenPhysics::Impl::FilterContactForces() {
  const int num_kitchen_links = static_cast<int>(task.kitchen.links().size());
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
}

// The touched pairs' records, and the guarded-contact limits on them, at time t.
void KitchenPhysics::Impl::RecordContacts(double t) {
  const int num_kitchen_links = static_cast<int>(task.kitchen.links().size());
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
                          double frame_period_s, double settle_s, const Eigen::VectorXd* q_kitchen_start) {
  if (trajectory.steps.empty()) {
    throw std::invalid_argument("RunEpisode: task '" + task.name + "': the trajectory has no steps" +
                                (trajectory.ik_failure ? " (IK: " + *trajectory.ik_failure + ")" : ""));
  }
  if (!(frame_period_s > 0)) throw std::invalid_argument("RunEpisode: frame_period_s must be > 0");
  if (!(settle_s >= 0)) throw std::invalid_argument("RunEpisode: settle_s must be >= 0");
  KitchenPhysics physics(task, robot, options);
  physics.Reset(q_kitchen_start != nullptr ? *q_kitchen_start : KitchenPositions(task, task.object_start),
                trajectory.steps.front().q);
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
