#include "whirl/learner/video_encoder.h"

#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace whirl::learner {
namespace {

// A seeded random colour image with a few rectangles (structure for the gradient channel).
cv::Mat RandomScene(int width, int height, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> c(0, 255);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(c(rng), c(rng), c(rng)));
  for (int i = 0; i < 5; ++i) {
    std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1);
    cv::rectangle(img, cv::Point(x(rng), y(rng)), cv::Point(x(rng), y(rng)),
                  cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED);
  }
  return img;
}

TEST(BuiltinEncoderTest, DimensionsFollowTheOptions) {
  BuiltinEncoderOptions o;
  o.grid_width = 8;
  o.grid_height = 6;
  o.video_frames = 3;
  const auto encoder = MakeBuiltinEncoder(o);
  EXPECT_EQ(encoder->name(), "builtin");
  EXPECT_EQ(encoder->frame_dim(), 4 * 8 * 6);
  EXPECT_EQ(encoder->video_dim(), 3 * 4 * 8 * 6);
  const cv::Mat f = RandomScene(160, 120, 1);
  EXPECT_EQ(encoder->EncodeFrame(f).size(), encoder->frame_dim());
  EXPECT_EQ(encoder->EncodeVideo({f, f, f, f, f}).size(), encoder->video_dim());
  // The defaults: 16 x 12 cells, 4 frames.
  const auto standard = MakeBuiltinEncoder();
  EXPECT_EQ(standard->frame_dim(), 4 * 16 * 12);
  EXPECT_EQ(standard->video_dim(), 4 * 4 * 16 * 12);
}

TEST(BuiltinEncoderTest, ColourAndGradientGroupsHaveUnitNorm) {
  const auto encoder = MakeBuiltinEncoder();
  const int cells = 16 * 12;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const Eigen::VectorXf phi = encoder->EncodeFrame(RandomScene(200, 150, seed));
    // float arithmetic over <= 576 terms: 1e-5.
    EXPECT_NEAR(phi.head(3 * cells).norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(phi.tail(cells).norm(), 1.0f, 1e-5f);
  }
  // A flat grey frame has no gradient: that group stays zero rather than dividing by zero.
  const Eigen::VectorXf flat = encoder->EncodeFrame(cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(128)));
  EXPECT_TRUE(flat.allFinite());
  EXPECT_NEAR(flat.head(3 * cells).norm(), 1.0f, 1e-5f);
  EXPECT_LT(flat.tail(cells).norm(), 1e-6f);
  // Black: both groups zero, nothing NaN.
  EXPECT_TRUE(encoder->EncodeFrame(cv::Mat::zeros(120, 160, CV_8UC3)).allFinite());
}

TEST(BuiltinEncoderTest, ColourIsLabOfTheCellMean) {
  // A frame of one colour: every cell's (L, a, b) is that colour's Lab, up to the group's scale.
  BuiltinEncoderOptions o;
  o.grid_width = 4;
  o.grid_height = 3;
  const auto encoder = MakeBuiltinEncoder(o);
  const cv::Vec3b bgr(40, 160, 220);
  const Eigen::VectorXf phi = encoder->EncodeFrame(cv::Mat(90, 120, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])));
  cv::Mat one(1, 1, CV_32FC3, cv::Scalar(bgr[0] / 255.0, bgr[1] / 255.0, bgr[2] / 255.0)), lab;
  cv::cvtColor(one, lab, cv::COLOR_BGR2Lab);
  const cv::Vec3f expected = lab.at<cv::Vec3f>(0, 0);
  const float scale = phi(0) / expected[0];
  for (int cell = 0; cell < 12; ++cell) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(phi(3 * cell + k), scale * expected[k], 1e-5f);
  }
}

TEST(BuiltinEncoderTest, VideoIsEvenlySpacedFramesConcatenated) {
  BuiltinEncoderOptions o;
  o.video_frames = 4;
  const auto encoder = MakeBuiltinEncoder(o);
  std::vector<cv::Mat> video;
  for (int i = 0; i < 10; ++i) video.push_back(RandomScene(160, 120, 100 + i));
  const Eigen::VectorXf phi = encoder->EncodeVideo(video);
  const int d = encoder->frame_dim();
  // Times 0, 3, 6, 9 of frames 0..9 (k * 9 / 3).
  const int expected_index[4] = {0, 3, 6, 9};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(phi.segment(k * d, d), encoder->EncodeFrame(video[expected_index[k]])) << k;
  }
  // Fewer frames than samples: frames repeat (nearest), 2 frames -> 0, 0, 1, 1 (0, 1/3, 2/3, 1).
  const Eigen::VectorXf two = encoder->EncodeVideo({video[0], video[1]});
  EXPECT_EQ(two.segment(0, d), two.segment(d, d));
  EXPECT_EQ(two.segment(2 * d, d), two.segment(3 * d, d));
  EXPECT_NE(two.segment(0, d), two.segment(3 * d, d));
  // One sample: the last frame (the end state).
  o.video_frames = 1;
  EXPECT_EQ(MakeBuiltinEncoder(o)->EncodeVideo(video), encoder->EncodeFrame(video.back()));
}

TEST(BuiltinEncoderTest, IsDeterministicAndSizeInvariant) {
  const auto encoder = MakeBuiltinEncoder();
  const cv::Mat f = RandomScene(640, 480, 7);
  EXPECT_EQ(encoder->EncodeFrame(f), encoder->EncodeFrame(f.clone()));
  EXPECT_EQ(MakeBuiltinEncoder()->EncodeFrame(f), encoder->EncodeFrame(f));
  // The same scene at a quarter of the size: area averaging makes the cells nearly the same
  // (the rectangles' edges fall on 4-px boundaries only approximately: 0.05 of a unit vector).
  cv::Mat small;
  cv::resize(f, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  EXPECT_LT((encoder->EncodeFrame(small) - encoder->EncodeFrame(f)).norm(), 0.05f);
}

TEST(BuiltinEncoderTest, RejectsInvalidInputs) {
  const auto encoder = MakeBuiltinEncoder();
  const cv::Mat f = RandomScene(160, 120, 3);
  EXPECT_THROW(encoder->EncodeVideo({}), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeVideo({f, cv::Mat(120, 160, CV_8UC1, cv::Scalar(0))}), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeVideo({f, cv::Mat(120, 160, CV_32FC3, cv::Scalar(0))}), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeVideo({f, RandomScene(161, 120, 3)}), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeVideo({cv::Mat()}), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeFrame(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(encoder->EncodeFrame(cv::Mat(120, 160, CV_8UC4, cv::Scalar(0))), std::invalid_argument);
}

TEST(BuiltinEncoderTest, OptionsValidateThemselves) {
  std::string why;
  EXPECT_TRUE(BuiltinEncoderOptions{}.IsValid(&why));
  BuiltinEncoderOptions o;
  o.grid_width = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("grid_width"), std::string::npos) << why;
  EXPECT_THROW(MakeBuiltinEncoder(o), std::invalid_argument);
  o = {};
  o.grid_height = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("grid_height"), std::string::npos) << why;
  o = {};
  o.video_frames = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("video_frames"), std::string::npos) << why;
  EXPECT_FALSE(o.IsValid(nullptr));
}

}  // namespace
}  // namespace whirl::learner
