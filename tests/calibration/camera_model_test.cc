#include "whirl/calibration/camera_model.h"

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "test_tmp.h"
#include <opencv2/calib3d.hpp>

#include "fixtures.h"

namespace whirl::calibration {
namespace {


TEST(CameraModelTest, ProjectMatchesOpenCv) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 100; ++i) points.emplace_back(0.8 * U(rng), 0.6 * U(rng), 1.5 + U(rng));
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << c.distortion[0], c.distortion[1], c.distortion[2],
                     c.distortion[3], c.distortion[4]);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto uv = c.Project({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(uv);
    // Same formula in double precision: agreement to 1e-9 px.
    EXPECT_NEAR(uv->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(uv->y(), expected[i].y, 1e-9);
  }
}

TEST(CameraModelTest, ProjectDeprojectRoundTrip) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d uv(U(rng) * 639, U(rng) * 479);
    const double z = 0.3 + 4 * U(rng);
    const auto p = c.Deproject(uv, z);
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->z(), z, 1e-12);
    const auto back = c.Project(*p);
    ASSERT_TRUE(back);
    // Newton undistortion converges to 1e-13 in normalized units; 1e-8 px leaves margin.
    EXPECT_NEAR((*back - uv).norm(), 0.0, 1e-8);
  }
}

TEST(CameraModelTest, UndistortInvertsDistort) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  for (double x = -0.55; x <= 0.55; x += 0.05) {
    for (double y = -0.42; y <= 0.42; y += 0.05) {
      const auto xy = c.Undistort(c.Distort({x, y}));
      ASSERT_TRUE(xy);
      EXPECT_NEAR((*xy - Eigen::Vector2d(x, y)).norm(), 0.0, 1e-12);
    }
  }
}

TEST(CameraModelTest, UndistortPixelMatchesOpenCv) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << c.distortion[0], c.distortion[1], c.distortion[2],
                     c.distortion[3], c.distortion[4]);
  std::vector<cv::Point2d> in = {{10, 10}, {320, 240}, {630, 470}, {100, 400}};
  std::vector<cv::Point2d> out;
  cv::undistortPoints(in, out, K, D, cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (size_t i = 0; i < in.size(); ++i) {
    const auto u = c.UndistortPixel({in[i].x, in[i].y});
    ASSERT_TRUE(u);
    // OpenCV iterates a fixed-point scheme; 1e-6 px is its attainable accuracy here.
    EXPECT_NEAR(u->x(), out[i].x, 1e-6);
    EXPECT_NEAR(u->y(), out[i].y, 1e-6);
  }
}

class CameraYamlTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = whirl::testing::UniqueTempPath("whirl_camera_yaml_test");
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& text) {
    const auto p = dir_ / "camera.yaml";
    std::ofstream(p) << text;
    return p;
  }
  static std::string ErrorOf(const std::filesystem::path& p) {
    try {
      LoadCameraYaml(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(CameraYamlTest, RoundTrip) {
  const CameraModel c = whirl::testing::D415LikeCamera();
  SaveCameraYaml(c, dir_ / "camera.yaml");
  const CameraModel d = LoadCameraYaml(dir_ / "camera.yaml");
  EXPECT_EQ(d.width_px, 640);
  EXPECT_DOUBLE_EQ(d.fx_px, c.fx_px);
  EXPECT_DOUBLE_EQ(d.cy_px, c.cy_px);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(d.distortion[i], c.distortion[i]);
}

TEST_F(CameraYamlTest, MissingFieldIsNamed) {
  const auto p = Write(
      "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [615, 0, 320, "
      "0, 615, 240, 0, 0, 1]}\ndistortion_model: plumb_bob\n");
  const std::string e = ErrorOf(p);
  EXPECT_NE(e.find("camera.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("distortion_coefficients"), std::string::npos) << e;
}

TEST_F(CameraYamlTest, WrongCountAndModelAreNamed) {
  EXPECT_NE(ErrorOf(Write("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [615, 0, "
                          "320, 0, 615, 240, 0, 0]}\ndistortion_model: plumb_bob\n"
                          "distortion_coefficients: {data: [0, 0, 0, 0, 0]}\n"))
                .find("camera_matrix.data"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [615, 0, "
                          "320, 0, 615, 240, 0, 0, 1]}\ndistortion_model: equidistant\n"
                          "distortion_coefficients: {data: [0, 0, 0, 0]}\n"))
                .find("distortion_model"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir_ / "nope.yaml").find("file not found"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 2, cols: 3, data: [615, 0, "
                          "320, 0, 615, 240, 0, 0, 1]}\ndistortion_model: plumb_bob\n"
                          "distortion_coefficients: {data: [0, 0, 0, 0, 0]}\n"))
                .find("field 'camera_matrix.rows' must be 3"),
            std::string::npos);
}

}  // namespace
}  // namespace whirl::calibration
