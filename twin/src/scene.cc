#include "whirl/twin/scene.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "whirl/twin/collision_geometry.h"

namespace whirl::twin {
namespace {

// Squared 1-D distance transform (Felzenszwalb & Huttenlocher 2012) of f (length n), in place.
void DistanceTransform1D(std::vector<float>& f, std::vector<float>& d, std::vector<int>& v,
                         std::vector<float>& z) {
  const int n = static_cast<int>(f.size());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    while (true) {
      if (f[v[k]] == kInf) {  // only infinite parabolas so far: replace
        v[k] = q;
        z[k] = -kInf;
        z[k + 1] = kInf;
        break;
      }
      const float s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0f * (q - v[k]));
      if (s <= z[k]) {
        if (k == 0) {
          v[0] = q;
          z[0] = -kInf;
          z[1] = kInf;
          break;
        }
        --k;
        continue;
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = kInf;
      break;
    }
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = f[v[k]] == kInf ? kInf : dq * dq + f[v[k]];
  }
  f = d;
}


// Squared Euclidean distance transform (in cells) of a dims-sized grid, x fastest, in place: 0 at
// occupied cells, +inf elsewhere on input.
void SquaredDistanceTransform3D(const Eigen::Vector3i& dims, std::vector<float>& grid) {
  auto index = [&dims](const Eigen::Vector3i& c) { return (c.z() * dims.y() + c.y()) * dims.x() + c.x(); };
  const int nmax = dims.maxCoeff();
  std::vector<float> f, d(nmax), z(nmax + 1);
  std::vector<int> v(nmax);
  for (int axis = 0; axis < 3; ++axis) {
    const int n = dims[axis];
    f.resize(n);
    d.resize(n);
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int i = 0; i < dims[a1]; ++i) {
      for (int j = 0; j < dims[a2]; ++j) {
        Eigen::Vector3i c = Eigen::Vector3i::Zero();
        c[a1] = i;
        c[a2] = j;
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          f[k] = grid[index(c)];
        }
        DistanceTransform1D(f, d, v, z);
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          grid[index(c)] = f[k];
        }
      }
    }
  }
}

}  // namespace

bool SceneOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(resolution_m >= 0.005 && resolution_m <= 0.5)) return fail("resolution_m must be in 0.005..0.5");
  if (!std::isfinite(floor_height_m)) return fail("floor_height_m must be finite");
  if (!(self_filter_padding_m >= 0)) return fail("self_filter_padding_m must be >= 0");
  if (min_points_per_voxel < 1) return fail("min_points_per_voxel must be >= 1");
  return true;
}


namespace {

// Points on the robot at joint state q: within `padding` of one of its collision shapes.
class RobotPointFilter {
 public:
  RobotPointFilter(const RobotModel& robot, const Eigen::VectorXd& q, double padding)
      : geometry_(PrepareRobotGeometry(robot)), padding_(padding) {
    const std::vector<Pose> X_BL = robot.ForwardKinematics(q);
    for (size_t l = 0; l < geometry_.size(); ++l) {
      for (const ShapeGeometry& g : geometry_[l]) {
        shapes_.push_back({&g, X_BL[l] * g.centre_L, (X_BL[l] * g.X_LS).inverse()});
      }
    }
  }

  bool OnRobot(const Eigen::Vector3d& p_B) const {
    for (const PosedShape& s : shapes_) {
      if ((p_B - s.centre_B).norm() > s.g->bounding_radius + padding_) continue;
      if (s.g->SignedDistance(s.X_SB * p_B) < padding_) return true;
    }
    return false;
  }

 private:
  struct PosedShape {
    const ShapeGeometry* g;
    Eigen::Vector3d centre_B;  // bounding-sphere centre
    Pose X_SB;
  };
  std::vector<std::vector<ShapeGeometry>> geometry_;
  std::vector<PosedShape> shapes_;
  double padding_;
};

// Voxel indices fit 21 bits a coordinate: 20 km of kitchen at 2 cm.
constexpr int kMaxVoxelIndex = (1 << 20) - 1;

long long VoxelKey(const Eigen::Vector3i& k) {
  return (static_cast<long long>(k.x() + (1 << 20)) << 42) |
         (static_cast<long long>(k.y() + (1 << 20)) << 21) | static_cast<long long>(k.z() + (1 << 20));
}

}  // namespace

Scene Scene::FromPoints(const std::vector<Eigen::Vector3f>& points_B, const SceneOptions& options,
                        const RobotModel* robot, const Eigen::VectorXd* q) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("scene options: " + why);
  if (robot != nullptr && q == nullptr) throw std::invalid_argument("scene: a robot model needs its joint state");
  Scene scene;
  scene.options_ = options;
  scene.stats_.input_points = static_cast<int>(points_B.size());
  std::optional<RobotPointFilter> on_robot;
  if (robot != nullptr) on_robot.emplace(*robot, *q, options.self_filter_padding_m);

  // Per voxel: its index, how many points fell in it, and their box.
  struct Voxel {
    Eigen::Vector3i k;
    int count = 0;
    Eigen::AlignedBox3d seen;
  };
  std::unordered_map<long long, Voxel> voxels;
  for (size_t i = 0; i < points_B.size(); ++i) {
    const Eigen::Vector3d p = points_B[i].cast<double>();
    if (!p.allFinite()) {
      throw std::invalid_argument("scene: point " + std::to_string(i) + " is not finite");
    }
    if (options.crop_B && !options.crop_B->contains(p)) {
      ++scene.stats_.cropped_points;
      continue;
    }
    if (p.z() < options.floor_height_m) {
      ++scene.stats_.floor_points;
      continue;
    }
    if (on_robot && on_robot->OnRobot(p)) {
      ++scene.stats_.robot_points;
      continue;
    }
    const Eigen::Vector3i k = scene.VoxelOf(p);
    if (k.cwiseAbs().maxCoeff() > kMaxVoxelIndex) {
      std::ostringstream msg;
      msg << "scene: point " << i << " [" << p.transpose() << "] is farther than "
          << kMaxVoxelIndex * options.resolution_m << " m from the base";
      throw std::invalid_argument(msg.str());
    }
    Voxel& v = voxels[VoxelKey(k)];
    v.k = k;
    ++v.count;
    v.seen.extend(p);
  }
  std::vector<const Voxel*> kept;
  for (const auto& [key, voxel] : voxels) {
    if (voxel.count >= options.min_points_per_voxel) kept.push_back(&voxel);
  }
  // Deterministic order (the map's is not).
  std::sort(kept.begin(), kept.end(), [](const Voxel* a, const Voxel* b) {
    return std::lexicographical_compare(a->k.data(), a->k.data() + 3, b->k.data(), b->k.data() + 3);
  });
  for (const Voxel* v : kept) {
    scene.voxels_.push_back(v->k);
    scene.seen_.push_back(v->seen);
    scene.centres_.push_back(v->seen.center());
  }
  scene.stats_.obstacle_voxels = static_cast<int>(scene.voxels_.size());
  if (!scene.voxels_.empty()) scene.BuildGrid();
  return scene;
}

void Scene::BuildGrid() {
  const double res = options_.resolution_m;
  // The grid spans the voxels' index box plus a margin of whole cells on every side.
  margin_m_ = 0.5;
  const int margin_cells = static_cast<int>(std::ceil(margin_m_ / res));
  Eigen::Vector3i lo = voxels_[0], hi = lo;
  for (const Eigen::Vector3i& k : voxels_) {
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
  }
  grid_lo_ = lo - Eigen::Vector3i::Constant(margin_cells);
  dims_ = hi - lo + Eigen::Vector3i::Constant(2 * margin_cells + 1);
  margin_m_ = margin_cells * res;
  const long long cells = static_cast<long long>(dims_.x()) * dims_.y() * dims_.z();
  if (cells > 50'000'000LL) {  // 400 MB of grids; 7 m cubed at 2 cm
    throw std::invalid_argument("scene: the obstacles span too large a box for " +
                                std::to_string(res) + " m voxels; crop the cloud");
  }
  occupancy_.assign(cells, 0);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> dist(cells, kInf);
  for (size_t i = 0; i < voxels_.size(); ++i) {
    const int idx = Index(voxels_[i] - grid_lo_);
    // Voxels are unique by construction (one map entry each); two in a cell is a broken invariant.
    if (occupancy_[idx] != 0) std::abort();
    occupancy_[idx] = static_cast<int>(i) + 1;
    dist[idx] = 0.0f;
  }
  SquaredDistanceTransform3D(dims_, dist);
  distance_m_.resize(cells);
  // d cells between the query's cell and the nearest occupied cell (centre to centre): any point
  // of the query's cell is at least (d − √3)·res from any obstacle cube (the two cells' centres
  // are each within half a diagonal of the points concerned).
  const float slack = static_cast<float>(std::sqrt(3.0));
  for (long long i = 0; i < cells; ++i) {
    distance_m_[i] = std::max(0.0f, (std::sqrt(dist[i]) - slack) * static_cast<float>(res));
  }
}

Eigen::Vector3i Scene::VoxelOf(const Eigen::Vector3d& p_B) const {
  // Clamped before the conversion: a far point's index only has to lie outside every grid.
  const Eigen::Vector3d k = (p_B / options_.resolution_m).array().floor().cwiseMax(-2e9).cwiseMin(2e9);
  return k.cast<int>();
}

Eigen::AlignedBox3d Scene::VoxelBox(int i) const {
  const Eigen::Vector3d lo = voxels_[i].cast<double>() * options_.resolution_m;
  return Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d::Constant(options_.resolution_m));
}

double Scene::DistanceLowerBound(const Eigen::Vector3d& p_B) const {
  if (voxels_.empty()) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3i c = VoxelOf(p_B) - grid_lo_;
  // Outside the grid: more than the margin from every obstacle cube.
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return margin_m_;
  return distance_m_[Index(c)];
}

std::string SceneResolutionComment(double resolution_m) {
  // The shortest text that reads back as the same double ("0.05", not "0.050000000000000003").
  char text[32];
  const auto end = std::to_chars(text, text + sizeof(text), resolution_m).ptr;
  return "whirl_scene resolution_m " + std::string(text, end);
}

std::optional<double> SceneResolutionFromComments(const std::vector<std::string>& comments,
                                                  const std::string& file) {
  std::optional<double> out;
  for (const std::string& c : comments) {
    std::istringstream in(c);
    std::string tag, field;
    in >> tag >> field;
    if (tag != "whirl_scene") continue;
    double r = 0;
    std::string rest;
    if (field != "resolution_m" || !(in >> r) || (in >> rest) || !(r > 0) || !std::isfinite(r)) {
      throw std::invalid_argument(file + ": malformed scene comment '" + c +
                                  "' (want 'whirl_scene resolution_m R', R > 0 in metres)");
    }
    if (out && *out != r) {
      throw std::invalid_argument(file + ": two scene resolutions, " + std::to_string(*out) +
                                  " and " + std::to_string(r) + " m");
    }
    out = r;
  }
  return out;
}

calibration::PointCloud SceneFileCloud(const Scene& scene) {
  calibration::PointCloud result;
  result.frame = "B";
  result.comments = {SceneResolutionComment(scene.resolution_m())};
  for (const Eigen::AlignedBox3d& box : scene.obstacle_boxes()) {
    result.points.push_back(box.min().cast<float>());
    if (box.max() != box.min()) result.points.push_back(box.max().cast<float>());
  }
  result.width = static_cast<int>(result.points.size());
  return result;
}

}  // namespace whirl::twin
