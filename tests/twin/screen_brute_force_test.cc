// The screen against brute force (issue 16; docs/twin.md, "Screen"): on thousands of seeded random
// scenes and configurations of the Stretch, its verdict equals checking every obstacle box against
// every collision shape with an exact distance of its own (boxes and spheres in closed form, the
// wheels' cylinders by GJK), and every self-collision pair with GJK, with no culling at all; adding
// obstacles never makes it more permissive.

#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <random>
#include <set>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <gtest/gtest.h>

#include "whirl/twin/collision_geometry.h"
#include "whirl/twin/screen.h"

namespace whirl::twin {
namespace {

using Eigen::Vector3d;

// ---- an exact box-box distance, independent of the screen's ----
//
// Two boxes intersect iff an edge of one meets the other or a vertex of one lies in the other;
// apart, their closest points are a vertex and the other box, or two edges. So the distance is
// the least of the vertex-to-box and edge-to-edge distances, or -1 when they intersect (any
// negative number: a clearance of 0 must still reject an overlap).

struct Box {
  Vector3d half;
  Pose X_BS;  // the box's frame in B
  std::array<Vector3d, 8> Corners() const {
    std::array<Vector3d, 8> c;
    for (int i = 0; i < 8; ++i) {
      c[i] = X_BS * Vector3d(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(), i & 4 ? half.z() : -half.z());
    }
    return c;
  }
  std::array<std::pair<Vector3d, Vector3d>, 12> Edges() const {
    const auto c = Corners();
    std::array<std::pair<Vector3d, Vector3d>, 12> e;
    int n = 0;
    for (int i = 0; i < 8; ++i) {
      for (int bit : {1, 2, 4}) {
        if ((i & bit) == 0) e[n++] = {c[i], c[i | bit]};
      }
    }
    return e;
  }
  // Distance from p (B) to the solid box; 0 inside.
  double PointDistance(const Vector3d& p_B) const {
    const Vector3d q = (X_BS.inverse() * p_B).cwiseAbs() - half;
    return q.cwiseMax(0.0).norm();
  }
  // Whether the segment a-b (B) meets the solid box (slab clipping in the box frame).
  bool SegmentMeets(const Vector3d& a_B, const Vector3d& b_B) const {
    const Vector3d a = X_BS.inverse() * a_B, d = X_BS.inverse() * b_B - a;
    double t0 = 0, t1 = 1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-15) {
        if (std::abs(a[k]) > half[k]) return false;
        continue;
      }
      double ta = (-half[k] - a[k]) / d[k], tb = (half[k] - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  }
};

// Closest distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9).
double SegmentDistance(const Vector3d& p1, const Vector3d& q1, const Vector3d& p2, const Vector3d& q2) {
  const Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  // Degenerate segments (edges of a box with no extent along an axis) are points.
  if (a < 1e-24 && e < 1e-24) return r.norm();
  if (a < 1e-24) return (p1 - (p2 + d2 * std::clamp(f / e, 0.0, 1.0))).norm();
  if (e < 1e-24) return ((p1 + d1 * std::clamp(-d1.dot(r) / a, 0.0, 1.0)) - p2).norm();
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

double BoxBoxDistance(const Box& A, const Box& B) {
  for (const auto& [a, b] : A.Edges()) {
    if (B.SegmentMeets(a, b)) return -1.0;
  }
  for (const auto& [a, b] : B.Edges()) {
    if (A.SegmentMeets(a, b)) return -1.0;
  }
  double d = std::numeric_limits<double>::infinity();
  for (const Vector3d& c : A.Corners()) d = std::min(d, B.PointDistance(c));
  for (const Vector3d& c : B.Corners()) d = std::min(d, A.PointDistance(c));
  for (const auto& [a0, a1] : A.Edges()) {
    for (const auto& [b0, b1] : B.Edges()) d = std::min(d, SegmentDistance(a0, a1, b0, b1));
  }
  return d;
}

// ---- the Stretch, random configurations, scenes near it ----

class ScreenBruteForceTest : public ::testing::Test {
 protected:
  RobotModel robot_ =
      RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  StretchIk ik_{robot_};
  std::mt19937_64 rng_{2022};
  std::uniform_real_distribution<double> U_{0.0, 1.0};
  std::vector<bool> is_gripper_ = GripperLinks();

  // The links below joint_wrist_roll's child, and that child.
  std::vector<bool> GripperLinks() const {
    std::vector<bool> g(robot_.links().size(), false);
    std::vector<int> stack = {robot_.joints()[robot_.JointIndex("joint_wrist_roll")].child_link};
    while (!stack.empty()) {
      const int l = stack.back();
      stack.pop_back();
      g[l] = true;
      for (const Joint& j : robot_.joints()) {
        if (j.parent_link == l) stack.push_back(j.child_link);
      }
    }
    return g;
  }

  double Uniform(double lo, double hi) { return lo + (hi - lo) * U_(rng_); }

  // Every joint uniform within its limits; the base within 30 cm and a turn of where it started.
  Eigen::VectorXd RandomConfiguration() {
    Eigen::VectorXd q = robot_.ZeroPositions();
    for (const Joint& j : robot_.joints()) {
      if (j.q_index < 0) continue;
      double lo = std::isfinite(j.lower) ? j.lower : -M_PI, hi = std::isfinite(j.upper) ? j.upper : M_PI;
      if (j.name == "translate_mobile_base") lo = -0.3, hi = 0.3;
      q[j.q_index] = Uniform(lo, hi);
    }
    return q;
  }

  // A link's collision shapes posed in B.
  struct Posed {
    CollisionShape shape;
    Pose X_BS;
    // The shape's box (a cylinder's or sphere's bounding box).
    Box Bounds() const {
      const Vector3d& z = shape.size;
      switch (shape.kind) {
        case CollisionShape::Kind::kCylinder: return {Vector3d(z.x(), z.x(), z.y() / 2), X_BS};
        case CollisionShape::Kind::kSphere: return {Vector3d::Constant(z.x()), X_BS};
        default: return {z / 2, X_BS};
      }
    }
  };
  std::vector<Posed> LinkShapes(const std::vector<Pose>& X_BL, int l) const {
    std::vector<Posed> out;
    for (const CollisionShape& s : robot_.links()[l].collisions) out.push_back({s, X_BL[l] * s.X_LS});
    return out;
  }

  // Points near the robot's shapes at q (a random face point pushed out by -1..+8 cm), and one in
  // five anywhere within 30 cm of a shape: many obstacles fall near the clearance, in every direction.
  std::vector<Eigen::Vector3f> PointsNear(const Eigen::VectorXd& q, int n) {
    const std::vector<Pose> X_BL = robot_.ForwardKinematics(q);
    std::vector<Box> boxes;
    for (size_t l = 0; l < robot_.links().size(); ++l) {
      for (const Posed& p : LinkShapes(X_BL, static_cast<int>(l))) boxes.push_back(p.Bounds());
    }
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < n; ++i) {
      const Box& b = boxes[static_cast<size_t>(U_(rng_) * boxes.size()) % boxes.size()];
      Vector3d p_B;
      if (U_(rng_) < 0.2) {
        p_B = b.X_BS.translation() + Vector3d(Uniform(-0.3, 0.3), Uniform(-0.3, 0.3), Uniform(-0.3, 0.3));
      } else {
        Vector3d p(Uniform(-1, 1) * b.half.x(), Uniform(-1, 1) * b.half.y(), Uniform(-1, 1) * b.half.z());
        const int axis = static_cast<int>(U_(rng_) * 3) % 3;
        p[axis] = (U_(rng_) < 0.5 ? -1 : 1) * (b.half[axis] + Uniform(-0.01, 0.08));
        p_B = b.X_BS * p;
      }
      // A patch of 1-8 points within 1.5 cm: obstacle boxes of every extent, points to whole cubes.
      const int patch = 1 + static_cast<int>(U_(rng_) * 8);
      for (int j = 0; j < patch; ++j) {
        const Vector3d q_B = p_B + (j == 0 ? 0.0 : 0.015) * Vector3d(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1));
        if (q_B.z() > 0.05) pts.push_back(q_B.cast<float>());
      }
    }
    return pts;
  }

  // A random contact context: none, the approach's last stretch, or the contact proper, with
  // w_interaction within 8 cm of the grasp centre.
  struct Context {
    std::optional<TrajectoryStep> step;
    Vector3d w_interaction = Vector3d::Zero();
  };
  Context RandomContext(const Eigen::VectorXd& q) {
    Context c;
    const double u = U_(rng_);
    if (u < 1.0 / 3) return c;
    TrajectoryStep s;
    s.q = q;
    s.p_BG = ik_.GraspOf(q).p_BG;
    s.segment = u < 2.0 / 3 ? Segment::kApproach : Segment::kInteraction;
    s.contact_allowed = s.segment == Segment::kInteraction;
    c.w_interaction = s.p_BG + 0.08 * Uniform(0, 1) * Vector3d(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)).normalized();
    c.step = s;
    return c;
  }

  // ---- the brute force ----

  // The first link, in the screen's (topological) order, within the clearance of any obstacle box
  // it may not touch, and every such obstacle's index; -1 when none.
  std::pair<int, std::set<int>> SceneBruteForce(const Scene& scene, const ScreenOptions& o,
                                                const Eigen::VectorXd& q, const Context& c) const {
    const std::vector<Pose> X_BL = robot_.ForwardKinematics(q);
    const double r = o.contact_radius_m;
    const bool contact = c.step && (c.step->contact_allowed ||
                                    (c.step->segment == Segment::kApproach && (c.step->p_BG - c.w_interaction).norm() <= r));
    auto inside_ball = [&](const Eigen::AlignedBox3d& box, const Vector3d& p) {  // its centre is
      const Vector3d centre = (box.min() + box.max()) / 2;
      return (centre - p).norm() <= r;
    };
    for (int l : robot_.topological_order()) {
      std::set<int> hits;
      for (const Posed& shape : LinkShapes(X_BL, l)) {
        for (int i = 0; i < static_cast<int>(scene.voxels().size()); ++i) {
          const Eigen::AlignedBox3d& box = scene.obstacle_boxes()[i];
          if (contact && is_gripper_[l] && (inside_ball(box, c.w_interaction) || inside_ball(box, c.step->p_BG))) {
            continue;
          }
          Pose X_BV = Pose::Identity();
          X_BV.translation() = box.center();
          if (CubeDistance(shape, {box.sizes() / 2, X_BV}) < o.clearance_m - kDistanceToleranceM) hits.insert(i);
        }
      }
      if (!hits.empty()) return {l, hits};
    }
    return {-1, {}};
  }

  static std::unique_ptr<btConvexShape> BulletShape(const CollisionShape& s) {
    std::unique_ptr<btConvexShape> out;
    switch (s.kind) {
      case CollisionShape::Kind::kCylinder:
        out = std::make_unique<btCylinderShapeZ>(btVector3(s.size.x(), s.size.x(), s.size.y() / 2));
        break;
      case CollisionShape::Kind::kSphere:
        out = std::make_unique<btSphereShape>(s.size.x());
        break;
      default:
        out = std::make_unique<btBoxShape>(btVector3(s.size.x() / 2, s.size.y() / 2, s.size.z() / 2));
    }
    out->setMargin(0);
    return out;
  }

  static double Gjk(const btConvexShape& a, const Pose& X_BA, const btConvexShape& b, const Pose& X_BB) {
    auto bullet = [](const Pose& X) {
      const Eigen::Matrix3d& R = X.linear();
      return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                         btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
    };
    btVoronoiSimplexSolver simplex;
    btGjkEpaPenetrationDepthSolver epa;
    btGjkPairDetector gjk(&a, &b, &simplex, &epa);
    btGjkPairDetector::ClosestPointInput in;
    in.m_transformA = bullet(X_BA);
    in.m_transformB = bullet(X_BB);
    btPointCollector out;
    gjk.getClosestPoints(in, out, nullptr);
    return out.m_hasResult ? out.m_distance : 0.0;
  }

  // A shape's distance to an obstacle box: boxes by features, spheres in closed form, cylinders
  // by GJK (the obstacle given a micrometre where it has no extent, as the screen does).
  static double CubeDistance(const Posed& p, const Box& cube) {
    switch (p.shape.kind) {
      case CollisionShape::Kind::kBox: return BoxBoxDistance(p.Bounds(), cube);
      case CollisionShape::Kind::kSphere: return cube.PointDistance(p.X_BS.translation()) - p.shape.size.x();
      default: {
        const Vector3d h = cube.half.cwiseMax(1e-6);
        btBoxShape voxel(btVector3(h.x(), h.y(), h.z()));
        voxel.setMargin(0);
        return Gjk(*BulletShape(p.shape), p.X_BS, voxel, cube.X_BS);
      }
    }
  }

  // The first pair, in `pairs` order, whose shapes GJK finds closer than the clearance.
  std::optional<std::pair<int, int>> SelfBruteForce(const std::vector<std::pair<int, int>>& pairs, double clearance,
                                                    const Eigen::VectorXd& q) const {
    const std::vector<Pose> X_BL = robot_.ForwardKinematics(q);
    for (const auto& [a, b] : pairs) {
      for (const Posed& pa : LinkShapes(X_BL, a)) {
        for (const Posed& pb : LinkShapes(X_BL, b)) {
          if (Gjk(*BulletShape(pa.shape), pa.X_BS, *BulletShape(pb.shape), pb.X_BS) < clearance - kDistanceToleranceM) {
            return std::pair{a, b};
          }
        }
      }
    }
    return std::nullopt;
  }
};

// The exact distance above, checked on its own: against a dense sampling of one box (never
// below the truth, at most half a sample spacing's diagonal above it).
TEST_F(ScreenBruteForceTest, BoxBoxDistanceAgainstSampling) {
  int apart = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Box a{Vector3d(Uniform(0.01, 0.1), Uniform(0.01, 0.1), Uniform(0.01, 0.1)), Pose::Identity()};
    Box b{Vector3d::Constant(0.01), Pose::Identity()};
    a.X_BS.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    b.X_BS.translation() = Vector3d(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)).normalized() * Uniform(0.0, 0.2);
    const double exact = BoxBoxDistance(a, b);
    double sampled = std::numeric_limits<double>::infinity();
    const int n = 30;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
          const Vector3d p = b.X_BS * (Vector3d(i, j, k) * (0.02 / n) - Vector3d::Constant(0.01));
          sampled = std::min(sampled, a.PointDistance(p));
        }
    const double slack = 0.5 * (0.02 / n) * std::sqrt(3.0);
    if (sampled > 0) {
      EXPECT_LE(exact, sampled + 1e-12) << trial;
      EXPECT_GE(exact, sampled - slack) << trial;
      ++apart;
    } else {
      EXPECT_LT(exact, 0) << trial;  // a sample inside: they intersect
    }
  }
  EXPECT_GT(apart, 50);
}

// ≥ 1,000 random scenes and configurations: the screen's scene verdict (ok or not, and the link)
// equals the brute force's, and the voxel it names is one the brute force found.
TEST_F(ScreenBruteForceTest, SceneVerdictEqualsBruteForce) {
  int collisions = 0, clear = 0, near_misses = 0, exempted = 0;
  const Scene empty = Scene::FromPoints({}, {});
  for (int trial = 0; trial < 1200; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration();
    SceneOptions so;
    so.resolution_m = std::array{0.01, 0.02, 0.02, 0.03}[trial % 4];
    ScreenOptions o;
    o.clearance_m = std::array{0.0, 0.01, 0.02, 0.02, 0.04}[trial % 5];
    const Context c = RandomContext(q);
    // 1-4 patches: the model's 31 shapes draw most patches into the clearance, and more would
    // leave too few clear cases.
    std::vector<Eigen::Vector3f> points = PointsNear(q, 1 + static_cast<int>(U_(rng_) * 4));
    if (c.step) {  // and something to touch around the grasp centre, inside the zone and out
      for (int j = 0; j < 6; ++j) {
        const Vector3d p = c.step->p_BG + Uniform(0.0, 0.12) * Vector3d(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)).normalized();
        if (p.z() > 0.05) points.push_back(p.cast<float>());
      }
    }
    const Scene scene = Scene::FromPoints(points, so);
    const Screen screen(robot_, scene, o);
    const TrajectoryStep* step = c.step ? &*c.step : nullptr;
    // The scene part alone: the self-collision verdict comes first in CheckConfiguration.
    const Screen self_only(robot_, empty, o);
    if (!self_only.CheckConfiguration(q, step, c.w_interaction).ok) continue;
    const Verdict v = screen.CheckConfiguration(q, step, c.w_interaction);
    const auto [link, hits] = SceneBruteForce(scene, o, q, c);
    ASSERT_EQ(v.ok, link < 0) << "trial " << trial << ": screen " << v.reason << " " << v.detail << "; brute force "
                              << (link < 0 ? "clear" : robot_.links()[link].name);
    if (c.step) {  // does the contact zone change the brute force's answer here?
      ScreenOptions none = o;
      none.contact_radius_m = 0;
      const auto [link0, hits0] = SceneBruteForce(scene, none, q, c);
      exempted += link0 != link || hits0 != hits;
    }
    if (link < 0) {
      ++clear;
      continue;
    }
    ++collisions;
    EXPECT_EQ(v.link, robot_.links()[link].name) << "trial " << trial;
    ASSERT_TRUE(v.obstacle_B);
    int named = -1;
    for (int i = 0; i < static_cast<int>(scene.voxels().size()); ++i) {
      if ((scene.obstacles()[i] - *v.obstacle_B).norm() < 1e-9) named = i;
    }
    EXPECT_TRUE(hits.count(named)) << "trial " << trial << ": the named voxel is not within the clearance";
    // The box is in the clearance, its centre not: the case issue 16's second part is about.
    const std::vector<Pose> X_BL = robot_.ForwardKinematics(q);
    double centre_distance = std::numeric_limits<double>::infinity();
    for (const Posed& p : LinkShapes(X_BL, link)) {
      centre_distance = std::min(centre_distance, p.shape.kind == CollisionShape::Kind::kBox
                                                      ? p.Bounds().PointDistance(*v.obstacle_B)
                                                      : std::numeric_limits<double>::infinity());
    }
    near_misses += centre_distance >= o.clearance_m;
  }
  // Each kind of case occurs often enough for the test to mean something.
  EXPECT_GT(collisions, 300);
  EXPECT_GT(clear, 150);
  EXPECT_GT(near_misses, 30);
  EXPECT_GT(exempted, 30);
  std::printf("scene: %d collisions (%d with the centre outside the clearance), %d clear; the contact zone changed %d\n",
              collisions, near_misses, clear, exempted);
}

// Adding obstacles never turns a failing verdict into a pass, nor moves a scene_collision to a
// later step: whole trajectories of random samples, in a scene and the same scene with more.
TEST_F(ScreenBruteForceTest, AddingObstaclesNeverHelps) {
  int failing = 0, earlier = 0;
  Eigen::VectorXd q0 = robot_.ZeroPositions();
  q0[robot_.joints()[robot_.JointIndex("joint_lift")].q_index] = 0.6;
  q0[robot_.joints()[robot_.JointIndex("joint_arm")].q_index] = 0.1;
  const Vector3d g = ik_.GraspOf(q0).p_BG;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector3d w = g + Vector3d(Uniform(-0.3, 0.3), Uniform(-0.4, 0.05), Uniform(-0.3, 0.3));
    const Vector3d pull(Uniform(-0.1, 0.1), Uniform(0.0, 0.2), Uniform(-0.05, 0.05));
    Psi psi;
    psi.v = {w.x(), w.y(), w.z(), w.x() + pull.x() / 2, w.y() + pull.y() / 2, w.z() + pull.z() / 2,
             w.x() + pull.x(), w.y() + pull.y(), w.z() + pull.z(), Uniform(-0.3, 0.3), Uniform(-0.3, 0.3), 0, 1};
    const Trajectory t = MakeTrajectory(robot_, ik_, q0, psi);
    if (t.steps.empty()) continue;
    const Eigen::VectorXd& q_mid = t.steps[t.steps.size() / 2].q;
    std::vector<Eigen::Vector3f> a = PointsNear(q_mid, 1 + static_cast<int>(U_(rng_) * 30));
    std::vector<Eigen::Vector3f> b = a;
    for (const auto& p : PointsNear(t.steps[static_cast<size_t>(U_(rng_) * t.steps.size()) % t.steps.size()].q,
                                    1 + static_cast<int>(U_(rng_) * 30))) {
      b.push_back(p);
    }
    const Scene sa = Scene::FromPoints(a, {}), sb = Scene::FromPoints(b, {});
    const Verdict va = Screen(robot_, sa).Check(t), vb = Screen(robot_, sb).Check(t);
    if (va.ok) continue;
    ++failing;
    ASSERT_FALSE(vb.ok) << "trial " << trial << ": " << va.reason << " at step " << va.step << " became a pass";
    if (va.reason == "scene_collision") {
      ASSERT_LE(vb.step, va.step) << "trial " << trial;
      earlier += vb.step < va.step;
    } else {
      EXPECT_EQ(vb.reason, va.reason) << "trial " << trial;
    }
  }
  EXPECT_GT(failing, 300);
  EXPECT_GT(earlier, 20);
}

// Whole trajectories against the brute force, step by step: self-collision over every step
// first, then the scene, as the screen orders them.
TEST_F(ScreenBruteForceTest, TrajectoryVerdictEqualsBruteForce) {
  Eigen::VectorXd q0 = robot_.ZeroPositions();
  q0[robot_.joints()[robot_.JointIndex("joint_lift")].q_index] = 0.6;
  q0[robot_.joints()[robot_.JointIndex("joint_arm")].q_index] = 0.1;
  const Vector3d g = ik_.GraspOf(q0).p_BG;
  int compared = 0, collided = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vector3d w = g + Vector3d(Uniform(-0.2, 0.2), Uniform(-0.3, 0.0), Uniform(-0.2, 0.2));
    Psi psi;
    psi.v = {w.x(), w.y(), w.z(), w.x(), w.y() + 0.05, w.z(), w.x(), w.y() + 0.1, w.z(), Uniform(-0.2, 0.2), 0, 0, 1};
    const Trajectory t = MakeTrajectory(robot_, ik_, q0, psi);
    if (t.steps.empty()) continue;
    const Scene scene = Scene::FromPoints(PointsNear(t.steps[static_cast<size_t>(U_(rng_) * t.steps.size()) % t.steps.size()].q, 12), {});
    const Screen screen(robot_, scene);
    const Verdict v = screen.Check(t);
    if (v.reason == "workspace" || v.reason == "ik" || v.reason == "joint_limit" || v.reason == "velocity") continue;
    ++compared;
    int want_step = -1;
    std::string want_reason = "ok", want_link;
    for (size_t s = 0; s < t.steps.size() && want_step < 0; ++s) {
      if (const auto pair = SelfBruteForce(screen.self_pairs(), ScreenOptions{}.self_clearance_m, t.steps[s].q)) {
        want_step = static_cast<int>(s);
        want_reason = "self_collision";
        want_link = robot_.links()[pair->first].name + "/" + robot_.links()[pair->second].name;
      }
    }
    for (size_t s = 0; s < t.steps.size() && want_step < 0; ++s) {
      const Context c{t.steps[s], t.w_interaction};
      const auto [link, hits] = SceneBruteForce(scene, ScreenOptions{}, t.steps[s].q, c);
      if (link >= 0) {
        want_step = static_cast<int>(s);
        want_reason = "scene_collision";
        want_link = robot_.links()[link].name;
      }
    }
    EXPECT_EQ(v.reason, want_reason) << "trial " << trial;
    EXPECT_EQ(v.step, want_step) << "trial " << trial;
    EXPECT_EQ(v.link, want_link) << "trial " << trial;
    collided += want_reason == "scene_collision";
  }
  EXPECT_GT(compared, 30);
  EXPECT_GT(collided, 10);
}

// ≥ 1,000 random configurations: the self-collision verdict (ok or not, and the pair) equals GJK
// over every shape of every checked pair with no culling; and the pairs the screen leaves out
// (not adjacent, but in contact in all of its 200 seeded configurations) are in contact in every
// configuration here too, so leaving them out loses nothing.
TEST_F(ScreenBruteForceTest, SelfCollisionEqualsBruteForceGjk) {
  const Scene empty = Scene::FromPoints({}, {});
  const ScreenOptions o;
  const Screen screen(robot_, empty, o);
  std::set<std::pair<int, int>> checked(screen.self_pairs().begin(), screen.self_pairs().end());
  std::vector<std::pair<int, int>> left_out;
  for (int a = 0; a < static_cast<int>(robot_.links().size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(robot_.links().size()); ++b) {
      if (robot_.links()[a].collisions.empty() || robot_.links()[b].collisions.empty() || robot_.AreAdjacent(a, b)) continue;
      if (!checked.count({a, b})) left_out.emplace_back(a, b);
    }
  }
  int collisions = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration();
    const Verdict v = screen.CheckConfiguration(q, nullptr, Vector3d::Zero());
    const auto pair = SelfBruteForce(screen.self_pairs(), o.self_clearance_m, q);
    ASSERT_EQ(v.ok, !pair) << "trial " << trial << ": " << v.detail;
    if (pair) {
      ++collisions;
      EXPECT_EQ(v.link, robot_.links()[pair->first].name + "/" + robot_.links()[pair->second].name);
    }
    for (const auto& p : left_out) {
      EXPECT_TRUE(SelfBruteForce({p}, o.self_clearance_m, q))
          << robot_.links()[p.first].name << "/" << robot_.links()[p.second].name << " apart in trial " << trial;
    }
  }
  EXPECT_GT(collisions, 150);
  EXPECT_LT(collisions, 1350);
}

}  // namespace
}  // namespace whirl::twin
