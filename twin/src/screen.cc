#include "whirl/twin/screen.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "whirl/twin/collision_geometry.h"

namespace whirl::twin {
namespace {

btTransform ToBullet(const Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  const Eigen::Vector3d t = X.translation();
  return btTransform(basis, btVector3(t.x(), t.y(), t.z()));
}

std::unique_ptr<btConvexShape> MakeBulletShape(const CollisionShape& s) {
  std::unique_ptr<btConvexShape> out;
  switch (s.kind) {
    case CollisionShape::Kind::kBox:
      out = std::make_unique<btBoxShape>(btVector3(s.size.x() / 2, s.size.y() / 2, s.size.z() / 2));
      break;
    case CollisionShape::Kind::kCylinder:
      out = std::make_unique<btCylinderShapeZ>(btVector3(s.size.x(), s.size.x(), s.size.y() / 2));
      break;
    case CollisionShape::Kind::kSphere:
      return std::make_unique<btSphereShape>(s.size.x());
    case CollisionShape::Kind::kConvexHull: {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const auto& v : s.hull_vertices) hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
      hull->recalcLocalAabb();
      out = std::move(hull);
      break;
    }
  }
  out->setMargin(0.0);
  return out;
}

}  // namespace

struct Screen::Impl {
  std::vector<std::vector<ShapeGeometry>> geometry;                  // per link
  std::vector<std::vector<std::unique_ptr<btConvexShape>>> bullet;  // per link, per shape
  std::vector<bool> is_gripper;
  Eigen::VectorXd max_speed;  // per position, +inf when unlimited
  int q_base_x = -1, q_lift = -1;
  std::vector<int> q_arm;
  mutable std::vector<Pose> X_BL;
  // Distance from link l's shape k (pose X_BS) to an axis-aligned box of the scene (GJK, made a
  // lower bound; negative when they overlap). A box of no extent along an axis (one point, a
  // surface seen square-on) is given a micrometre there, which GJK needs and safety allows.
  double BoxDistance(int l, size_t k, const Pose& X_BS, const Eigen::AlignedBox3d& box_B) const {
    const Eigen::Vector3d h = (box_B.sizes() / 2).cwiseMax(1e-6);
    btBoxShape box(btVector3(h.x(), h.y(), h.z()));
    box.setMargin(0.0);
    Pose X_BV = Pose::Identity();
    X_BV.translation() = box_B.center();
    return ShapeDistance(bullet[l][k].get(), ToBullet(X_BS), &box, ToBullet(X_BV));
  }

  // A distance between two convex shapes that is never above the true one (negative when they
  // overlap: EPA's depth). GJK (Bullet) finds a closest pair, exact on boxes but only to its
  // tolerance on curved shapes (up to 0.08 mm above the truth on the wheels' cylinders); the
  // gap between the shapes' support planes across that pair's direction is a distance no two of
  // their points can beat, so the smaller of the two is returned.
  static double ShapeDistance(const btConvexShape* a, const btTransform& Xa, const btConvexShape* b,
                              const btTransform& Xb) {
    btVoronoiSimplexSolver simplex;
    btGjkEpaPenetrationDepthSolver epa;
    btGjkPairDetector gjk(a, b, &simplex, &epa);
    btGjkPairDetector::ClosestPointInput input;
    input.m_transformA = Xa;
    input.m_transformB = Xb;
    btPointCollector result;
    gjk.getClosestPoints(input, result, nullptr);
    if (!result.m_hasResult) return 0.0;
    if (result.m_distance <= 0) return result.m_distance;
    const btVector3 n = result.m_normalOnBInWorld;  // from b towards a
    const btVector3 a_low = Xa(a->localGetSupportingVertexWithoutMargin((-n) * Xa.getBasis()));
    const btVector3 b_high = Xb(b->localGetSupportingVertexWithoutMargin(n * Xb.getBasis()));
    return std::min<double>(result.m_distance, (a_low - b_high).dot(n));
  }

  // Bounding-sphere centres of every link's shapes in B, for the pose in X_BL.
  mutable std::vector<std::vector<Eigen::Vector3d>> centres_B;
  void UpdateCentres() const {
    for (size_t l = 0; l < geometry.size(); ++l) {
      for (size_t i = 0; i < geometry[l].size(); ++i) centres_B[l][i] = X_BL[l] * geometry[l][i].centre_L;
    }
  }

  static bool IsBoxLike(const ShapeGeometry& g) {
    return g.kind == CollisionShape::Kind::kBox || g.kind == CollisionShape::Kind::kCylinder;
  }

  // Distance between two links' shapes (centres_B up to date), or any value >= stop_below once
  // they are known to be at least that far apart.
  double LinkLinkDistance(int a, int b, double stop_below) const {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < geometry[a].size(); ++i) {
      const ShapeGeometry& ga = geometry[a][i];
      for (size_t j = 0; j < geometry[b].size(); ++j) {
        const ShapeGeometry& gb = geometry[b][j];
        const double bound = (centres_B[a][i] - centres_B[b][j]).norm() - ga.bounding_radius - gb.bounding_radius;
        if (bound >= stop_below) {
          best = std::min(best, bound);
          continue;
        }
        const Pose Xa = X_BL[a] * ga.X_LS, Xb = X_BL[b] * gb.X_LS;
        // Boxes (and the boxes around cylinders) separated by the margin need no GJK.
        if (IsBoxLike(ga) && IsBoxLike(gb) && BoxesSeparated(ga.half_extents, Xa, gb.half_extents, Xb, stop_below)) {
          best = std::min(best, stop_below);
          continue;
        }
        best = std::min(best, ShapeDistance(bullet[a][i].get(), ToBullet(Xa), bullet[b][j].get(), ToBullet(Xb)));
        if (best < stop_below) return best;
      }
    }
    return best;
  }
};

bool ScreenOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (workspace_B.isEmpty()) return fail("workspace box is empty");
  if (!(clearance_m >= 0) || !(self_clearance_m >= 0)) return fail("clearances must be >= 0");
  if (!(contact_radius_m >= 0)) return fail("contact_radius_m must be >= 0");
  for (const auto& [name, v] : max_speeds) {
    if (!(v > 0)) return fail("max speed of " + name + " must be > 0");
  }
  return true;
}

Screen::Screen(const RobotModel& robot, const Scene& scene, const ScreenOptions& options)
    : robot_(robot), scene_(scene), options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("screen options: " + why);
  Impl& m = *impl_;
  const int num_links = static_cast<int>(robot.links().size());
  m.geometry = PrepareRobotGeometry(robot);
  m.bullet.resize(num_links);
  for (int l = 0; l < num_links; ++l) {
    for (const CollisionShape& s : robot.links()[l].collisions) m.bullet[l].push_back(MakeBulletShape(s));
  }
  m.X_BL.resize(num_links);
  m.centres_B.resize(num_links);
  for (int l = 0; l < num_links; ++l) m.centres_B[l].resize(m.geometry[l].size());
  // Gripper links: the subtree below the gripper root joint's child.
  m.is_gripper.assign(num_links, false);
  if (robot.HasJoint(options.gripper_root_joint)) {
    m.is_gripper[robot.joints()[robot.JointIndex(options.gripper_root_joint)].child_link] = true;
    for (int l : robot.topological_order()) {
      const int pj = robot.links()[l].parent_joint;
      if (pj >= 0 && m.is_gripper[robot.joints()[pj].parent_link]) m.is_gripper[l] = true;
    }
  }
  m.max_speed = Eigen::VectorXd::Constant(robot.num_positions(), std::numeric_limits<double>::infinity());
  for (const Joint& j : robot.joints()) {
    if (j.q_index < 0) continue;
    const auto it = options.max_speeds.find(j.name);
    for (int k = 0; k < j.num_positions(); ++k) {
      if (it != options.max_speeds.end()) m.max_speed[j.q_index + k] = it->second;
    }
  }
  if (robot.HasJoint("translate_mobile_base")) m.q_base_x = robot.joints()[robot.JointIndex("translate_mobile_base")].q_index;
  if (robot.HasJoint("joint_lift")) m.q_lift = robot.joints()[robot.JointIndex("joint_lift")].q_index;
  for (const char* name : {"joint_arm", "joint_arm_l0", "joint_arm_l1", "joint_arm_l2", "joint_arm_l3"}) {
    if (robot.HasJoint(name)) m.q_arm.push_back(robot.joints()[robot.JointIndex(name)].q_index);
  }

  // Self-collision pairs: not adjacent, and not in contact in every sampled configuration.
  std::vector<std::pair<int, int>> candidates;
  for (int a = 0; a < num_links; ++a) {
    for (int b = a + 1; b < num_links; ++b) {
      if (m.geometry[a].empty() || m.geometry[b].empty() || robot.AreAdjacent(a, b)) continue;
      candidates.emplace_back(a, b);
    }
  }
  std::vector<int> touching(candidates.size(), 0);
  std::mt19937_64 rng(20221);
  constexpr int kSamples = 200;
  for (int s = 0; s < kSamples; ++s) {
    Eigen::VectorXd q = robot.ZeroPositions();
    for (const Joint& j : robot.joints()) {
      if (j.q_index < 0) continue;
      for (int k = 0; k < j.num_positions(); ++k) {
        const double lo = std::isfinite(j.lower) ? j.lower : -M_PI;
        const double hi = std::isfinite(j.upper) ? j.upper : M_PI;
        q[j.q_index + k] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    robot.ForwardKinematics(q, &m.X_BL);
    m.UpdateCentres();
    for (size_t p = 0; p < candidates.size(); ++p) {
      const double threshold = options.self_clearance_m - kDistanceToleranceM;
      touching[p] += m.LinkLinkDistance(candidates[p].first, candidates[p].second, threshold) < threshold;
    }
  }
  for (size_t p = 0; p < candidates.size(); ++p) {
    if (touching[p] < kSamples) self_pairs_.push_back(candidates[p]);
  }
}

Screen::~Screen() = default;

Verdict Screen::CheckConfiguration(const Eigen::VectorXd& q, const TrajectoryStep* step,
                                   const Eigen::Vector3d& w_interaction) const {
  robot_.ForwardKinematics(q, &impl_->X_BL);
  Verdict v = SelfCollisionAtCurrentPose();
  if (!v.ok) return v;
  return SceneCollisionAtCurrentPose(step, w_interaction);
}

Verdict Screen::CheckSelfCollision(const Eigen::VectorXd& q) const {
  robot_.ForwardKinematics(q, &impl_->X_BL);
  return SelfCollisionAtCurrentPose();
}

Verdict Screen::CheckSceneCollision(const Eigen::VectorXd& q, const TrajectoryStep* step,
                                    const Eigen::Vector3d& w_interaction) const {
  robot_.ForwardKinematics(q, &impl_->X_BL);
  return SceneCollisionAtCurrentPose(step, w_interaction);
}

Verdict Screen::SelfCollisionAtCurrentPose() const {
  const Impl& m = *impl_;
  m.UpdateCentres();
  Verdict v;
  const double threshold = options_.self_clearance_m - kDistanceToleranceM;  // as the scene's
  for (const auto& [a, b] : self_pairs_) {
    const double d = m.LinkLinkDistance(a, b, threshold);
    if (d < threshold) {
      v.ok = false;
      v.reason = "self_collision";
      v.link = robot_.links()[a].name + "/" + robot_.links()[b].name;
      v.distance_m = d;
      std::ostringstream msg;
      msg.precision(3);
      msg << "links " << v.link << " are " << d * 1e3 << " mm apart (clearance "
          << options_.self_clearance_m * 1e3 << " mm)";
      v.detail = msg.str();
      return v;
    }
  }
  return v;
}

namespace {

// Whether the obstacle belongs to the contact zone around p: the zone is a set of the scene's
// voxels, those whose box of measured points is centred within `radius` of p.
bool InZone(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& p, double radius) {
  return (box.center() - p).squaredNorm() <= radius * radius;
}

}  // namespace

Verdict Screen::SceneCollisionAtCurrentPose(const TrajectoryStep* step,
                                            const Eigen::Vector3d& w_interaction) const {
  const Impl& m = *impl_;
  Verdict v;
  // Within a nanometre of the clearance is at the clearance: faces on the voxel grid (the base's
  // at y = ±0.18 m) are exactly 2 cm from a box that fills its voxel, which rounding must not
  // turn into a collision.
  const double clearance = options_.clearance_m - kDistanceToleranceM;
  const double radius = options_.contact_radius_m;
  // The contact zone applies at the end of segment 2 (the approach's last contact_radius_m,
  // where the fingers must come close to the object) and throughout segment 3.
  const bool contact =
      step != nullptr &&
      (step->contact_allowed ||
       (step->segment == Segment::kApproach && (step->p_BG - w_interaction).norm() <= radius));
  for (int l : robot_.topological_order()) {
    const auto& shapes = m.geometry[l];
    const bool exempt_link = contact && m.is_gripper[l];
    for (size_t k = 0; k < shapes.size(); ++k) {
      const ShapeGeometry& g = shapes[k];
      // Three levels: the bounding sphere against the distance field; then each covering sphere;
      // only a covering sphere that may be within the clearance looks at the obstacles near it.
      if (scene_.DistanceLowerBound(m.X_BL[l] * g.centre_L) > g.bounding_radius + clearance) continue;
      const Pose X_BS = m.X_BL[l] * g.X_LS;
      const Pose X_SB = X_BS.inverse();
      int hit = -1;
      double hit_distance = 0;
      for (const Eigen::Vector4d& sphere : g.cover_L) {
        const Eigen::Vector3d c = m.X_BL[l] * sphere.head<3>();
        const double reach = sphere[3] + clearance;
        if (scene_.DistanceLowerBound(c) > reach) continue;
        scene_.AnyObstacleNear(c, reach, [&](int i) {
          const Eigen::AlignedBox3d& box = scene_.obstacle_boxes()[i];
          // An exempt link may touch what lies in the zone.
          if (exempt_link && (InZone(box, w_interaction, radius) || InZone(box, step->p_BG, radius))) {
            return false;
          }
          // A signed distance changes by at most the distance moved, and every point of the box is
          // within half its diagonal of its centre: d bounds the box's distance from both sides,
          // d - half diagonal <= distance <= d (the upper bound where d is exact).
          double d = g.SignedDistance(X_SB * box.center());
          if (d - box.diagonal().norm() / 2 >= clearance) return false;
          if (!g.SignedDistanceIsExact() || d >= clearance) d = m.BoxDistance(l, k, X_BS, box);
          if (d >= clearance) return false;
          hit = i;
          hit_distance = m.BoxDistance(l, k, X_BS, box);  // reported: the box's, not the centre's
          return true;
        });
        if (hit >= 0) break;
      }
      if (hit >= 0) {
        v.ok = false;
        v.reason = "scene_collision";
        v.link = robot_.links()[l].name;
        v.obstacle_B = scene_.obstacles()[hit];
        v.distance_m = hit_distance;
        std::ostringstream msg;
        msg.precision(3);
        const Eigen::Vector3d size = scene_.obstacle_boxes()[hit].sizes() * 1e3;
        msg << v.link << " is " << hit_distance * 1e3 << " mm from what the camera saw at ["
            << v.obstacle_B->x() << ", " << v.obstacle_B->y() << ", " << v.obstacle_B->z() << "] (";
        if (size.maxCoeff() < 0.05) {
          msg << "a point";
        } else {
          msg << "a " << size.x() << " x " << size.y() << " x " << size.z() << " mm box";
        }
        msg << " in a " << scene_.resolution_m() * 1e3 << " mm voxel; clearance " << options_.clearance_m * 1e3 << " mm)";
        v.detail = msg.str();
        return v;
      }
    }
  }
  return v;
}

Verdict Screen::Check(const Trajectory& traj) const {
  const Impl& m = *impl_;
  Verdict v;
  auto fail = [&](const char* reason, int step, const std::string& link, const std::string& detail) {
    v.ok = false;
    v.reason = reason;
    v.step = step;
    v.link = link;
    v.detail = detail;
    return v;
  };
  // 1. workspace
  for (size_t w = 0; w < traj.waypoints.size(); ++w) {
    if (!options_.workspace_B.contains(traj.waypoints[w])) {
      static const char* names[] = {"pre-contact", "w_interaction", "w_mid", "w_end", "retract"};
      std::ostringstream msg;
      msg.precision(3);
      const Eigen::Vector3d& p = traj.waypoints[w];
      msg << (w < 5 ? names[w] : "waypoint") << " [" << p.x() << ", " << p.y() << ", " << p.z()
          << "] is outside the workspace box";
      return fail("workspace", -1, "", msg.str());
    }
  }
  // 2. ik
  if (traj.ik_failure) return fail("ik", traj.ik_failure_step, "", *traj.ik_failure);
  // 3. joint limits
  for (size_t s = 0; s < traj.steps.size(); ++s) {
    for (const Joint& j : robot_.joints()) {
      if (j.q_index < 0) continue;
      for (int k = 0; k < j.num_positions(); ++k) {
        const double x = traj.steps[s].q[j.q_index + k];
        if (x < j.lower - 1e-9 || x > j.upper + 1e-9) {
          std::ostringstream msg;
          msg.precision(4);
          msg << j.name << " = " << x << " outside " << j.lower << " .. " << j.upper;
          return fail("joint_limit", static_cast<int>(s), j.name, msg.str());
        }
      }
    }
  }
  // 4. velocity
  for (size_t s = 1; s < traj.steps.size(); ++s) {
    const double dt = traj.steps[s].t_s - traj.steps[s - 1].t_s;
    const Eigen::VectorXd dq = traj.steps[s].q - traj.steps[s - 1].q;
    for (const Joint& j : robot_.joints()) {
      if (j.q_index < 0) continue;
      for (int k = 0; k < j.num_positions(); ++k) {
        const int i = j.q_index + k;
        double limit = m.max_speed[i];
        if (i == m.q_base_x) {
          double arm = 0;
          for (int a : m.q_arm) arm += traj.steps[s].q[a];
          if ((m.q_lift >= 0 && traj.steps[s].q[m.q_lift] >= 0.3) || arm >= 0.03) {
            limit = std::min(limit, options_.base_speed_unstowed);
          }
        }
        if (std::abs(dq[i]) > limit * dt + 1e-9) {
          std::ostringstream msg;
          msg.precision(3);
          msg << j.name << " moves at " << (dt > 0 ? std::abs(dq[i]) / dt : INFINITY)
              << " (limit " << limit << ")";
          return fail("velocity", static_cast<int>(s), j.name, msg.str());
        }
      }
    }
  }
  // 5 and 6: self, then scene collisions, over the whole trajectory in that order.
  for (size_t s = 0; s < traj.steps.size(); ++s) {
    robot_.ForwardKinematics(traj.steps[s].q, &m.X_BL);
    Verdict c = SelfCollisionAtCurrentPose();
    if (!c.ok) {
      c.step = static_cast<int>(s);
      return c;
    }
  }
  for (size_t s = 0; s < traj.steps.size(); ++s) {
    robot_.ForwardKinematics(traj.steps[s].q, &m.X_BL);
    Verdict c = SceneCollisionAtCurrentPose(&traj.steps[s], traj.w_interaction);
    if (!c.ok) {
      c.step = static_cast<int>(s);
      return c;
    }
  }
  return v;
}

}  // namespace whirl::twin
