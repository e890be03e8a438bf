// The kitchen physics' grasp (docs/simulated-kitchen.md, "Grasping (`GraspOptions`)"): a
// point-to-point constraint taken when the closing fingers hold a handle's bar or knob, broken by
// force or drift, released when the gripper opens; the hand's collisions with the grasped body
// while it holds.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "physics_impl.h"

namespace whirl::sim {

using internal::Cm;
using internal::kKitchenGroup;
using internal::kRobotGroup;
using internal::Number;
using internal::ToBt;

namespace {

// A grasp constraint counts as saturated (the pads slipping) at this fraction of its impulse cap.
constexpr double kSaturatedFraction = 0.999;
// A box is a bar when its longest edge is at least this many times its shortest (physics.h).
constexpr double kBarAspect = 2.0;

// The part of the handle's shape S the fingers close on: a bar (its axis and half length in S)
// or a knob (its centre in S: a convex hull's mean vertex, the origin otherwise).
struct HandlePart {
  std::optional<Eigen::Vector3d> bar_S;
  double half_length = 0.0;
  Eigen::Vector3d centre_S = Eigen::Vector3d::Zero();
};

// A bar's axis and half length in S, or none for a knob.
HandlePart PartOf(const twin::CollisionShape& s) {
  HandlePart part;
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox: {
      int longest = 0, shortest = 0;
      s.size.maxCoeff(&longest);
      s.size.minCoeff(&shortest);
      if (s.size[longest] >= kBarAspect * s.size[shortest]) {
        part.bar_S = Eigen::Vector3d::Unit(longest);
        part.half_length = 0.5 * s.size[longest];
      }
      break;
    }
    case twin::CollisionShape::Kind::kCylinder:
      if (s.size.y() >= kBarAspect * 2.0 * s.size.x()) {
        part.bar_S = Eigen::Vector3d::UnitZ();
        part.half_length = 0.5 * s.size.y();
      }
      break;
    case twin::CollisionShape::Kind::kSphere:
      break;
    case twin::CollisionShape::Kind::kConvexHull:
      for (const Eigen::Vector3d& v : s.hull_vertices) part.centre_S += v;
      if (!s.hull_vertices.empty()) part.centre_S /= static_cast<double>(s.hull_vertices.size());
      break;
  }
  return part;
}

// Whether the fingers closing along closing_W at the grasp centre p_WG take `handle` (of the
// handle's shape at X_WS): across a bar, between the fingers and within the pads' reach.
// Otherwise says why in *miss.
bool Takes(const GraspOptions& g, const Pose& X_WS, const HandlePart& handle,
           const Eigen::Vector3d& p_WG, const Eigen::Vector3d& closing_W, std::string* miss) {
  Eigen::Vector3d d_W;  // from the bar's centre line (or the knob's centre) to the grasp centre
  const std::string part = handle.bar_S ? "bar" : "knob";
  if (handle.bar_S) {
    const Eigen::Vector3d bar_W = X_WS.linear() * *handle.bar_S;
    const double cross = std::acos(std::min(1.0, std::abs(bar_W.dot(closing_W))));
    if (cross < g.min_cross_angle_rad) {
      *miss = "the fingers close at " + Number(cross * 180.0 / M_PI, 1) +
              " deg to the handle's bar (at least " +
              Number(g.min_cross_angle_rad * 180.0 / M_PI, 1) + " deg across it)";
      return false;
    }
    const Eigen::Vector3d c_W = X_WS.translation();
    const double t = std::clamp((p_WG - c_W).dot(bar_W), -handle.half_length, handle.half_length);
    d_W = p_WG - (c_W + t * bar_W);
  } else {
    d_W = p_WG - X_WS * handle.centre_S;
  }
  const double along = d_W.dot(closing_W);
  const double across = (d_W - along * closing_W).norm();
  if (std::abs(along) > g.aperture_half_m) {
    *miss = "the handle's " + part + " is " + Cm(std::abs(along)) +
            " from the grasp centre along the closing axis (at most " +
            Cm(g.aperture_half_m) + ": it is not between the fingers)";
    return false;
  }
  if (across > g.pad_reach_m) {
    *miss = "the handle's " + part + " is " + Cm(across) +
            " from the grasp centre across the closing axis (at most " +
            Cm(g.pad_reach_m) + ": the pads do not reach it)";
    return false;
  }
  return true;
}

}  // namespace

void KitchenPhysics::Impl::SetHandIgnores(int body) {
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

double KitchenPhysics::Impl::HandPenetration(int body) {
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

void KitchenPhysics::Impl::RemoveGrasp() {
  if (!grasp) return;
  world->removeMultiBodyConstraint(grasp.get());
  grasp.reset();
  grasp_body = -1;
}

void KitchenPhysics::Impl::EndGrasp(GraspEnd how) {
  if (!grasp) return;
  RemoveGrasp();
  outcome.grasp_end = how;
  outcome.grasp_end_t_s = time();
}

void KitchenPhysics::Impl::TryGrasp() {
  const std::vector<Pose> X_WK = BodyPoses();
  const Pose X_WH = LinkPose(X_WK, handle_link);
  const Pose X_WG = GraspPose_W();
  const Eigen::Vector3d p_WG = X_WG.translation();
  const Eigen::Vector3d closing_W = X_WG.linear().col(0);
  const std::vector<twin::CollisionShape>& shapes = task.kitchen.links()[handle_link].collisions;
  const int nearest = NearestHandleShape(X_WH, p_WG);
  const twin::CollisionShape& s = shapes[nearest];
  const Pose X_WS = X_WH * s.X_LS;
  const GraspOptions& g = options.grasp;
  if (!Takes(g, X_WS, PartOf(s), p_WG, closing_W, &outcome.grasp_miss)) return;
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

// The handle's shape nearest to the grasp centre.
int KitchenPhysics::Impl::NearestHandleShape(const Pose& X_WH, const Eigen::Vector3d& p_WG) const {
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
  return nearest;
}

void KitchenPhysics::Impl::WatchGrasp() {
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
}

}  // namespace whirl::sim
