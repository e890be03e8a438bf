#include "whirl/calibration/dataset.h"

#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "test_tmp.h"
#include <opencv2/imgcodecs.hpp>

#include "whirl/calibration/camera_to_base.h"
#include "views.h"

namespace whirl::calibration {
namespace {

namespace fs = std::filesystem;

// Each test gets a fresh, valid 8-frame synthetic dataset and breaks one thing in it.
class BadDatasetTest : public ::testing::Test {
 protected:
  fs::path dir_;
  void SetUp() override {
    dir_ = whirl::testing::UniqueTempPath("whirl_bad_dataset");
    fs::remove_all(dir_);
    sim::CalibrationViewOptions o = whirl::testing::DrawnSetUp(0, 0);
    o.poses = 8;
    o.depth = false;
    sim::WriteCalibrationViews(whirl::testing::RenderViews(o), dir_, "dataset_test");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Read(const fs::path& p) {
    std::ifstream f(p);
    return {std::istreambuf_iterator<char>(f), {}};
  }
  void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  void ReplaceLine(int line, const std::string& text) {
    std::istringstream in(Read(dir_ / "samples.jsonl"));
    std::string out, l;
    for (int i = 1; std::getline(in, l); ++i) out += (i == line ? text : l) + "\n";
    Write(dir_ / "samples.jsonl", out);
  }
  // The message of the invalid_argument that loading and extracting throws, or "" when none.
  std::string Error() {
    try {
      const CalibrationDataset ds = LoadCalibrationDataset(dir_);
      TagDetector detector;
      std::vector<FrameReport> rejected;
      const auto obs = ExtractObservations(ds, detector, &rejected);
      SolveCameraToBase(ds.camera, ds.tag, obs, rejected, {});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(BadDatasetTest, ValidDatasetSolves) { EXPECT_EQ(Error(), ""); }

TEST_F(BadDatasetTest, NanInSamplesNamesTheLine) {
  ReplaceLine(3, R"({"image": "frames/002.png", "X_BM": {"translation": [NaN, 0, 1], )"
                 R"("quaternion_xyzw": [0, 0, 0, 1]}})");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:3"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, NullNumberNamesTheField) {
  ReplaceLine(2, R"({"image": "frames/001.png", "X_BM": {"translation": [0, null, 1], )"
                 R"("quaternion_xyzw": [0, 0, 0, 1]}})");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:2"), std::string::npos) << e;
  EXPECT_NE(e.find("translation"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, NonUnitQuaternionNamesLineAndField) {
  ReplaceLine(5, R"({"image": "frames/004.png", "X_BM": {"translation": [0, 0, 1], )"
                 R"("quaternion_xyzw": [0, 0, 0.5, 1]}})");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:5"), std::string::npos) << e;
  EXPECT_NE(e.find("X_BM"), std::string::npos) << e;
  EXPECT_NE(e.find("not a unit quaternion"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, InvalidJsonNamesTheLine) {
  ReplaceLine(4, R"({"image": "frames/003.png", "X_BM": )");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:4"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, NumberOutOfRangeNamesTheLine) {
  ReplaceLine(3, R"({"image": "frames/002.png", "X_BM": {"translation": [1e400, 0, 0], "quaternion_xyzw": [0, 0, 0, 1]}})");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:3: a number out of range"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, MissingImageFileNamesTheLine) {
  fs::remove(dir_ / "frames" / "006.png");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:7"), std::string::npos) << e;
  EXPECT_NE(e.find("006.png"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, UnreadableImageNamesFileAndLine) {
  Write(dir_ / "frames" / "002.png", "this is not a PNG");
  const std::string e = Error();
  EXPECT_NE(e.find("samples.jsonl:3"), std::string::npos) << e;
  EXPECT_NE(e.find("002.png"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot read"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, MissingCameraFieldIsNamed) {
  const std::string cam = Read(dir_ / "camera.yaml");
  Write(dir_ / "camera.yaml", std::regex_replace(cam, std::regex("image_height: 480\n"), ""));
  const std::string e = Error();
  EXPECT_NE(e.find("camera.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("image_height"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, TagIdOutsideTheFamilyIsNamed) {
  const std::string tag = Read(dir_ / "tag.yaml");
  Write(dir_ / "tag.yaml", std::regex_replace(tag, std::regex("ids: \\[0\\]"), "ids: [900]"));
  const std::string e = Error();
  EXPECT_NE(e.find("tag.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'ids'"), std::string::npos) << e;
  EXPECT_NE(e.find("900"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, UnknownTagIdsInTheFramesAreReported) {
  // The frames show tag 0 but tag.yaml says 7: every frame is turned away, saying which ids it saw.
  const std::string tag = Read(dir_ / "tag.yaml");
  Write(dir_ / "tag.yaml", std::regex_replace(tag, std::regex("ids: \\[0\\]"), "ids: [7]"));
  const std::string e = Error();
  EXPECT_NE(e.find("too few usable frames: 0 of 8"), std::string::npos) << e;
  EXPECT_NE(e.find("saw tag id(s) 0 but not id 7"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, FramesWithoutTheTagAreRejectedWithTheirReason) {
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(120, 120, 120));
  for (const char* name : {"001.png", "004.png"}) {
    ASSERT_TRUE(cv::imwrite((dir_ / "frames" / name).string(), blank));
  }
  const CalibrationDataset ds = LoadCalibrationDataset(dir_);
  TagDetector detector;
  std::vector<FrameReport> rejected;
  const auto obs = ExtractObservations(ds, detector, &rejected);
  ASSERT_EQ(rejected.size(), 2u);
  EXPECT_EQ(rejected[0].image, "001.png");
  EXPECT_EQ(rejected[0].reason, "no tag36h11 tag detected");
  const CalibrationResult r = SolveCameraToBase(ds.camera, ds.tag, obs, rejected, {});
  EXPECT_EQ(r.frames_used, 6);
  EXPECT_EQ(r.frames_rejected, 2);
}

TEST_F(BadDatasetTest, TooFewUsableFrames) {
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(120, 120, 120));
  for (int i = 0; i < 4; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%03d.png", i);
    ASSERT_TRUE(cv::imwrite((dir_ / "frames" / name).string(), blank));
  }
  const std::string e = Error();
  EXPECT_NE(e.find("too few usable frames: 4 of 8"), std::string::npos) << e;
  EXPECT_NE(e.find("000.png: no tag36h11 tag detected"), std::string::npos) << e;
}

TEST_F(BadDatasetTest, EmptySamplesFile) {
  Write(dir_ / "samples.jsonl", "\n");
  EXPECT_NE(Error().find("holds no samples"), std::string::npos);
}

}  // namespace
}  // namespace whirl::calibration
