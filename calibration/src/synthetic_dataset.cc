#include "whirl/calibration/synthetic_dataset.h"

#include "whirl/calibration/floor.h"
#include "whirl/common/file_io.h"

#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

#include "yaml_util.h"

namespace whirl::calibration {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

}  // namespace

TagBitmap MakeTagBitmap(TagFamily family, int id) {
  apriltag_family_t* f = family == TagFamily::kTag36h11 ? tag36h11_create()
                                                         : tagStandard41h12_create();
  if (id < 0 || id >= static_cast<int>(f->ncodes)) {
    family == TagFamily::kTag36h11 ? tag36h11_destroy(f) : tagStandard41h12_destroy(f);
    throw std::invalid_argument("tag id " + std::to_string(id) + " not in family " +
                                TagFamilyName(family));
  }
  image_u8_t* im = apriltag_to_image(f, id);
  TagBitmap bm;
  bm.total_cells = f->total_width;
  bm.border_cells = f->width_at_border;
  bm.px.resize(static_cast<size_t>(im->width) * im->height);
  for (int r = 0; r < im->height; ++r) {
    for (int c = 0; c < im->width; ++c) bm.px[r * im->width + c] = im->buf[r * im->stride + c];
  }
  image_u8_destroy(im);
  family == TagFamily::kTag36h11 ? tag36h11_destroy(f) : tagStandard41h12_destroy(f);
  return bm;
}

namespace {

Vector2d NormalizedToPixel(const CameraModel& cam, const Vector2d& xy_undistorted) {
  const Vector2d d = cam.Distort(xy_undistorted);
  return {cam.fx_px * d.x() + cam.cx_px, cam.fy_px * d.y() + cam.cy_px};
}

// ---- A small kitchen for colour and depth: floor (z = 0), a back wall, a counter, the robot -----

struct Box {
  Vector3d lo, hi;
  double albedo;
};

struct Scene {
  std::vector<Box> boxes;
  double wall_x = -1.4;
};

Scene KitchenScene() {
  Scene s;
  s.boxes.push_back({{-0.9, -1.55, 0.0}, {0.45, -1.0, 0.9}, 0.68});     // counter
  // The base and the mast as in assets/stretch/README.md, "Where each number comes from".
  s.boxes.push_back({{-0.2865, -0.18, 0.0}, {0.0585, 0.18, 0.171}, 0.15});  // base
  s.boxes.push_back({{-0.086, 0.116, 0.065}, {-0.048, 0.154, 1.35}, 0.2});  // mast
  return s;
}

// Ray o + t d (d not normalized: t is the depth along the camera's z when d = R_BC [x, y, 1]).
// Returns the nearest hit t and the albedo there.
bool CastRay(const Scene& scene, const Vector3d& o, const Vector3d& d, double* t_hit,
             double* albedo) {
  double best = std::numeric_limits<double>::infinity();
  double a = 0;
  if (d.z() < -1e-12) {
    const double t = -o.z() / d.z();
    if (t > 0 && t < best) {
      best = t;
      const Vector3d p = o + t * d;
      const int checker = static_cast<int>(std::floor(p.x() / 0.3) + std::floor(p.y() / 0.3));
      a = (checker & 1) ? 0.42 : 0.58;
    }
  }
  if (d.x() < -1e-12) {
    const double t = (scene.wall_x - o.x()) / d.x();
    if (t > 0 && t < best) {
      best = t;
      a = 0.8;
    }
  }
  for (const Box& b : scene.boxes) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        if (o[i] < b.lo[i] || o[i] > b.hi[i]) hit = false;
        continue;
      }
      double ta = (b.lo[i] - o[i]) / d[i], tb = (b.hi[i] - o[i]) / d[i];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) hit = false;
    }
    if (hit && t0 > 0 && t0 < best) {
      best = t0;
      a = b.albedo;
    }
  }
  if (!std::isfinite(best)) return false;
  *t_hit = best;
  *albedo = a;
  return true;
}

// ---- A Stretch-like arm (simplified from assets/stretch/README.md,
// "Where each number comes from"; the twin's URDF model is the full one) ----

struct StretchJoints {
  double base_x = 0, base_yaw = 0, lift = 0.6, arm = 0.2, wrist_yaw = 0, wrist_pitch = 0,
         wrist_roll = 0;
};

// Pose of the gripper link M in B. Neutral orientation: pointing along -y of B.
Pose GripperPose(const StretchJoints& q) {
  auto Rz = [](double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); };
  auto Rx = [](double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); };
  auto Ry = [](double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); };
  const Eigen::Matrix3d R_base = Rz(q.base_yaw);
  const Vector3d p_base(q.base_x, 0, 0);
  // Arm root on the lift carriage; the arm telescopes along -y (outer tube 0.2225 m + l0..l3).
  const Vector3d p_yaw_in_base(-0.104 + 0.083, -0.25 - q.arm - 0.031, 0.09 + q.lift);
  const Eigen::Matrix3d R_yaw = Rz(q.wrist_yaw);
  const Vector3d p_pitch = p_yaw_in_base + R_yaw * Vector3d(0, -0.019, -0.031);
  const Eigen::Matrix3d R_pitch = R_yaw * Rx(q.wrist_pitch);
  const Vector3d p_roll = p_pitch + R_pitch * Vector3d(0, -0.03, 0);
  const Eigen::Matrix3d R_roll = R_pitch * Ry(-q.wrist_roll);
  Pose X = Pose::Identity();
  X.linear() = R_base * R_roll;
  X.translation() = p_base + R_base * p_roll;
  return X;
}

Pose LookAt(const Vector3d& p_BC, const Vector3d& target_B, double roll_rad) {
  const Vector3d z = (target_B - p_BC).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  Pose X = Pose::Identity();
  X.linear() = R * Eigen::AngleAxisd(roll_rad, Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = p_BC;
  return X;
}

Pose Perturb(const Pose& X, double stddev_m, double stddev_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vector3d w(n(rng) * stddev_rad, n(rng) * stddev_rad, n(rng) * stddev_rad);
  const Vector3d t(n(rng) * stddev_m, n(rng) * stddev_m, n(rng) * stddev_m);
  Pose out = X;
  out.linear() = X.linear() * RotationExp(w);
  out.translation() += X.linear() * t;
  return out;
}

// Per-pixel normalized, undistorted coordinates of pixel centres.
std::vector<Vector2d> NormalizedGrid(const CameraModel& cam) {
  std::vector<Vector2d> grid(static_cast<size_t>(cam.width_px) * cam.height_px);
  for (int v = 0; v < cam.height_px; ++v) {
    for (int u = 0; u < cam.width_px; ++u) {
      const auto xy = cam.PixelToNormalized(Vector2d(u, v));
      grid[v * cam.width_px + u] = xy.value_or(Vector2d(NAN, NAN));
    }
  }
  return grid;
}

// D415 depth noise: the one model of floor.h (DepthNoiseModel, its defaults).
double D415DepthSigmaM(double z_m, double f_px) { return DepthNoiseModel{}.SigmaM(z_m, f_px); }

}  // namespace

bool SyntheticDatasetOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (poses < 3 || poses > 500) return fail("poses must be in 3..500");
  if (!(corner_noise_px >= 0 && corner_noise_px <= 10)) return fail("noise-px must be in 0..10");
  if (!(joint_noise_m >= 0 && joint_noise_m < 0.05)) return fail("joint noise must be in 0..0.05 m");
  if (!(depth_scale_error_stddev >= 0 && depth_scale_error_stddev < 0.05)) {
    return fail("depth scale error stddev must be in 0..0.05");
  }
  if (!(tag_size_m > 0.01 && tag_size_m < 0.5)) return fail("tag size must be in 0.01..0.5 m");
  if (tag_id < 0 || tag_id >= TagFamilyCodeCount(family)) return fail("tag id not in family");
  if (!camera_shift_m.allFinite()) return fail("camera shift must be finite");
  return true;
}

void RenderTag(const CameraModel& camera, TagFamily family, int id,
               const std::array<Vector2d, 4>& corners_px, cv::Mat& image) {
  CV_Assert(image.type() == CV_8UC1);
  const TagBitmap bm = MakeTagBitmap(family, id);
  // Tag plane coordinates in cells, centred, x right, y down (TagCornersInT order).
  const auto corners_cells = TagCornersInT(bm.border_cells);
  std::vector<cv::Point2f> src, dst;
  for (int k = 0; k < 4; ++k) {
    const auto xy = camera.PixelToNormalized(corners_px[k]);
    if (!xy) throw std::invalid_argument("RenderTag: corner outside the lens model");
    src.emplace_back(static_cast<float>(corners_cells[k].x()),
                     static_cast<float>(corners_cells[k].y()));
    dst.emplace_back(static_cast<float>(xy->x()), static_cast<float>(xy->y()));
  }
  // Double precision homography from 4 points.
  cv::Mat H = cv::getPerspectiveTransform(src, dst);
  Eigen::Matrix3d H_nt;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H_nt(r, c) = H.at<double>(r, c);
  const Eigen::Matrix3d H_tn = H_nt.inverse();
  const double half_total = bm.total_cells / 2.0;
  const double white_edge = half_total + 1.0;  // quiet zone
  const double plate_edge = half_total + 2.5;  // the dark gripper plate the tag is glued on
  // Bounding box of the plate in the image.
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double s = -1; s <= 1.0; s += 0.25) {  // edges bend under distortion
        const Eigen::Vector3d e = H_nt * Eigen::Vector3d(sx * plate_edge, s * sy * plate_edge, 1);
        const Eigen::Vector3d f = H_nt * Eigen::Vector3d(s * sx * plate_edge, sy * plate_edge, 1);
        for (const auto& g : {e, f}) {
          const Vector2d uv = NormalizedToPixel(camera, g.hnormalized());
          umin = std::min(umin, uv.x());
          umax = std::max(umax, uv.x());
          vmin = std::min(vmin, uv.y());
          vmax = std::max(vmax, uv.y());
        }
      }
    }
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(umin)) - 1);
  const int u1 = std::min(image.cols - 1, static_cast<int>(std::ceil(umax)) + 1);
  const int v0 = std::max(0, static_cast<int>(std::floor(vmin)) - 1);
  const int v1 = std::min(image.rows - 1, static_cast<int>(std::ceil(vmax)) + 1);
  constexpr int kSub = 4;
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const double background = image.at<uint8_t>(v, u);
      double sum = 0;
      for (int i = 0; i < kSub; ++i) {
        for (int j = 0; j < kSub; ++j) {
          const Vector2d uv(u - 0.5 + (j + 0.5) / kSub, v - 0.5 + (i + 0.5) / kSub);
          const auto xy = camera.PixelToNormalized(uv);
          if (!xy) {
            sum += background;
            continue;
          }
          const Vector2d t = (H_tn * Eigen::Vector3d(xy->x(), xy->y(), 1)).hnormalized();
          const double ax = std::abs(t.x()), ay = std::abs(t.y());
          if (ax < half_total && ay < half_total) {
            const int c = std::clamp(static_cast<int>(std::floor(t.x() + half_total)), 0,
                                     bm.total_cells - 1);
            const int r = std::clamp(static_cast<int>(std::floor(t.y() + half_total)), 0,
                                     bm.total_cells - 1);
            sum += bm.px[r * bm.total_cells + c] > 127 ? 235.0 : 25.0;
          } else if (ax < white_edge && ay < white_edge) {
            sum += 235.0;
          } else if (ax < plate_edge && ay < plate_edge) {
            sum += 55.0;
          } else {
            sum += background;
          }
        }
      }
      image.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(sum / (kSub * kSub));
    }
  }
}

SyntheticDataset GenerateSyntheticDataset(const SyntheticDatasetOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("synthetic dataset: " + why);
  std::mt19937_64 cam_rng(options.camera_seed * 0x9E3779B97F4A7C15ULL + 17);
  std::mt19937_64 rng(options.seed * 0xD1B54A32D192ED03ULL + 5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);

  SyntheticDataset ds;
  // D415 colour stream at 640x480: fx ~ 615 px, modest plumb_bob distortion.
  CameraModel& cam = ds.camera;
  cam.width_px = 640;
  cam.height_px = 480;
  cam.fx_px = 615.0 + 8.0 * U(cam_rng);
  cam.fy_px = cam.fx_px + 1.0 * U(cam_rng);
  cam.cx_px = 319.5 + 6.0 * U(cam_rng);
  cam.cy_px = 239.5 + 5.0 * U(cam_rng);
  cam.distortion = {0.11 + 0.03 * U(cam_rng), -0.22 + 0.05 * U(cam_rng),
                    0.0008 * U(cam_rng), 0.0008 * U(cam_rng), 0.09 + 0.03 * U(cam_rng)};

  // A tripod in front of and to the right of the robot, looking at the arm's workspace.
  const Vector3d p_BC(1.25 + 0.2 * U(cam_rng), -0.8 + 0.25 * U(cam_rng), 1.3 + 0.15 * U(cam_rng));
  const Vector3d target(-0.05 + 0.1 * U(cam_rng), -0.6 + 0.1 * U(cam_rng),
                        0.7 + 0.1 * U(cam_rng));
  ds.X_BC = LookAt(p_BC, target, 0.05 * U(cam_rng));
  ds.X_BC.translation() += options.camera_shift_m;

  // The tag on the gripper's forward (+x at neutral) face, 8 cm along the pointing axis:
  // x_T = +y_M, y_T = -z_M, z_T = -x_M (the tag's front faces +x_M).
  Pose X_MT_nominal = Pose::Identity();
  X_MT_nominal.linear() << 0, 0, -1,  //
      1, 0, 0,                         //
      0, -1, 0;
  X_MT_nominal.translation() = Vector3d(0.045, -0.08, 0.0);
  ds.X_MT = Perturb(X_MT_nominal, options.mount_prior_stddev_m, options.mount_prior_stddev_rad,
                    cam_rng);

  ds.tag.family = options.family;
  ds.tag.id = options.tag_id;
  ds.tag.size_m = options.tag_size_m;
  ds.tag.mount_link = "link_grasp_center";
  if (options.mount_prior) {
    ds.tag.X_MT_prior =
        MountPrior{X_MT_nominal, options.mount_prior_stddev_m, options.mount_prior_stddev_rad};
  }

  const Scene scene = KitchenScene();
  const std::vector<Vector2d> grid = NormalizedGrid(cam);
  const Pose X_CB = ds.X_BC.inverse();
  const auto corners_T = TagCornersInT(options.tag_size_m);
  const double depth_scale = 1.0 + options.depth_scale_error_stddev * N(cam_rng);
  const bool dex = options.motion == SyntheticMotion::kDexWrist;

  int attempts = 0;
  while (static_cast<int>(ds.frames.size()) < options.poses) {
    if (++attempts > 200000) {
      throw std::runtime_error("synthetic dataset: found only " +
                               std::to_string(ds.frames.size()) + " poses with the tag in view");
    }
    StretchJoints q;
    q.base_x = 0.25 * U(rng);
    q.base_yaw = 0.5 * U(rng);
    q.lift = 0.7 + 0.35 * U(rng);
    q.arm = 0.25 + 0.25 * U(rng);
    q.wrist_yaw = 0.9 * U(rng);
    if (dex) {
      q.wrist_pitch = -0.15 + 0.55 * U(rng);
      q.wrist_roll = 0.6 * U(rng);
    }
    const Pose X_BM_true = GripperPose(q);
    const Pose X_CT = X_CB * X_BM_true * ds.X_MT;
    // The tag's front (-z_T) must face the camera within 55 degrees.
    const Vector3d front_C = -X_CT.linear().col(2);
    const Vector3d to_camera = -X_CT.translation().normalized();
    if (front_C.dot(to_camera) < std::cos(55.0 * M_PI / 180.0)) continue;
    SyntheticFrame frame;
    bool visible = true;
    double min_edge_px = 1e9;
    std::array<Vector2d, 4> true_px;
    for (int k = 0; k < 4 && visible; ++k) {
      const auto uv = cam.Project(X_CT * corners_T[k]);
      if (!uv || !cam.InImage(*uv, 25.0)) visible = false;
      if (visible) true_px[k] = *uv;
    }
    if (!visible) continue;
    for (int k = 0; k < 4; ++k) min_edge_px = std::min(min_edge_px, (true_px[k] - true_px[(k + 1) % 4]).norm());
    if (min_edge_px < 24.0) continue;
    for (int k = 0; k < 4; ++k) {
      frame.corners_px[k] =
          true_px[k] + options.corner_noise_px * Vector2d(N(rng), N(rng));
    }
    frame.X_BM_true = X_BM_true;
    StretchJoints reported = q;
    if (options.joint_noise_m > 0) {
      const double s = options.joint_noise_m, s_rad = options.joint_noise_m / 0.25;
      reported.base_x += s * N(rng);
      reported.lift += s * N(rng);
      reported.arm += s * N(rng);
      reported.base_yaw += s_rad * N(rng) * 0.1;
      reported.wrist_yaw += s_rad * N(rng);
      if (dex) {
        reported.wrist_pitch += s_rad * N(rng);
        reported.wrist_roll += s_rad * N(rng);
      }
    }
    frame.X_BM = GripperPose(reported);

    // Colour (grey first) and depth by ray casting the kitchen.
    cv::Mat gray(cam.height_px, cam.width_px, CV_8UC1);
    if (options.depth) frame.depth_mm = cv::Mat::zeros(cam.height_px, cam.width_px, CV_16UC1);
    const double gain = 0.75 + 0.3 * U(rng);
    const Vector2d gradient(0.25 * U(rng), 0.25 * U(rng));
    const double offset = 12.0 * U(rng);
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    for (int v = 0; v < cam.height_px; ++v) {
      for (int u = 0; u < cam.width_px; ++u) {
        const Vector2d& xy = grid[v * cam.width_px + u];
        double t = 0, albedo = 0.5;
        const bool hit = xy.allFinite() &&
                         CastRay(scene, ds.X_BC.translation(),
                                 ds.X_BC.linear() * Vector3d(xy.x(), xy.y(), 1.0), &t, &albedo);
        const double light = 1.0 + gradient.x() * (u / 640.0 - 0.5) + gradient.y() * (v / 480.0 - 0.5);
        gray.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(255.0 * albedo * light);
        if (options.depth && hit && u >= 40 && U01(rng) > 0.01) {
          const double z = t * depth_scale + D415DepthSigmaM(t, cam.fx_px) * N(rng);
          if (z > 0.2 && z < 10.0) frame.depth_mm.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(z * 1000.0));
        }
      }
    }
    RenderTag(cam, options.family, options.tag_id, frame.corners_px, gray);
    if (options.depth) {
      // The gripper plate occludes what lies behind it.
      const Eigen::Vector3d n_C = X_CT.linear().col(2);
      const double plate_half = options.tag_size_m * 0.8;
      for (int v = 0; v < cam.height_px; ++v) {
        for (int u = 0; u < cam.width_px; ++u) {
          const Vector2d& xy = grid[v * cam.width_px + u];
          if (!xy.allFinite() || u < 40) continue;
          const Vector3d ray(xy.x(), xy.y(), 1.0);
          const double denom = n_C.dot(ray);
          if (std::abs(denom) < 1e-9) continue;
          const double z = n_C.dot(X_CT.translation()) / denom;
          const Vector3d p_T = X_CT.inverse() * (z * ray);
          if (z > 0 && std::abs(p_T.x()) < plate_half && std::abs(p_T.y()) < plate_half) {
            const double zn = z * depth_scale + D415DepthSigmaM(z, cam.fx_px) * N(rng);
            frame.depth_mm.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(zn * 1000.0));
          }
        }
      }
    }
    // Optics and sensor: defocus blur, exposure and illumination, shot/read noise.
    cv::Mat f;
    gray.convertTo(f, CV_32F);
    const double blur = 0.5 + 0.35 * U(rng);
    cv::GaussianBlur(f, f, cv::Size(0, 0), blur);
    cv::Mat noise(f.size(), CV_32F);
    cv::RNG noise_rng(rng());  // seeded from the dataset's stream, never OpenCV's global one
    noise_rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    f = f * gain + offset + noise;
    cv::Mat g8;
    f.convertTo(g8, CV_8U);
    std::vector<cv::Mat> channels = {g8 * 0.95, g8, g8 * 1.04};
    cv::merge(channels, frame.image_bgr);
    ds.frames.push_back(std::move(frame));
  }
  return ds;
}

void WriteSyntheticDataset(const SyntheticDataset& ds, const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder / "frames");
  const bool depth = !ds.frames.empty() && !ds.frames.front().depth_mm.empty();
  if (depth) std::filesystem::create_directories(folder / "depth");
  SaveCameraYaml(ds.camera, folder / "camera.yaml");
  SaveTagYaml(ds.tag, folder / "tag.yaml");
  std::string lines;
  for (size_t i = 0; i < ds.frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%03zu.png", i);
    const SyntheticFrame& fr = ds.frames[i];
    if (!cv::imwrite((folder / "frames" / name).string(), fr.image_bgr)) {
      throw std::runtime_error((folder / "frames" / name).string() + ": cannot write");
    }
    nlohmann::json j;
    j["image"] = std::string("frames/") + name;
    if (depth) {
      if (!cv::imwrite((folder / "depth" / name).string(), fr.depth_mm)) {
        throw std::runtime_error((folder / "depth" / name).string() + ": cannot write");
      }
      j["depth"] = std::string("depth/") + name;
    }
    const Eigen::Vector3d t = fr.X_BM.translation();
    const Eigen::Vector4d q = QuaternionXyzw(fr.X_BM);
    j["X_BM"] = {{"translation", {t.x(), t.y(), t.z()}},
                 {"quaternion_xyzw", {q[0], q[1], q[2], q[3]}}};
    lines += j.dump() + "\n";
  }
  WriteTextFileAtomically(folder / "samples.jsonl", lines);
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Comment("Ground truth of a synthetic dataset written by `whirl calibrate synth`");
  internal::EmitPose(out, "X_BC", ds.X_BC);
  internal::EmitPose(out, "X_MT", ds.X_MT);
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const SyntheticFrame& fr : ds.frames) {
    out << YAML::BeginMap;
    internal::EmitPose(out, "X_BM_true", fr.X_BM_true);
    std::vector<double> corners;
    for (const auto& c : fr.corners_px) {
      corners.push_back(c.x());
      corners.push_back(c.y());
    }
    internal::EmitNumbers(out, "corners_px", corners);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  WriteTextFileAtomically(folder / "ground_truth.yaml", std::string(out.c_str()) + "\n");
}

Pose LoadGroundTruthX_BC(const std::filesystem::path& path) {
  return internal::RequirePose(internal::LoadYamlFile(path), "X_BC", path.string());
}

}  // namespace whirl::calibration
