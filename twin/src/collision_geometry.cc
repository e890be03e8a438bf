#include "whirl/twin/collision_geometry.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <LinearMath/btConvexHullComputer.h>

namespace whirl::twin {

namespace {

// The cells of a box of half extents h centred at c (shape frame), as spheres.
std::vector<Eigen::Vector4d> CoverBox(const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  Eigen::Vector3i n;
  Eigen::Vector3d cell;
  for (int a = 0; a < 3; ++a) {
    n[a] = std::max(1, static_cast<int>(std::ceil(2 * h[a] / kCoverCellM - 1e-9)));
    cell[a] = 2 * h[a] / n[a];
  }
  const double r = 0.5 * cell.norm();
  std::vector<Eigen::Vector4d> out;
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d p = c - h + Eigen::Vector3d((i + 0.5) * cell.x(), (j + 0.5) * cell.y(), (k + 0.5) * cell.z());
        out.emplace_back(p.x(), p.y(), p.z(), r);
      }
    }
  }
  return out;
}

ShapeGeometry PrepareShapeNoCover(const CollisionShape& shape);

}  // namespace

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
  ShapeGeometry g = PrepareShapeNoCover(shape);
  // The cover, in the shape frame first, then in the link frame.
  std::vector<Eigen::Vector4d> cover;
  switch (g.kind) {
    case CollisionShape::Kind::kSphere:
      cover.emplace_back(0, 0, 0, g.radius);
      break;
    case CollisionShape::Kind::kConvexHull: {
      Eigen::AlignedBox3d box;
      for (const auto& v : shape.hull_vertices) box.extend(v);
      cover = CoverBox(box.center(), box.sizes() / 2);
      break;
    }
    default:
      cover = CoverBox(Eigen::Vector3d::Zero(), g.half_extents);
  }
  for (const auto& c : cover) {
    const Eigen::Vector3d p = g.X_LS * c.head<3>();
    g.cover_L.emplace_back(p.x(), p.y(), p.z(), c[3]);
  }
  return g;
}

namespace {

ShapeGeometry PrepareShapeNoCover(const CollisionShape& shape) {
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


}  // namespace

bool BoxesSeparated(const Eigen::Vector3d& half_a, const Pose& X_a, const Eigen::Vector3d& half_b,
                    const Pose& X_b, double margin) {
  const Eigen::Vector3d ha = half_a.array() + margin / 2, hb = half_b.array() + margin / 2;
  const Eigen::Matrix3d R = X_a.linear().transpose() * X_b.linear();  // b's axes in a
  const Eigen::Vector3d t = X_a.linear().transpose() * (X_b.translation() - X_a.translation());
  Eigen::Matrix3d absR = R.cwiseAbs().array() + 1e-9;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > ha[i] + absR.row(i).dot(hb)) return true;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(R.col(j))) > absR.col(j).dot(ha) + hb[j]) return true;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * absR(i2, j) + ha[i2] * absR(i1, j);
      const double rb = hb[j1] * absR(i, j2) + hb[j2] * absR(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return true;
    }
  }
  return false;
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
