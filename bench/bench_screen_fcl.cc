/// @file The screen's collision checks side by side with FCL (libfcl 0.7 with an octomap OcTree):
/// the same scene (bench_screen's kitchen, voxels at 2 cm), the same 2,743 configurations, the
/// same link shapes. FCL checks each link shape against an OcTree at the scene's resolution built
/// from the scene's voxels, three ways:
///   exact     fcl::distance to the OcTree's occupied cubes, below the clearance: the screen's
///             question, answered by FCL alone;
///   filtered  the same, asked only of shapes whose grown copy (each half extent + the clearance)
///             collides with the OcTree (fcl::collide): the same answer, FCL at its fastest;
///   grown     fcl::collide of the grown copy alone: fast, but a box grown along its axes is
///             bigger than "within the clearance" at its edges and corners, so it rejects more;
/// and each self-collision pair the screen checks with fcl::distance between the shapes. A
/// configuration collides when a distance is below the clearance (2 cm scene, 5 mm self), links
/// in the same order, stopping at the first. The contact zone is off in both (every link, every
/// obstacle).
/// whirl's obstacles are the boxes of the points measured in each voxel, FCL's OcTree the voxels'
/// whole cubes; so whirl is also run on a scene of the whole cubes, where it must agree with FCL
/// exactly. Prints µs per configuration for the scene part, the self part and both, the ratios,
/// and every configuration where the verdicts differ with the distances each side measured.
/// Run: build/bench/bench_screen_fcl [--repeats N]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include "screen_kitchen.h"

namespace {

using namespace whirl;

// The robot's collision shapes as FCL objects, posed per configuration.
class FclRobot {
 public:
  // `grow_m`: how much the grown copies are grown (the scene's clearance).
  FclRobot(const twin::RobotModel& robot, double grow_m) : robot_(robot) {
    shapes_.resize(robot.links().size());
    for (size_t l = 0; l < robot.links().size(); ++l) {
      for (const twin::CollisionShape& s : robot.links()[l].collisions) {
        shapes_[l].push_back({std::make_unique<fcl::CollisionObjectd>(Geometry(s, 0.0)),
                              std::make_unique<fcl::CollisionObjectd>(Geometry(s, grow_m)), s.X_LS});
      }
    }
  }

  void Place(const Eigen::VectorXd& q) {
    robot_.ForwardKinematics(q, &X_BL_);
    for (size_t l = 0; l < shapes_.size(); ++l) {
      for (Shape& s : shapes_[l]) {
        for (fcl::CollisionObjectd* o : {s.object.get(), s.grown.get()}) {
          o->setTransform(X_BL_[l] * s.X_LS);
          o->computeAABB();
        }
      }
    }
  }

  // The least distance from link l's shapes to `other` (negative: in contact).
  double Distance(int l, const fcl::CollisionObjectd& other) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Shape& s : shapes_[l]) {
      fcl::DistanceRequestd request;
      fcl::DistanceResultd result;
      fcl::distance(s.object.get(), &other, request, result);
      best = std::min(best, result.min_distance);
    }
    return best;
  }

  // Whether a grown copy of link l's shapes touches `other`; with `then_distance`, the least
  // distance of the shapes whose copies do (+inf when none does).
  double GrownThenDistance(int l, const fcl::CollisionObjectd& other, bool then_distance) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Shape& s : shapes_[l]) {
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      if (fcl::collide(s.grown.get(), &other, request, result) == 0) continue;
      if (!then_distance) return -1.0;
      fcl::DistanceRequestd dreq;
      fcl::DistanceResultd dres;
      fcl::distance(s.object.get(), &other, dreq, dres);
      best = std::min(best, dres.min_distance);
    }
    return best;
  }

  double Distance(int a, int b) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Shape& s : shapes_[b]) best = std::min(best, Distance(a, *s.object));
    return best;
  }

  bool HasShapes(int l) const { return !shapes_[l].empty(); }

 private:
  struct Shape {
    std::unique_ptr<fcl::CollisionObjectd> object, grown;
    Pose X_LS;
  };
  static std::shared_ptr<fcl::CollisionGeometryd> Geometry(const twin::CollisionShape& s, double grow) {
    switch (s.kind) {
      case twin::CollisionShape::Kind::kBox:
        return std::make_shared<fcl::Boxd>(s.size.x() + 2 * grow, s.size.y() + 2 * grow, s.size.z() + 2 * grow);
      case twin::CollisionShape::Kind::kCylinder:
        return std::make_shared<fcl::Cylinderd>(s.size.x() + grow, s.size.y() + 2 * grow);
      case twin::CollisionShape::Kind::kSphere:
        return std::make_shared<fcl::Sphered>(s.size.x() + grow);
      case twin::CollisionShape::Kind::kConvexHull:
        break;
    }
    std::fprintf(stderr, "bench_screen_fcl: convex hulls are not set up for FCL here\n");
    std::exit(1);
  }
  const twin::RobotModel& robot_;
  std::vector<std::vector<Shape>> shapes_;
  std::vector<Pose> X_BL_;
};

struct FclVerdict {
  int link = -1;  // scene: the first link too close; self: the pair's index
  double distance = 0;
};

enum class Way { kExact, kFiltered, kGrown };

// Both with the robot posed.
FclVerdict FclScene(const FclRobot& fcl_robot, const twin::RobotModel& robot, const fcl::CollisionObjectd& tree,
                    double clearance, Way way) {
  for (int l : robot.topological_order()) {
    if (!fcl_robot.HasShapes(l)) continue;
    const double d = way == Way::kExact ? fcl_robot.Distance(l, tree)
                                        : fcl_robot.GrownThenDistance(l, tree, way == Way::kFiltered);
    if (d < clearance) return {l, d};
  }
  return {};
}

FclVerdict FclSelf(const FclRobot& fcl_robot, const std::vector<std::pair<int, int>>& pairs, double clearance) {
  for (size_t p = 0; p < pairs.size(); ++p) {
    const double d = fcl_robot.Distance(pairs[p].first, pairs[p].second);
    if (d < clearance) return {static_cast<int>(p), d};
  }
  return {};
}

template <typename F>
double MedianMicrosecondsPerConfig(int repeats, size_t configs, F&& pass) {
  std::vector<double> us;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    pass();
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / configs);
  }
  std::sort(us.begin(), us.end());
  return us[us.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_screen_fcl [--repeats N]\n");
      return 2;
    }
  }
  if (repeats < 1) {
    std::fprintf(stderr, "bench_screen_fcl: --repeats must be >= 1\n");
    return 2;
  }
  bench::ScreenKitchen k;
  const twin::Scene& scene = *k.scene;
  const twin::ScreenOptions options;
  const double res = scene.resolution_m();

  // The OcTree at the scene's resolution, one occupied leaf per voxel centre (octomap's cells
  // are [k·res, (k+1)·res) like the scene's).
  auto octree = std::make_shared<octomap::OcTree>(res);
  for (const Eigen::Vector3d& c : scene.obstacles()) octree->updateNode(octomap::point3d(c.x(), c.y(), c.z()), true);
  octree->updateInnerOccupancy();
  size_t leaves = 0;
  for (auto it = octree->begin_leafs(); it != octree->end_leafs(); ++it) leaves += octree->isNodeOccupied(*it);
  const fcl::CollisionObjectd tree(std::make_shared<fcl::OcTreed>(octree));
  FclRobot fcl_robot(k.robot, options.clearance_m);
  const auto& pairs = k.screen->self_pairs();
  const size_t n = k.steps.size();
  std::printf("scene: %zu voxels of %.0f mm; OcTree: %zu occupied leaves (merged where 8 siblings are); %zu configurations, %zu self pairs\n",
              scene.voxels().size(), res * 1e3, leaves, n, pairs.size());
  const Way ways[] = {Way::kExact, Way::kFiltered, Way::kGrown};
  const char* way_names[] = {"exact", "filtered", "grown"};

  // The same voxels as whole cubes, as FCL's OcTree sees them: each voxel filled by points at
  // its corners (1 µm inside), so whirl answers FCL's question too.
  std::vector<Eigen::Vector3f> corners;
  for (int i = 0; i < static_cast<int>(scene.voxels().size()); ++i) {
    const Eigen::AlignedBox3d cube = scene.VoxelBox(i);
    corners.push_back((cube.min().array() + 1e-6).matrix().cast<float>());
    corners.push_back((cube.max().array() - 1e-6).matrix().cast<float>());
  }
  twin::SceneOptions cube_options;
  cube_options.floor_height_m = std::numeric_limits<double>::lowest();
  const twin::Scene cubes = twin::Scene::FromPoints(corners, cube_options);
  const twin::Screen cube_screen(k.robot, cubes, options);

  // ---- verdicts ----
  int scene_hits = 0, cube_hits = 0, self_hits = 0, self_differ = 0;
  int differ[2][3] = {{0, 0, 0}, {0, 0, 0}};  // [boxes, cubes][FCL way]
  auto same = [&](const twin::Verdict& v, const FclVerdict& f) {
    return v.ok == (f.link < 0) && (v.ok || v.link == k.robot.links()[f.link].name);
  };
  for (size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd& q = k.steps[i].q;
    const twin::Verdict ws = k.screen->CheckSceneCollision(q, nullptr, Eigen::Vector3d::Zero());
    const twin::Verdict wc = cube_screen.CheckSceneCollision(q, nullptr, Eigen::Vector3d::Zero());
    const twin::Verdict wself = k.screen->CheckSelfCollision(q);
    fcl_robot.Place(q);
    scene_hits += !ws.ok;
    cube_hits += !wc.ok;
    self_hits += !wself.ok;
    for (int w = 0; w < 3; ++w) {
      const FclVerdict fs = FclScene(fcl_robot, k.robot, tree, options.clearance_m, ways[w]);
      const bool box_same = same(ws, fs), cube_same = same(wc, fs);
      differ[0][w] += !box_same;
      differ[1][w] += !cube_same;
      if (w == 2 || (box_same && cube_same)) continue;
      std::printf("config %zu, FCL %s %s (%.2f mm); whirl on the cubes %s %s (%.2f mm); whirl on the boxes %s %s (%.2f mm)\n", i,
                  way_names[w], fs.link < 0 ? "clear" : k.robot.links()[fs.link].name.c_str(), fs.distance * 1e3,
                  wc.ok ? "clear" : "hit", wc.link.c_str(), wc.distance_m.value_or(NAN) * 1e3, ws.ok ? "clear" : "hit",
                  ws.link.c_str(), ws.distance_m.value_or(NAN) * 1e3);
    }
    const FclVerdict fself = FclSelf(fcl_robot, pairs, options.self_clearance_m);
    const std::string fself_pair = fself.link < 0 ? "" : k.robot.links()[pairs[fself.link].first].name + "/" +
                                                             k.robot.links()[pairs[fself.link].second].name;
    if (wself.ok != (fself.link < 0) || wself.link != fself_pair) {
      ++self_differ;
      std::printf("config %zu, self: whirl %s %s (%.3f mm), FCL %s (%.3f mm)\n", i, wself.ok ? "clear" : "hit",
                  wself.link.c_str(), wself.distance_m.value_or(NAN) * 1e3, fself.link < 0 ? "clear" : fself_pair.c_str(),
                  fself.distance * 1e3);
    }
  }
  std::printf("\nverdicts: %zu configurations; scene collisions: whirl %d on the boxes of the points, %d on the whole cubes; self %d\n",
              n, scene_hits, cube_hits, self_hits);
  std::printf("\n| configurations whose verdict differs from | FCL exact | FCL filtered | FCL grown |\n|---|---|---|---|\n");
  std::printf("| whirl, obstacles the boxes of the points (the screen) | %d | %d | %d |\n", differ[0][0], differ[0][1], differ[0][2]);
  std::printf("| whirl, obstacles the voxels' whole cubes (as the OcTree) | %d | %d | %d |\n", differ[1][0], differ[1][1], differ[1][2]);
  std::printf("| self-collision, whirl against FCL | %d | | |\n", self_differ);

  // ---- timing ----
  int sink = 0;
  const auto whirl_pass = [&](int part, const twin::Screen& screen) {
    return MedianMicrosecondsPerConfig(repeats, n, [&] {
      for (size_t i = 0; i < n; ++i) {
        const Eigen::VectorXd& q = k.steps[i].q;
        sink += part == 0   ? screen.CheckSceneCollision(q, nullptr, Eigen::Vector3d::Zero()).ok
                : part == 1 ? screen.CheckSelfCollision(q).ok
                            : screen.CheckConfiguration(q, nullptr, Eigen::Vector3d::Zero()).ok;
      }
    });
  };
  // FCL's passes pose the robot once per configuration (FK and transforms), as whirl's do.
  const auto fcl_pass = [&](int part, Way way, int reps) {
    return MedianMicrosecondsPerConfig(reps, n, [&] {
      for (size_t i = 0; i < n; ++i) {
        fcl_robot.Place(k.steps[i].q);
        if (part != 0 && FclSelf(fcl_robot, pairs, options.self_clearance_m).link >= 0) {
          ++sink;
          continue;
        }
        if (part != 1) sink += FclScene(fcl_robot, k.robot, tree, options.clearance_m, way).link;
      }
    });
  };
  const double w_scene = whirl_pass(0, *k.screen), w_self = whirl_pass(1, *k.screen), w_total = whirl_pass(2, *k.screen);
  const double c_scene = whirl_pass(0, cube_screen), c_total = whirl_pass(2, cube_screen);
  const double f_self = fcl_pass(1, Way::kFiltered, repeats);
  std::printf("\n| µs per configuration (median of %d passes; FCL exact: 1 pass) | whirl | FCL | FCL / whirl |\n|---|---|---|---|\n",
              repeats);
  for (int w = 0; w < 3; ++w) {
    const double f_scene = fcl_pass(0, ways[w], ways[w] == Way::kExact ? 1 : repeats);
    const double f_total = fcl_pass(2, ways[w], ways[w] == Way::kExact ? 1 : repeats);
    std::printf("| scene, FCL %s | %.2f | %.1f | %.1f× |\n", way_names[w], w_scene, f_scene, f_scene / w_scene);
    std::printf("| total (self, then scene), FCL %s | %.2f | %.1f | %.1f× |\n", way_names[w], w_total, f_total, f_total / w_total);
  }
  std::printf("| self (%zu pairs) | %.2f | %.1f | %.1f× |\n", pairs.size(), w_self, f_self, f_self / w_self);
  std::printf("| whirl on the whole cubes: scene / total | %.2f / %.2f | | |\n", c_scene, c_total);
  return sink == -12345 ? 1 : 0;
}
