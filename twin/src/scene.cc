#include "whirl/twin/scene.h"

#include <cmath>
#include <limits>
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

Scene Scene::FromPoints(const std::vector<Eigen::Vector3f>& points_B, const SceneOptions& options,
                        const RobotModel* robot, const Eigen::VectorXd* q) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("scene options: " + why);
  Scene scene;
  scene.options_ = options;
  scene.stats_.input_points = static_cast<int>(points_B.size());
  std::vector<Pose> X_BL;
  std::vector<std::vector<ShapeGeometry>> geometry;
  if (robot != nullptr) {
    if (q == nullptr) throw std::invalid_argument("scene: a robot model needs its joint state");
    X_BL = robot->ForwardKinematics(*q);
    geometry = PrepareRobotGeometry(*robot);
  }
  // Each shape's bounding-sphere centre in B and the transform from B into the shape frame.
  std::vector<std::vector<Eigen::Vector3d>> shape_centres_B(geometry.size());
  std::vector<std::vector<Pose>> shape_from_B(geometry.size());
  for (size_t l = 0; l < geometry.size(); ++l) {
    for (const ShapeGeometry& g : geometry[l]) {
      shape_centres_B[l].push_back(X_BL[l] * g.centre_L);
      shape_from_B[l].push_back((X_BL[l] * g.X_LS).inverse());
    }
  }
  const double res = options.resolution_m;
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<long long, Voxel> voxels;
  auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x() + (1 << 20)) << 42) ^
           (static_cast<long long>(c.y() + (1 << 20)) << 21) ^ static_cast<long long>(c.z() + (1 << 20));
  };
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
    if (robot != nullptr) {
      bool on_robot = false;
      for (size_t l = 0; l < geometry.size() && !on_robot; ++l) {
        for (size_t k = 0; k < geometry[l].size() && !on_robot; ++k) {
          const ShapeGeometry& g = geometry[l][k];
          if ((p - shape_centres_B[l][k]).norm() > g.bounding_radius + options.self_filter_padding_m) continue;
          on_robot = g.SignedDistance(shape_from_B[l][k] * p) < options.self_filter_padding_m;
        }
      }
      if (on_robot) {
        ++scene.stats_.robot_points;
        continue;
      }
    }
    const Eigen::Vector3i c = (p / res).array().floor().cast<int>();
    Voxel& v = voxels[key(c)];
    v.sum += p;
    ++v.count;
  }
  for (const auto& [k, v] : voxels) {
    if (v.count >= options.min_points_per_voxel) scene.obstacles_.push_back(v.sum / v.count);
  }
  // Deterministic order (the map's is not).
  std::sort(scene.obstacles_.begin(), scene.obstacles_.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  scene.stats_.obstacle_voxels = static_cast<int>(scene.obstacles_.size());
  if (scene.obstacles_.empty()) return scene;

  // Distance field over the obstacles' box plus a margin.
  scene.margin_m_ = 0.5;
  Eigen::Vector3d lo = scene.obstacles_[0], hi = lo;
  for (const auto& p : scene.obstacles_) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  scene.origin_ = lo - Eigen::Vector3d::Constant(scene.margin_m_);
  scene.dims_ = (((hi - lo).array() + 2 * scene.margin_m_) / res).ceil().cast<int>() + 1;
  const long long cells = static_cast<long long>(scene.dims_.x()) * scene.dims_.y() * scene.dims_.z();
  if (cells > 50'000'000LL) {  // 600 MB of grids; 7 m cubed at 2 cm
    throw std::invalid_argument("scene: the obstacles span too large a box for " +
                                std::to_string(res) + " m voxels; crop the cloud");
  }
  scene.occupancy_.assign(cells, 0);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> dist(cells, kInf);
  for (size_t i = 0; i < scene.obstacles_.size(); ++i) {
    Eigen::Vector3i c = Eigen::Vector3i::Zero();
    scene.Cell(scene.obstacles_[i], &c);
    const int idx = scene.Index(c);
    scene.occupancy_[idx] = static_cast<int>(i) + 1;
    dist[idx] = 0.0f;
  }
  const int nmax = scene.dims_.maxCoeff();
  std::vector<float> f, d(nmax), z(nmax + 1);
  std::vector<int> v(nmax);
  for (int axis = 0; axis < 3; ++axis) {
    const int n = scene.dims_[axis];
    f.resize(n);
    d.resize(n);
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int i = 0; i < scene.dims_[a1]; ++i) {
      for (int j = 0; j < scene.dims_[a2]; ++j) {
        Eigen::Vector3i c = Eigen::Vector3i::Zero();
        c[a1] = i;
        c[a2] = j;
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          f[k] = dist[scene.Index(c)];
        }
        DistanceTransform1D(f, d, v, z);
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          dist[scene.Index(c)] = f[k];
        }
      }
    }
  }
  scene.distance_m_.resize(cells);
  // Voxel-centre distance minus a voxel's half diagonal twice (query and obstacle both quantised):
  // a lower bound on the true point distance.
  const float slack = static_cast<float>(res * std::sqrt(3.0));
  for (long long i = 0; i < cells; ++i) {
    scene.distance_m_[i] = std::max(0.0f, std::sqrt(dist[i]) * static_cast<float>(res) - slack);
  }
  return scene;
}

bool Scene::Cell(const Eigen::Vector3d& p, Eigen::Vector3i* c) const {
  for (int a = 0; a < 3; ++a) {
    const int k = static_cast<int>(std::floor((p[a] - origin_[a]) / options_.resolution_m));
    if (k < 0 || k >= dims_[a]) return false;
    (*c)[a] = k;
  }
  return true;
}

double Scene::DistanceLowerBound(const Eigen::Vector3d& p_B) const {
  if (obstacles_.empty()) return std::numeric_limits<double>::infinity();
  Eigen::Vector3i c = Eigen::Vector3i::Zero();
  if (!Cell(p_B, &c)) return margin_m_;  // outside the field: at least the margin away
  return distance_m_[Index(c)];
}

}  // namespace whirl::twin
