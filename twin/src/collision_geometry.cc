#include "whirl/twin/collision_geometry.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <LinearMath/btConvexHullComputer.h>

namespace whirl::twin {

double ShapeGeometry::SignedDistance(const Eigen::Vector3d& p) const {
  switch (kind) {
    case CollisionShape::Kind::kBox: {
      const Eigen::Vector3d q = p.cwiseAbs() - half_extents;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      return outside + inside;
    }
    case CollisionShape::Kind::kCylinder: {
      const double radial = std::hypot(p.x(), p.y()) - radius;
      const double axial = std::abs(p.z()) - half_extents.z();
      const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
      return outside + std::min(std::max(radial, axial), 0.0);
    }
    case CollisionShape::Kind::kSphere:
      return p.norm() - radius;
    case CollisionShape::Kind::kConvexHull: {
      double d = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector4d& pl : planes) d = std::max(d, pl.head<3>().dot(p) - pl[3]);
      return d;
    }
  }
  return std::numeric_limits<double>::infinity();
}

ShapeGeometry PrepareShape(const CollisionShape& shape) {
  ShapeGeometry g;
  g.kind = shape.kind;
  g.X_LS = shape.X_LS;
  g.centre_L = shape.X_LS.translation();
  switch (shape.kind) {
    case CollisionShape::Kind::kBox:
      g.half_extents = shape.size / 2.0;
      g.bounding_radius = g.half_extents.norm();
      break;
    case CollisionShape::Kind::kCylinder:
      g.radius = shape.size.x();
      g.half_extents = Eigen::Vector3d(g.radius, g.radius, shape.size.y() / 2.0);
      g.bounding_radius = std::hypot(g.radius, g.half_extents.z());
      break;
    case CollisionShape::Kind::kSphere:
      g.radius = shape.size.x();
      g.bounding_radius = g.radius;
      break;
    case CollisionShape::Kind::kConvexHull: {
      if (shape.hull_vertices.size() < 4) {
        throw std::invalid_argument("convex hull with fewer than 4 vertices");
      }
      std::vector<double> coords;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& v : shape.hull_vertices) {
        coords.insert(coords.end(), {v.x(), v.y(), v.z()});
        centre += v;
      }
      centre /= static_cast<double>(shape.hull_vertices.size());
      btConvexHullComputer hull;
      hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(shape.hull_vertices.size()),
                   0.0, 0.0);
      for (int f = 0; f < hull.faces.size(); ++f) {
        // Three vertices of the face give its plane; the outward normal points away from the
        // centroid.
        const btConvexHullComputer::Edge* e0 = &hull.edges[hull.faces[f]];
        const btConvexHullComputer::Edge* e1 = e0->getNextEdgeOfFace();
        const btConvexHullComputer::Edge* e2 = e1->getNextEdgeOfFace();
        auto vtx = [&](const btConvexHullComputer::Edge* e) {
          const btVector3& b = hull.vertices[e->getSourceVertex()];
          return Eigen::Vector3d(b.x(), b.y(), b.z());
        };
        const Eigen::Vector3d a = vtx(e0), b = vtx(e1), c = vtx(e2);
        Eigen::Vector3d n = (b - a).cross(c - a);
        if (n.norm() < 1e-12) continue;
        n.normalize();
        if (n.dot(a - centre) < 0) n = -n;
        g.planes.emplace_back(n.x(), n.y(), n.z(), n.dot(a));
      }
      double r = 0;
      for (const auto& v : shape.hull_vertices) r = std::max(r, (v - centre).norm());
      g.centre_L = shape.X_LS * centre;
      g.bounding_radius = r;
      break;
    }
  }
  return g;
}

std::vector<std::vector<ShapeGeometry>> PrepareRobotGeometry(const RobotModel& model) {
  std::vector<std::vector<ShapeGeometry>> out(model.links().size());
  for (size_t i = 0; i < model.links().size(); ++i) {
    for (const CollisionShape& s : model.links()[i].collisions) out[i].push_back(PrepareShape(s));
  }
  return out;
}

double LinkSignedDistance(const std::vector<ShapeGeometry>& shapes, const Pose& X_BL,
                          const Eigen::Vector3d& p_B) {
  double d = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d p_L = X_BL.inverse() * p_B;
  for (const ShapeGeometry& g : shapes) d = std::min(d, g.SignedDistance(g.X_LS.inverse() * p_L));
  return d;
}

}  // namespace whirl::twin
