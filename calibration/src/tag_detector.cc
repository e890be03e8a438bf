#include "whirl/calibration/tag_detector.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

namespace whirl::calibration {
namespace {

// apriltag reports corners with the centre of the top-left pixel at (0.5, 0.5); OpenCV and this
// project put it at (0, 0). Measured on rendered tags in tag_detector_test (RenderedCornerError).
constexpr double kApriltagToOpenCvPx = -0.5;

}  // namespace

TagFamily ParseTagFamily(const std::string& name) {
  if (name == "tag36h11") return TagFamily::kTag36h11;
  if (name == "tagStandard41h12") return TagFamily::kTagStandard41h12;
  throw std::invalid_argument("unknown tag family '" + name +
                              "' (whirl reads tag36h11 and tagStandard41h12)");
}

std::string TagFamilyName(TagFamily family) {
  return family == TagFamily::kTag36h11 ? "tag36h11" : "tagStandard41h12";
}

int TagFamilyCodeCount(TagFamily family) {
  return family == TagFamily::kTag36h11 ? 587 : 2115;
}

bool TagDetectorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(decimate >= 1.0)) return fail("decimate must be >= 1");
  if (!(blur_sigma_px >= 0.0)) return fail("blur_sigma_px must be >= 0");
  if (!(decode_sharpening >= 0.0)) return fail("decode_sharpening must be >= 0");
  if (threads < 1) return fail("threads must be >= 1");
  if (max_hamming < 0 || max_hamming > 3) return fail("max_hamming must be in 0..3");
  if (!(min_decision_margin >= 0.0)) return fail("min_decision_margin must be >= 0");
  return true;
}

std::array<Eigen::Vector3d, 4> TagCornersInT(double size_m) {
  const double h = size_m / 2;
  // apriltag's corner order: counter-clockwise in the image starting at the bottom-left corner of
  // the printed tag (x right, y down, z into the tag).
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

struct TagDetector::Impl {
  // Not in the anonymous namespace: Impl has external linkage.
  struct FamilyDeleter {
    TagFamily family;
    void operator()(apriltag_family_t* f) const {
      if (f == nullptr) return;
      if (family == TagFamily::kTag36h11) {
        tag36h11_destroy(f);
      } else {
        tagStandard41h12_destroy(f);
      }
    }
  };
  std::unique_ptr<apriltag_family_t, FamilyDeleter> family;
  std::unique_ptr<apriltag_detector_t, decltype(&apriltag_detector_destroy)> detector{
      nullptr, &apriltag_detector_destroy};
};

TagDetector::TagDetector(const TagDetectorOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("tag detector options: " + why);
  apriltag_family_t* f = options.family == TagFamily::kTag36h11 ? tag36h11_create()
                                                                 : tagStandard41h12_create();
  impl_->family = std::unique_ptr<apriltag_family_t, Impl::FamilyDeleter>(f, {options.family});
  impl_->detector.reset(apriltag_detector_create());
  if (!impl_->family || !impl_->detector) throw std::runtime_error("apriltag: allocation failed");
  apriltag_detector_t* td = impl_->detector.get();
  apriltag_detector_add_family_bits(td, impl_->family.get(), options.max_hamming);
  td->quad_decimate = static_cast<float>(options.decimate);
  td->quad_sigma = static_cast<float>(options.blur_sigma_px);
  td->refine_edges = options.refine_edges;
  td->decode_sharpening = options.decode_sharpening;
  td->nthreads = options.threads;
}

TagDetector::~TagDetector() = default;

std::vector<TagDetection> TagDetector::Detect(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("tag detection: empty image");
  cv::Mat gray;
  if (image.type() == CV_8UC1) {
    gray = image.isContinuous() ? image : image.clone();
  } else if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    throw std::invalid_argument("tag detection: image must be 8-bit grey or BGR");
  }
  image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]), gray.data};
  std::vector<TagDetection> out = DetectAt(&im, options_.decimate);
  if (out.empty() && options_.retry_full_resolution && options_.decimate > 1.0) out = DetectAt(&im, 1.0);
  return out;
}

std::vector<TagDetection> TagDetector::DetectAt(const image_u8_t* im, double decimate) {
  apriltag_detector_t* td = impl_->detector.get();
  td->quad_decimate = static_cast<float>(decimate);
  std::unique_ptr<zarray_t, decltype(&apriltag_detections_destroy)> found(
      apriltag_detector_detect(td, const_cast<image_u8_t*>(im)), &apriltag_detections_destroy);
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found.get()); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found.get(), i, &det);
    if (det->decision_margin < options_.min_decision_margin) continue;
    TagDetection d;
    d.id = det->id;
    d.hamming = det->hamming;
    d.decision_margin = det->decision_margin;
    for (int k = 0; k < 4; ++k) {
      d.corners_px[k] = Eigen::Vector2d(det->p[k][0] + kApriltagToOpenCvPx,
                                        det->p[k][1] + kApriltagToOpenCvPx);
    }
    out.push_back(d);
  }
  return out;
}

namespace {

double RmsReprojectionPx(const CameraModel& camera, const TagDetection& det, double size_m,
                         const Pose& X_CT) {
  const auto corners_T = TagCornersInT(size_m);
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const auto uv = camera.Project(X_CT * corners_T[k]);
    if (!uv) return std::numeric_limits<double>::infinity();
    sum += (*uv - det.corners_px[k]).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

Pose PoseFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d R_CT;
  Eigen::Vector3d p_CT;
  cv::cv2eigen(R, R_CT);
  cv::cv2eigen(tvec, p_CT);
  Pose X = Pose::Identity();
  X.linear() = R_CT;
  X.translation() = p_CT;
  return X;
}

}  // namespace

TagPoseEstimate EstimateTagPose(const CameraModel& camera, const TagDetection& det,
                                double size_m) {
  const auto corners_T = TagCornersInT(size_m);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalized;
  for (int k = 0; k < 4; ++k) {
    const auto xy = camera.PixelToNormalized(det.corners_px[k]);
    if (!xy) throw std::runtime_error("tag corner cannot be undistorted (outside the lens model)");
    object.emplace_back(corners_T[k].x(), corners_T[k].y(), corners_T[k].z());
    normalized.emplace_back(xy->x(), xy->y());
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::solvePnPGeneric(object, normalized, K, cv::noArray(), rvecs, tvecs, false,
                      cv::SOLVEPNP_IPPE);
  if (rvecs.empty()) throw std::runtime_error("tag pose: IPPE found no solution");
  std::vector<std::pair<double, Pose>> candidates;
  for (size_t i = 0; i < rvecs.size(); ++i) {
    cv::solvePnPRefineLM(object, normalized, K, cv::noArray(), rvecs[i], tvecs[i]);
    const Pose X = PoseFromRvecTvec(rvecs[i], tvecs[i]);
    candidates.emplace_back(RmsReprojectionPx(camera, det, size_m, X), X);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  TagPoseEstimate est;
  est.rms_px = candidates[0].first;
  est.X_CT = candidates[0].second;
  est.X_CT_alternative = candidates.back().second;
  est.rms_alternative_px = candidates.size() > 1 ? candidates[1].first : est.rms_px;
  // Corner noise of 0.5 px can make the mirror solution fit better than the true one by up to
  // about 0.5 px RMS on a small tag (seen in bench_hand_eye); a 1 px margin flags those frames.
  constexpr double kAmbiguityPx = 1.0;
  est.ambiguous = candidates.size() > 1 && est.rms_alternative_px < est.rms_px + kAmbiguityPx;
  return est;
}

}  // namespace whirl::calibration
