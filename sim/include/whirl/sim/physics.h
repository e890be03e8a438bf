#pragma once
/// @file The simulated kitchen's physics (Bullet multibody): the kitchen URDF as a fixed-base
/// btMultiBody (joint damping, Coulomb friction, limits, the dishwasher's spring), the Stretch
/// following a trajectory as kinematic collision bodies (position-controlled, as stretch_body
/// drives it), grasping as a point-to-point constraint made when the gripper closes around a
/// handle and broken above a force or a drift limit, and an episode's outcome: each object
/// joint's displacement, the contacts between robot and kitchen, and success by the task's
/// criterion (docs/simulated-kitchen.md, "Physics").
///
/// Frames: W the kitchen world (the kitchen URDF's root), B the robot base at X_WB (task.h), G the
/// grasp centre (link_grasp_center: pointing along its -y, fingers closing along its x).

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/trajectory.h"

namespace whirl::sim {

/// What the kitchen URDF says about its dynamics, beyond RobotModel's kinematics.
struct JointDynamics {
  /// <dynamics damping friction>: N s/m or N m s/rad; Coulomb force N or torque N m.
  double damping = 0.0;
  double friction = 0.0;
  /// <gazebo reference="joint"><springStiffness>, <springReference>: torque (force)
  /// -stiffness * (q - reference), N m/rad (N/m). 0 when the file gives none.
  double spring_stiffness = 0.0;
  double spring_reference = 0.0;
};

struct LinkInertial {
  double mass_kg = 0.0;
  /// Centre of mass in the link frame (m) and the inertia tensor about it (kg m^2), link axes.
  Pose X_LCom = Pose::Identity();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

struct KitchenDynamics {
  /// By joint name, for every prismatic/revolute/continuous joint of the URDF.
  std::map<std::string, JointDynamics> joints;
  /// By link name, for every link with an <inertial>.
  std::map<std::string, LinkInertial> links;
};

/// Reads <inertial>, <dynamics> and the <gazebo> spring extension of a URDF. Throws
/// std::invalid_argument naming the file and the element for a malformed value (a negative mass,
/// damping or friction, an inertia that is not positive definite, a spring on a joint that does
/// not exist).
KitchenDynamics LoadKitchenDynamics(const std::filesystem::path& urdf);

/// When the gripper's closing makes a grasp, and when the grasp lets go. The Stretch's standard
/// gripper: two fingers 0.1 m apart (centres) with 2 cm fingertip pads, the grasp centre between
/// the pads (assets/stretch/README.md).
struct GraspOptions {
  /// The grasped part is the handle link's collision shape nearest to the grasp centre. A box
  /// whose longest edge is at least twice its shortest is a bar along that edge; the fingers must
  /// close across it: the angle between the bar and the closing axis at least this.
  double min_cross_angle_rad = 60.0 * M_PI / 180.0;
  /// The offset d from the bar's centre line (or a knob's centre) to the grasp centre: along the
  /// closing axis |d| at most `aperture_half_m` (the bar between the open fingers' inner faces),
  /// perpendicular to it at most `pad_reach_m` (pad radius + half the bar's thickness).
  double aperture_half_m = 0.038;
  double pad_reach_m = 0.017;
  /// The grasp holds up to this force (N); above it the pads slip. Slip accumulates as the
  /// distance between the grasp centre and the point of the handle it took; beyond
  /// `drift_limit_m` the grasp is lost. The cap applies per axis of W (Bullet's point-to-point
  /// constraint clamps each of its three rows), so a diagonal pull holds up to sqrt(3) times it.
  double break_force_n = 40.0;
  double drift_limit_m = 0.03;

  bool IsValid(std::string* why) const;
};

struct PhysicsOptions {
  /// Fixed time step of the Bullet world (s).
  double time_step_s = 1.0 / 240.0;
  double gravity_m_s2 = 9.81;
  GraspOptions grasp;
  /// stretch_body's guarded moves: the robot stops when a link presses into the kitchen harder
  /// than this (N), or penetrates a fixed part deeper than `stop_penetration_m`. The episode then
  /// ends there (EpisodeOutcome::stopped). 70 N: stretch_body's default contact threshold for the
  /// Stretch RE1's arm and lift (`contact_thresh_N`, legacy newtons; the paper's robot).
  double stop_force_n = 70.0;
  double stop_penetration_m = 0.01;
  /// The contact force tested against `stop_force_n` (and reported as ContactRecord::max_force_n)
  /// is low-pass filtered with this time constant (s): the kinematic robot's impact on a part is
  /// an impulse within one time step, which a real arm's compliance and effort sensing spread out.
  double stop_force_filter_s = 0.05;
  /// Contacts shallower than this (m) that do not push are not recorded.
  double contact_record_depth_m = 0.0005;
  /// The most the robot pushes a kitchen part with (N): stretch_body's largest contact threshold
  /// for the Stretch RE1's arm and lift (`contact_thresh_max_N`, legacy newtons), beyond which
  /// its guarded moves stop the joint. The robot here is kinematic and infinitely stiff, so a
  /// link pressing a part along a direction the part cannot move (a door's handle pressed from
  /// above) or against its limit gets an unbounded impulse from the solver, a tiny share of
  /// which the joint then takes: doors flung open at Bullet's 100 rad/s cap. A time step whose
  /// contact impulses on a part add up to more than max_push_force_n · dt is replaced for that
  /// part: the impulses scaled down to that total, resolved onto its joint through the contact
  /// points and normals, move it from where it was (docs/simulated-kitchen.md).
  double max_push_force_n = 100.0;

  bool IsValid(std::string* why) const;
};

/// One robot link touching one kitchen link during an episode.
struct ContactRecord {
  std::string robot_link;
  std::string kitchen_link;
  double first_t_s = 0.0;
  double last_t_s = 0.0;
  /// The largest filtered contact force (PhysicsOptions::stop_force_filter_s) the robot link put
  /// on a movable kitchen link (N); 0 for the fixed carcass, whose contacts are measured by
  /// penetration alone.
  double max_force_n = 0.0;
  double max_penetration_m = 0.0;
};

/// How a grasp ended. kBrokeForce: the drift passed the limit while the constraint pulled at its
/// cap (the part resisted, along a direction it can move, more than the pads hold: a limit, a
/// stuck or heavy part). kBrokeDrift: the drift passed the limit with the constraint below its
/// cap: the hand went where the part cannot move at all (across a drawer's rails, off a door's
/// arc), a direction in which the joint, not the pads, takes the load.
enum class GraspEnd { kNever, kReleased, kBrokeForce, kBrokeDrift };
/// "never", "released", "broke_force", "broke_drift".
const char* ToString(GraspEnd end);

struct EpisodeOutcome {
  /// Every movable kitchen joint's position at the start and the end (m or rad).
  std::map<std::string, double> joint_start;
  std::map<std::string, double> joint_end;
  /// The task's object joint: end - start, signed so that positive is the goal's direction.
  double object_displacement = 0.0;
  /// IsSuccess(task, end position of the object joint).
  bool success = false;
  /// Whether (and when) the closing gripper took the handle, and how the grasp ended.
  bool grasped = false;
  double grasp_t_s = -1.0;
  GraspEnd grasp_end = GraspEnd::kNever;
  double grasp_end_t_s = -1.0;
  /// Why the closing did not grasp (e.g. "handle 4.2 cm from the grasp centre"), for reports.
  std::string grasp_miss;
  std::vector<ContactRecord> contacts;
  /// The robot stopped on a guarded-contact limit before the trajectory's end.
  bool stopped = false;
  std::string stop_reason;
  double stop_t_s = -1.0;
  /// Time steps in which the robot's contact impulses on a part were capped at
  /// PhysicsOptions::max_push_force_n.
  int push_capped_steps = 0;
  double duration_s = 0.0;
};

/// The state handed to an episode's observer at each frame time.
struct EpisodeFrame {
  double t_s = 0.0;
  Eigen::VectorXd q_robot;
  Eigen::VectorXd q_kitchen;
  bool gripper_closed = false;
  bool grasped = false;
};

/// A Bullet world holding one task's kitchen and the robot. Not copyable; one per thread. Keeps
/// references to `task` and `robot`, which must outlive it.
class KitchenPhysics {
 public:
  /// Builds the world, with the dynamics of LoadKitchenDynamics(task.kitchen_urdf), and resets it
  /// to the task's start: KitchenPositions(task, task.object_start), StartPositions(task, robot). Throws
  /// std::invalid_argument for invalid options, a kitchen whose movable links lack an <inertial>
  /// (zero mass), or a robot without the link `link_grasp_center`.
  KitchenPhysics(const Task& task, const twin::RobotModel& robot, const PhysicsOptions& options = {});
  /// The same with the kitchen's dynamics given (e.g. randomised, or with a spring removed);
  /// every movable joint of task.kitchen must be in `dynamics.joints`.
  KitchenPhysics(const Task& task, const twin::RobotModel& robot, const KitchenDynamics& dynamics,
                 const PhysicsOptions& options = {});
  ~KitchenPhysics();
  KitchenPhysics(const KitchenPhysics&) = delete;
  KitchenPhysics& operator=(const KitchenPhysics&) = delete;

  /// The kitchen at `q_kitchen` (task.kitchen's configuration order, m or rad) with velocities
  /// `v_kitchen` (m/s or rad/s; empty: at rest), the robot at `q_robot`, gripper open, no grasp,
  /// time 0, the outcome cleared (joint_start = q_kitchen). Throws std::invalid_argument for a
  /// vector of the wrong size.
  void Reset(const Eigen::VectorXd& q_kitchen, const Eigen::VectorXd& q_robot,
             const Eigen::VectorXd& v_kitchen = Eigen::VectorXd());
  /// Advances by `duration_s` (rounded so that time_s() stays a whole number of time steps),
  /// moving the robot linearly in joint space from its current configuration to `q_robot`.
  /// `gripper_closed` is the gripper's command during the step: opening (true -> false) releases
  /// a grasp at the step's start; closing (false -> true) tries a grasp at the step's end, when
  /// the fingers have closed (GraspOptions). After a guarded stop the robot stays where it
  /// stopped and the commands are ignored; time still advances.
  void Step(const Eigen::VectorXd& q_robot, bool gripper_closed, double duration_s);

  Eigen::VectorXd kitchen_positions() const;
  Eigen::VectorXd kitchen_velocities() const;
  const Eigen::VectorXd& robot_positions() const;
  double time_s() const;
  /// The gripper's state, whether a grasp holds now, and whether a guarded stop happened.
  bool gripper_closed() const;
  bool grasping() const;
  bool stopped() const;
  /// The outcome so far (joint_end is the current position).
  EpisodeOutcome outcome() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs one episode: the kitchen at the task's start (or at `*q_kitchen_start`, task.kitchen's
/// configuration order: a kitchen nobody reset since the last episode), the robot at `trajectory.steps[0].q`
/// following every step on its time stamps (gripper commands as KitchenPhysics::Step), then
/// `settle_s` more with the robot still; after a guarded stop the trajectory is abandoned and the
/// episode ends `settle_s` after the stop (or at the end of the step in which it stopped, if
/// later). Calls `on_frame` at t = 0, every `frame_period_s` and at the end (when given). An
/// empty trajectory, frame_period_s <= 0 or settle_s < 0 throws std::invalid_argument.
EpisodeOutcome RunEpisode(const Task& task, const twin::RobotModel& robot, const twin::Trajectory& trajectory,
                          const PhysicsOptions& options = {},
                          const std::function<void(const EpisodeFrame&)>& on_frame = {},
                          double frame_period_s = 0.1, double settle_s = 0.5,
                          const Eigen::VectorXd* q_kitchen_start = nullptr);

/// outcome.json: every field of EpisodeOutcome (joint maps, contacts as a list).
std::string OutcomeJson(const EpisodeOutcome& outcome, const Task& task);

}  // namespace whirl::sim
