#include "whirl/calibration/depth_lifting.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace whirl::calibration {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string Str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// The rigid transform in float, unrolled for the per-pixel loop.
struct TransformF {
  float r[9];
  float t[3];
  explicit TransformF(const Pose& X) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r[3 * i + j] = static_cast<float>(X.linear()(i, j));
      t[i] = static_cast<float>(X.translation()(i));
    }
  }
};

/// The range check of a CV_16UC1 pixel as an exact integer interval: raw is valid iff
/// lo <= raw <= hi, i.e. raw * scale lies in [min_depth_m, max_depth_m] and raw > 0.
struct RawRange {
  std::uint32_t lo = 1;
  std::uint32_t hi = 0;  // lo > hi: nothing is valid
};

RawRange RawRangeOf(const LiftOptions& o) {
  const double s = o.depth_scale_m_per_unit;
  // The divisions round: step by one to the exact bounds of raw * s (a step or two at most).
  double lo = std::clamp(std::ceil(o.min_depth_m / s), 1.0, 65536.0);
  while (lo > 1.0 && (lo - 1.0) * s >= o.min_depth_m) lo -= 1.0;
  while (lo <= 65535.0 && lo * s < o.min_depth_m) lo += 1.0;
  double hi = std::clamp(std::floor(o.max_depth_m / s), 0.0, 65535.0);
  while (hi < 65535.0 && (hi + 1.0) * s <= o.max_depth_m) hi += 1.0;
  while (hi >= 1.0 && hi * s > o.max_depth_m) hi -= 1.0;
  RawRange r;
  if (lo > 65535.0 || hi < lo) return r;
  r.lo = static_cast<std::uint32_t>(lo);
  r.hi = static_cast<std::uint32_t>(hi);
  return r;
}

/// The smallest float >= v (for a float z, z >= FloatAtLeast(v) iff z >= v exactly).
float FloatAtLeast(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
/// The largest float <= v.
float FloatAtMost(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

/// Depth of a pixel (m) and whether it is valid (1) or not (0), for both image types. Written
/// without branches so that the block loop below vectorizes.
struct Uint16Depth {
  float scale;
  std::uint32_t lo, span;  // valid iff (raw - lo) <= span, unsigned
  using Pixel = std::uint16_t;
  std::uint32_t Valid(Pixel raw) const { return static_cast<std::uint32_t>(raw) - lo <= span; }
  float Z(Pixel raw) const { return static_cast<float>(raw) * scale; }
};
struct FloatDepth {
  float lo, hi;
  using Pixel = float;
  std::uint32_t Valid(Pixel z) const { return (z >= lo) & (z <= hi); }  // 0 for NaN
  float Z(Pixel z) const { return z; }
};

/// Pixels per block of the lift: small enough for the block's points to stay in L1.
constexpr int kBlock = 64;

/// The per-pixel pass, a block of pixels at a time: first every point of the block and its
/// validity, unconditionally (a branch-free loop the compiler vectorizes), then the points are
/// written out interleaved. Organized: every pixel, NaN where invalid. Dense: only the valid ones,
/// in order. Returns the number of points written.
template <bool kOrganized, bool kCheckRays, typename Depth>
std::size_t LiftPass(const cv::Mat& depth, const Depth& d, const float* __restrict ray_x,
                     const float* __restrict ray_y, const TransformF& X,
                     Eigen::Vector3f* __restrict out_points) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  float* __restrict out = out_points->data();
  const int width = depth.cols;
  const float r00 = X.r[0], r01 = X.r[1], r02 = X.r[2];
  const float r10 = X.r[3], r11 = X.r[4], r12 = X.r[5];
  const float r20 = X.r[6], r21 = X.r[7], r22 = X.r[8];
  const float t0 = X.t[0], t1 = X.t[1], t2 = X.t[2];
  float bx[kBlock], by[kBlock], bz[kBlock];
  std::uint32_t ok[kBlock];
  std::size_t n = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const auto* __restrict row = depth.ptr<typename Depth::Pixel>(v);
    const std::size_t row_start = static_cast<std::size_t>(v) * width;
    for (int u0 = 0; u0 < width; u0 += kBlock) {
      const int len = std::min(kBlock, width - u0);
      const auto* __restrict raw = row + u0;
      const float* __restrict rx = ray_x + row_start + u0;
      const float* __restrict ry = ray_y + row_start + u0;
      std::uint32_t n_ok = 0;
      for (int j = 0; j < len; ++j) {
        std::uint32_t valid = d.Valid(raw[j]);
        if constexpr (kCheckRays) valid &= static_cast<std::uint32_t>(rx[j] == rx[j]);
        ok[j] = valid;
        n_ok += valid;
        const float z = d.Z(raw[j]);
        const float x = rx[j] * z;
        const float y = ry[j] * z;
        bx[j] = r00 * x + r01 * y + r02 * z + t0;
        by[j] = r10 * x + r11 * y + r12 * z + t1;
        bz[j] = r20 * x + r21 * y + r22 * z + t2;
      }
      float* __restrict p = out + 3 * n;
      if (kOrganized || n_ok == static_cast<std::uint32_t>(len)) {
        if (n_ok != static_cast<std::uint32_t>(len)) {
          // NaN where invalid, by bit masks (branch-free, vectorizes).
          const std::uint32_t nan_bits = std::bit_cast<std::uint32_t>(kNaN);
          for (int j = 0; j < len; ++j) {
            const std::uint32_t keep = 0u - ok[j];
            bx[j] = std::bit_cast<float>((std::bit_cast<std::uint32_t>(bx[j]) & keep) |
                                         (nan_bits & ~keep));
            by[j] = std::bit_cast<float>((std::bit_cast<std::uint32_t>(by[j]) & keep) |
                                         (nan_bits & ~keep));
            bz[j] = std::bit_cast<float>((std::bit_cast<std::uint32_t>(bz[j]) & keep) |
                                         (nan_bits & ~keep));
          }
        }
        for (int j = 0; j < len; ++j) {
          p[3 * j] = bx[j];
          p[3 * j + 1] = by[j];
          p[3 * j + 2] = bz[j];
        }
        n += static_cast<std::size_t>(len);
      } else {
        // Branch-free compaction: every point is written at the next free slot, which advances
        // only past valid points (the slot is never beyond the pixel's own index).
        for (int j = 0; j < len; ++j) {
          float* __restrict q = out + 3 * n;
          q[0] = bx[j];
          q[1] = by[j];
          q[2] = bz[j];
          n += ok[j];
        }
      }
    }
  }
  return n;
}

template <typename Depth>
std::size_t Dispatch(const cv::Mat& depth, const Depth& d, bool organized, bool check_rays,
                     const float* rx, const float* ry, const TransformF& X, Eigen::Vector3f* out) {
  if (organized) {
    return check_rays ? LiftPass<true, true>(depth, d, rx, ry, X, out)
                      : LiftPass<true, false>(depth, d, rx, ry, X, out);
  }
  return check_rays ? LiftPass<false, true>(depth, d, rx, ry, X, out)
                    : LiftPass<false, false>(depth, d, rx, ry, X, out);
}

bool InBox(const Eigen::Vector3f& p, const Eigen::AlignedBox3f& box) {
  return p.x() >= box.min().x() && p.y() >= box.min().y() && p.z() >= box.min().z() &&
         p.x() <= box.max().x() && p.y() <= box.max().y() && p.z() <= box.max().z();
}

void CropInPlace(const Eigen::AlignedBox3f& box, PointCloud* cloud) {
  auto& pts = cloud->points;
  if (cloud->is_organized()) {
    for (auto& p : pts) {
      if (!InBox(p, box)) p.setConstant(kNaN);
    }
    return;
  }
  std::size_t n = 0;
  for (const auto& p : pts) {
    if (InBox(p, box)) pts[n++] = p;
  }
  pts.resize(n);
}

/// floor(c) for |c| < 2^62 without a libm call (std::floor is one without SSE4.1).
std::int64_t FloorToInt(double c) {
  const auto t = static_cast<std::int64_t>(c);
  return t - static_cast<std::int64_t>(c < static_cast<double>(t));
}

template <typename Key>
struct VoxelRecord {
  Key key;
  float p[3];
};

/// LSD radix sort of the records by key (`bits` significant bits, 11 per pass), then the
/// centroid of each run of equal keys. Every pass streams through memory: no random access into
/// a table of voxels, which costs a cache miss per point once the voxels outgrow L2.
template <typename Key>
void SortAndAverage(const std::vector<Eigen::Vector3f>& points, const std::int64_t* k_min,
                    const int* shift, int bits, double inv, std::vector<Eigen::Vector3f>* out) {
  constexpr int kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  const std::size_t n = points.size();
  // Scratch kept per thread: fresh pages for two 5 MB buffers cost ~1.5 ms a frame in faults.
  thread_local std::vector<VoxelRecord<Key>> a, b;
  a.resize(n);
  b.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Key key = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int64_t k = FloorToInt(static_cast<double>(points[i][axis]) * inv) - k_min[axis];
      key |= static_cast<Key>(k) << shift[axis];
    }
    a[i] = {key, {points[i].x(), points[i].y(), points[i].z()}};
  }
  const int passes = (bits + kDigitBits - 1) / kDigitBits;
  std::vector<std::size_t> start(kBuckets);
  for (int pass = 0; pass < passes; ++pass) {
    const int s = pass * kDigitBits;
    std::fill(start.begin(), start.end(), 0);
    for (const auto& r : a) ++start[(r.key >> s) & (kBuckets - 1)];
    std::size_t sum = 0;
    for (auto& c : start) sum += std::exchange(c, sum);
    for (const auto& r : a) b[start[(r.key >> s) & (kBuckets - 1)]++] = r;
    a.swap(b);
  }
  out->clear();
  for (std::size_t i = 0; i < n;) {
    double sum[3] = {0.0, 0.0, 0.0};
    std::size_t j = i;
    for (; j < n && a[j].key == a[i].key; ++j) {
      for (int axis = 0; axis < 3; ++axis) sum[axis] += a[j].p[axis];
    }
    const double count = static_cast<double>(j - i);
    out->emplace_back(static_cast<float>(sum[0] / count), static_cast<float>(sum[1] / count),
                      static_cast<float>(sum[2] / count));
    i = j;
  }
}

/// Centroid per occupied voxel of the (finite) points, in ascending voxel order (x index, then
/// y, then z).
void VoxelDownsample(double voxel_m, std::vector<Eigen::Vector3f>* points) {
  if (points->empty()) return;
  const double inv = 1.0 / voxel_m;
  Eigen::Vector3f lo = points->front(), hi = points->front();
  for (const auto& p : *points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Voxel indices relative to the bounding box, packed into one key: x above y above z.
  std::int64_t k_min[3];
  int axis_bits[3];
  for (int axis = 0; axis < 3; ++axis) {
    const double c_lo = static_cast<double>(lo[axis]) * inv;
    const double c_hi = static_cast<double>(hi[axis]) * inv;
    // At most 21 bits of voxel index per axis (the key has 64), and indices that fit int64.
    if (!(c_hi - c_lo < 2.0e6 && std::abs(c_lo) < 4.0e18 && std::abs(c_hi) < 4.0e18)) {
      throw std::invalid_argument(
          "depth lifting: voxel_m = " + Str(voxel_m) + " is too small for the cloud's extent of " +
          Str(hi[axis] - lo[axis]) + " m along axis " + std::to_string(axis));
    }
    k_min[axis] = FloorToInt(c_lo);
    const auto range = static_cast<std::uint64_t>(FloorToInt(c_hi) - k_min[axis]);
    axis_bits[axis] = static_cast<int>(std::bit_width(range));
  }
  const int shift[3] = {axis_bits[1] + axis_bits[2], axis_bits[2], 0};
  const int bits = axis_bits[0] + axis_bits[1] + axis_bits[2];
  std::vector<Eigen::Vector3f> out;
  if (bits <= 32) {
    SortAndAverage<std::uint32_t>(*points, k_min, shift, bits, inv, &out);
  } else {
    SortAndAverage<std::uint64_t>(*points, k_min, shift, bits, inv, &out);
  }
  points->swap(out);
}

/// PCL's StatisticalOutlierRemoval on the finite points; removed points are dropped (dense) or
/// set to NaN (organized).
void RemoveOutliers(int neighbours, double stddev_mul, PointCloud* cloud) {
  auto& pts = cloud->points;
  pcl::PointCloud<pcl::PointXYZ>::Ptr finite(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> index_of;  // finite point -> index in pts
  finite->reserve(pts.size());
  index_of.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].allFinite()) {
      finite->push_back(pcl::PointXYZ(pts[i].x(), pts[i].y(), pts[i].z()));
      index_of.push_back(i);
    }
  }
  if (finite->empty()) return;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(finite);
  sor.setMeanK(neighbours);
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices kept;
  sor.filter(kept);  // ascending indices into `finite`
  if (cloud->is_organized()) {
    std::vector<bool> keep(index_of.size(), false);
    for (const auto k : kept) keep[static_cast<std::size_t>(k)] = true;
    for (std::size_t j = 0; j < index_of.size(); ++j) {
      if (!keep[j]) pts[index_of[j]].setConstant(kNaN);
    }
    return;
  }
  std::size_t n = 0;
  for (const auto k : kept) pts[n++] = pts[index_of[static_cast<std::size_t>(k)]];
  pts.resize(n);
}

}  // namespace

bool LiftOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(std::isfinite(depth_scale_m_per_unit) && depth_scale_m_per_unit > 0)) {
    return fail("depth_scale_m_per_unit must be positive and finite, not " +
                Str(depth_scale_m_per_unit));
  }
  if (!(std::isfinite(min_depth_m) && min_depth_m >= 0)) {
    return fail("min_depth_m must be >= 0 and finite, not " + Str(min_depth_m));
  }
  if (!(max_depth_m > min_depth_m)) {
    return fail("max_depth_m (" + Str(max_depth_m) + ") must exceed min_depth_m (" +
                Str(min_depth_m) + ")");
  }
  if (frame.empty()) return fail("frame must name a frame (\"B\" or \"C\")");
  if (crop_box) {
    if (crop_box->min().hasNaN() || crop_box->max().hasNaN()) {
      return fail("crop_box has a NaN bound");
    }
    if (crop_box->isEmpty()) return fail("crop_box is empty (a min bound exceeds its max)");
  }
  if (!(std::isfinite(voxel_m) && voxel_m >= 0)) {
    return fail("voxel_m must be >= 0 and finite, not " + Str(voxel_m));
  }
  if (organized && voxel_m > 0) {
    return fail("organized cannot be combined with voxel_m > 0 (voxels do not keep the grid)");
  }
  if (outlier_neighbours < 0) {
    return fail("outlier_neighbours must be >= 0, not " + std::to_string(outlier_neighbours));
  }
  if (!(std::isfinite(outlier_stddev_mul) && outlier_stddev_mul >= 0)) {
    return fail("outlier_stddev_mul must be >= 0 and finite, not " + Str(outlier_stddev_mul));
  }
  return true;
}

DepthLifter::DepthLifter(const CameraModel& camera) : camera_(camera) {
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument("depth lifting: camera model: " + why);
  const std::size_t n = static_cast<std::size_t>(camera.width_px) * camera.height_px;
  ray_x_.resize(n);
  ray_y_.resize(n);
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * camera.width_px + u;
      const auto xy = camera.PixelToNormalized(Eigen::Vector2d(u, v));
      if (xy) {
        ray_x_[i] = static_cast<float>(xy->x());
        ray_y_[i] = static_cast<float>(xy->y());
      } else {
        ray_x_[i] = ray_y_[i] = kNaN;
        all_rays_valid_ = false;
      }
    }
  }
}

Eigen::Vector2f DepthLifter::Ray(int u, int v) const {
  if (u < 0 || v < 0 || u >= camera_.width_px || v >= camera_.height_px) {
    throw std::invalid_argument("depth lifting: pixel (" + std::to_string(u) + ", " +
                                std::to_string(v) + ") is outside the " +
                                std::to_string(camera_.width_px) + "x" +
                                std::to_string(camera_.height_px) + " image");
  }
  const std::size_t i = static_cast<std::size_t>(v) * camera_.width_px + u;
  return {ray_x_[i], ray_y_[i]};
}

PointCloud DepthLifter::Lift(const cv::Mat& depth, const Pose& X_BC,
                             const LiftOptions& options) const {
  PointCloud cloud;
  Lift(depth, X_BC, options, &cloud);
  return cloud;
}

void DepthLifter::Lift(const cv::Mat& depth, const Pose& X_BC, const LiftOptions& options,
                       PointCloud* cloud) const {
  if (cloud == nullptr) throw std::invalid_argument("depth lifting: output cloud is null");
  if (depth.empty()) throw std::invalid_argument("depth lifting: depth image is empty");
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1) {
    throw std::invalid_argument("depth lifting: depth image has type " +
                                cv::typeToString(depth.type()) +
                                "; expected CV_16UC1 (units of depth_scale_m_per_unit) or "
                                "CV_32FC1 (m)");
  }
  if (depth.cols != camera_.width_px || depth.rows != camera_.height_px) {
    throw std::invalid_argument("depth lifting: depth image is " + std::to_string(depth.cols) +
                                "x" + std::to_string(depth.rows) + " px but the camera model is " +
                                std::to_string(camera_.width_px) + "x" +
                                std::to_string(camera_.height_px) + " px");
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("depth lifting options: " + why);
  if (!X_BC.matrix().allFinite()) {
    throw std::invalid_argument("depth lifting: X_BC has a non-finite entry");
  }
  if (options.frame == "C" && !X_BC.matrix().isIdentity(1e-12)) {
    throw std::invalid_argument(
        "depth lifting: frame \"C\" keeps points in the camera frame and needs the identity "
        "pose, but X_BC is not the identity (set LiftOptions::frame to the pose's frame)");
  }

  const std::size_t n_pixels = static_cast<std::size_t>(depth.cols) * depth.rows;
  cloud->frame = options.frame;
  cloud->points.resize(n_pixels);  // Eigen's default constructor leaves the memory untouched
  const TransformF X(X_BC);
  std::size_t n = 0;
  if (depth.type() == CV_16UC1) {
    const RawRange r = RawRangeOf(options);
    const Uint16Depth d{static_cast<float>(options.depth_scale_m_per_unit), r.lo,
                        r.hi >= r.lo ? r.hi - r.lo : 0};
    if (r.hi >= r.lo) {
      n = Dispatch(depth, d, options.organized, !all_rays_valid_, ray_x_.data(), ray_y_.data(), X,
                   cloud->points.data());
    } else if (options.organized) {  // no raw value is in range: every pixel is invalid
      std::fill(cloud->points.begin(), cloud->points.end(), Eigen::Vector3f::Constant(kNaN));
      n = n_pixels;
    }
  } else {
    const FloatDepth d{FloatAtLeast(options.min_depth_m), FloatAtMost(options.max_depth_m)};
    n = Dispatch(depth, d, options.organized, !all_rays_valid_, ray_x_.data(), ray_y_.data(), X,
                 cloud->points.data());
  }
  cloud->points.resize(n);

  if (options.organized) {
    cloud->width = depth.cols;
    cloud->height = depth.rows;
  } else {
    cloud->height = 1;
  }
  if (options.crop_box) CropInPlace(*options.crop_box, cloud);
  if (options.voxel_m > 0) VoxelDownsample(options.voxel_m, &cloud->points);
  if (options.outlier_neighbours > 0) {
    RemoveOutliers(options.outlier_neighbours, options.outlier_stddev_mul, cloud);
  }
  if (!options.organized) cloud->width = static_cast<int>(cloud->points.size());
}

PointCloud LiftDepth(const cv::Mat& depth, const CameraModel& camera, const Pose& X_BC,
                     const LiftOptions& options) {
  return DepthLifter(camera).Lift(depth, X_BC, options);
}

}  // namespace whirl::calibration
