#include "whirl/twin/collision_geometry.h"

#include <random>

#include <gtest/gtest.h>

namespace whirl::twin {
namespace {

CollisionShape BoxShape(double x, double y, double z) {
  CollisionShape s;
  s.kind = CollisionShape::Kind::kBox;
  s.size = {x, y, z};
  return s;
}

TEST(CollisionGeometryTest, SignedDistancesOfPrimitives) {
  const ShapeGeometry box = PrepareShape(BoxShape(0.2, 0.4, 0.6));
  EXPECT_NEAR(box.SignedDistance({0.3, 0, 0}), 0.2, 1e-12);
  EXPECT_NEAR(box.SignedDistance({0, 0, 0}), -0.1, 1e-12);
  EXPECT_NEAR(box.SignedDistance({0.2, 0.3, 0}), std::hypot(0.1, 0.1), 1e-12);
  CollisionShape c;
  c.kind = CollisionShape::Kind::kCylinder;
  c.size = {0.1, 0.4, 0};
  const ShapeGeometry cyl = PrepareShape(c);
  EXPECT_NEAR(cyl.SignedDistance({0.3, 0, 0}), 0.2, 1e-12);
  EXPECT_NEAR(cyl.SignedDistance({0, 0, 0.5}), 0.3, 1e-12);
  EXPECT_NEAR(cyl.SignedDistance({0, 0, 0}), -0.1, 1e-12);
  CollisionShape h;
  h.kind = CollisionShape::Kind::kConvexHull;
  for (int i = 0; i < 8; ++i) h.hull_vertices.emplace_back(i & 1 ? 0.1 : -0.1, i & 2 ? 0.1 : -0.1, i & 4 ? 0.1 : -0.1);
  const ShapeGeometry hull = PrepareShape(h);
  // A cube as a hull: the plane distance is exact off the faces and a lower bound off the edges.
  EXPECT_NEAR(hull.SignedDistance({0.3, 0, 0}), 0.2, 1e-9);
  EXPECT_LE(hull.SignedDistance({0.2, 0.2, 0}), std::hypot(0.1, 0.1) + 1e-9);
  EXPECT_LT(hull.SignedDistance({0, 0, 0}), 0);
}

// The cover holds the whole shape, inside included: an obstacle deep inside a thick link (the
// base's box is 34 x 36 x 17 cm) is found without first crossing the surface.
TEST(CollisionGeometryTest, CoverSpheresContainTheShape) {
  const ShapeGeometry g = PrepareShape(BoxShape(0.345, 0.36, 0.171));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 3000; ++i) {
    // Points on the surface (projected onto a random face) and inside.
    Eigen::Vector3d p(U(rng) * g.half_extents.x(), U(rng) * g.half_extents.y(), U(rng) * g.half_extents.z());
    const int axis = i % 3;
    if (i % 2 == 0) p[axis] = (U(rng) < 0 ? -1 : 1) * g.half_extents[axis];
    bool covered = false;
    for (const auto& s : g.cover_L) covered |= (s.head<3>() - p).norm() <= s[3] + 1e-12;
    EXPECT_TRUE(covered) << p.transpose();
  }
}

// The separating-axis test never claims boxes are `margin` apart when points of one box come
// closer than that to the other (dense surface samples, 2 mm apart, give the distance to 2 mm).
TEST(CollisionGeometryTest, BoxesSeparatedIsConservative) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  const double margin = 0.02;
  int separated = 0, checked = 0;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d ha(0.05 + 0.05 * std::abs(U(rng)), 0.05 + 0.1 * std::abs(U(rng)), 0.03);
    const Eigen::Vector3d hb(0.04, 0.08 + 0.05 * std::abs(U(rng)), 0.05);
    Pose Xa = Pose::Identity(), Xb = Pose::Identity();
    Xa.linear() = Eigen::AngleAxisd(3 * U(rng), Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
    Xb.linear() = Eigen::AngleAxisd(3 * U(rng), Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
    Xb.translation() = 0.35 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    if (!BoxesSeparated(ha, Xa, hb, Xb, margin)) continue;
    ++separated;
    const ShapeGeometry gb = PrepareShape(BoxShape(2 * hb.x(), 2 * hb.y(), 2 * hb.z()));
    double closest = 1e9;
    for (double x = -ha.x(); x <= ha.x() + 1e-9; x += 0.002) {
      for (double y = -ha.y(); y <= ha.y() + 1e-9; y += 0.002) {
        for (double z : {-ha.z(), ha.z()}) {
          closest = std::min(closest, gb.SignedDistance(Xb.inverse() * (Xa * Eigen::Vector3d(x, y, z))));
        }
      }
    }
    ++checked;
    EXPECT_GT(closest, margin - 0.002) << "trial " << t;
  }
  EXPECT_GT(separated, 50);  // the test exercises the separated branch
  EXPECT_EQ(checked, separated);
}

}  // namespace
}  // namespace whirl::twin
