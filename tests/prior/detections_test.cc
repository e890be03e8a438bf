#include "whirl/prior/detections.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "test_tmp.h"

namespace whirl::prior {
namespace {

namespace fs = std::filesystem;

// A valid two-hand line; tests replace one line of a small file with a broken one.
const char* kLine0 =
    R"({"frame": 0, "t": 0.0, "hands": [{"bbox": [100, 120, 160, 190], "score": 0.98, "state": 3, )"
    R"("side": "R", "offset": [0.01, 0.6, 0.8]}], "objects": [{"bbox": [150, 100, 260, 220], "score": 0.9}]})";
const char* kLine1 = R"({"frame": 1, "t": 0.033, "hands": [], "objects": []})";
const char* kLine2 =
    R"({"frame": 2, "t": 0.067, "hands": [{"bbox": [101, 121, 161, 191], "score": 0.97, "state": 4, )"
    R"("side": "L", "offset": [0.0, 0.0, 1.0], "wrist_axis_angle": [0.1, -0.2, 0.3]}]})";

class DetectionsFileTest : public ::testing::Test {
 protected:
  fs::path path_;
  void SetUp() override {
    // Parameterised tests are named "NamesLineAndField/3": one folder, not a folder per test.
    std::string name =
        fs::relative(whirl::testing::UniqueTempPath("whirl_detections"), fs::temp_directory_path())
            .string();
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = fs::temp_directory_path() / name / "detections.jsonl";
    fs::create_directories(path_.parent_path());
  }
  void TearDown() override { fs::remove_all(path_.parent_path()); }
  void Write(const std::vector<std::string>& lines) {
    std::ofstream f(path_);
    for (const auto& l : lines) f << l << "\n";
  }
  // The message of the invalid_argument LoadDetectionsJsonl throws, or "" when none.
  std::string Error(const std::vector<std::string>& lines) {
    Write(lines);
    try {
      LoadDetectionsJsonl(path_);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  std::string Where(int line) const { return path_.string() + ":" + std::to_string(line); }
};

TEST_F(DetectionsFileTest, ReadsEveryField) {
  Write({kLine0, "", kLine1, kLine2});
  const Detections d = LoadDetectionsJsonl(path_);
  ASSERT_EQ(d.frames.size(), 3u);
  EXPECT_EQ(d.source, path_);
  const DetectionFrame& f0 = d.frames[0];
  EXPECT_EQ(f0.frame, 0);
  EXPECT_EQ(f0.line, 1);
  ASSERT_EQ(f0.hands.size(), 1u);
  const HandDetection& h = f0.hands[0];
  EXPECT_EQ(h.bbox_px, (std::array<double, 4>{100, 120, 160, 190}));
  EXPECT_DOUBLE_EQ(h.score, 0.98);
  EXPECT_EQ(h.state, ContactState::kPortableObject);
  EXPECT_TRUE(IsObjectContact(h.state));
  EXPECT_EQ(h.side, HandSide::kRight);
  EXPECT_EQ(h.offset, (std::array<double, 3>{0.01, 0.6, 0.8}));
  EXPECT_FALSE(h.wrist_axis_angle_C);
  EXPECT_EQ(h.CentrePx(), Eigen::Vector2d(130, 155));
  ASSERT_EQ(f0.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(f0.objects[0].score, 0.9);
  // A frame without hands is a missed detection, and valid.
  EXPECT_TRUE(d.frames[1].hands.empty());
  EXPECT_EQ(d.frames[1].line, 3);  // the blank line 2 is skipped but counted
  // "objects" may be absent; the wrist orientation is read when given.
  const DetectionFrame& f2 = d.frames[2];
  EXPECT_TRUE(f2.objects.empty());
  ASSERT_TRUE(f2.hands[0].wrist_axis_angle_C);
  EXPECT_EQ(*f2.hands[0].wrist_axis_angle_C, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(f2.hands[0].side, HandSide::kLeft);
  EXPECT_EQ(f2.hands[0].state, ContactState::kStationaryObject);
}

TEST_F(DetectionsFileTest, SaveLoadRoundTrip) {
  Write({kLine0, kLine1, kLine2});
  const Detections d = LoadDetectionsJsonl(path_);
  const fs::path copy = path_.parent_path() / "copy.jsonl";
  SaveDetectionsJsonl(d, copy);
  const Detections e = LoadDetectionsJsonl(copy);
  ASSERT_EQ(e.frames.size(), d.frames.size());
  for (size_t i = 0; i < d.frames.size(); ++i) {
    EXPECT_EQ(e.frames[i].frame, d.frames[i].frame);
    EXPECT_EQ(e.frames[i].t_s, d.frames[i].t_s);
    ASSERT_EQ(e.frames[i].hands.size(), d.frames[i].hands.size());
    for (size_t k = 0; k < d.frames[i].hands.size(); ++k) {
      const HandDetection& a = d.frames[i].hands[k];
      const HandDetection& b = e.frames[i].hands[k];
      // nlohmann::json writes doubles in their shortest round-trip form: equality is exact.
      EXPECT_EQ(a.bbox_px, b.bbox_px);
      EXPECT_EQ(a.score, b.score);
      EXPECT_EQ(a.state, b.state);
      EXPECT_EQ(a.side, b.side);
      EXPECT_EQ(a.offset, b.offset);
      EXPECT_EQ(a.wrist_axis_angle_C, b.wrist_axis_angle_C);
    }
    EXPECT_EQ(e.frames[i].objects.size(), d.frames[i].objects.size());
  }
}

TEST_F(DetectionsFileTest, NumpyStyleFloatsAndNullWristAreAccepted) {
  const Detections d = [&] {
    Write({R"({"frame": 0.0, "t": 0, "hands": [{"bbox": [1, 2, 3, 4], "score": 1, "state": 4.0, )"
           R"("side": "L", "offset": [0, 0, 0], "wrist_axis_angle": null}], "objects": null})"});
    return LoadDetectionsJsonl(path_);
  }();
  EXPECT_EQ(d.frames[0].hands[0].state, ContactState::kStationaryObject);
  EXPECT_FALSE(d.frames[0].hands[0].wrist_axis_angle_C);
}

TEST_F(DetectionsFileTest, EmptyFileIsRefused) {
  const std::string e = Error({});
  EXPECT_NE(e.find(path_.string()), std::string::npos) << e;
  EXPECT_NE(e.find("holds no frames"), std::string::npos) << e;
  EXPECT_NE(Error({"", "  "}).find("holds no frames"), std::string::npos);
}

TEST_F(DetectionsFileTest, MissingFileIsNamed) {
  try {
    LoadDetectionsJsonl(path_.parent_path() / "nope.jsonl");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nope.jsonl"), std::string::npos) << e.what();
  }
}

TEST_F(DetectionsFileTest, InvalidJsonNamesTheLine) {
  const std::string e = Error({kLine0, kLine1, R"({"frame": 2, "t": 0.067, "hands": [)"});
  EXPECT_NE(e.find(Where(3)), std::string::npos) << e;
  EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
}

TEST_F(DetectionsFileTest, NumberOutOfRangeNamesTheLine) {
  const std::string e = Error({kLine0, R"({"frame": 1, "t": 1e400, "hands": []})"});
  EXPECT_NE(e.find(Where(2) + ": a number out of range"), std::string::npos) << e;
}

TEST_F(DetectionsFileTest, NanNamesTheLine) {
  const std::string e = Error({kLine0, R"({"frame": 1, "t": NaN, "hands": []})"});
  EXPECT_NE(e.find(Where(2)), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
}

TEST_F(DetectionsFileTest, FrameIndicesMustIncrease) {
  const std::string e = Error({kLine0, kLine2, kLine1});
  EXPECT_NE(e.find(Where(3)), std::string::npos) << e;
  EXPECT_NE(e.find("out of order"), std::string::npos) << e;
  EXPECT_NE(e.find("'frame' = 1"), std::string::npos) << e;
  // A repeated index is out of order too.
  EXPECT_NE(Error({kLine0, kLine0}).find("out of order"), std::string::npos);
}

TEST_F(DetectionsFileTest, TimeMustNotDecrease) {
  const std::string e = Error({kLine0, R"({"frame": 1, "t": -0.5, "hands": []})"});
  EXPECT_NE(e.find(Where(2)), std::string::npos) << e;
  EXPECT_NE(e.find("out of order"), std::string::npos) << e;
  EXPECT_NE(e.find("'t'"), std::string::npos) << e;
  // Equal times are allowed (a detector that stamps with a coarse clock).
  EXPECT_EQ(Error({kLine0, R"({"frame": 1, "t": 0.0, "hands": []})"}), "");
}

// Each broken field: the message names the line and the field.
struct BadField {
  const char* line;
  const char* field;
};

class BadFieldTest : public DetectionsFileTest, public ::testing::WithParamInterface<BadField> {};

TEST_P(BadFieldTest, NamesLineAndField) {
  const std::string e = Error({kLine0, GetParam().line});
  EXPECT_NE(e.find(Where(2)), std::string::npos) << e;
  EXPECT_NE(e.find(GetParam().field), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(
    Detections, BadFieldTest,
    ::testing::Values(
        BadField{R"({"t": 0.1, "hands": []})", "'frame'"},
        BadField{R"({"frame": 1, "hands": []})", "'t'"},
        BadField{R"({"frame": 1, "t": 0.1})", "'hands'"},
        BadField{R"({"frame": 1, "t": 0.1, "hands": {}})", "'hands'"},
        BadField{R"({"frame": 1.5, "t": 0.1, "hands": []})", "'frame'"},
        BadField{R"({"frame": -1, "t": 0.1, "hands": []})", "negative"},
        BadField{R"({"frame": 1, "t": "0.1", "hands": []})", "'t'"},
        BadField{R"([1, 2, 3])", "not a JSON object"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"score": 0.9, "state": 3, "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].bbox'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3], "score": 0.9, "state": 3, "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].bbox'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [5, 2, 3, 4], "score": 0.9, "state": 3, "side": "R", "offset": [0, 0, 0]}]})",
            "x1 <= x2"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, null, 3, 4], "score": 0.9, "state": 3, "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].bbox[1]'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 1.9, "state": 3, "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].score'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].state'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "state": "3", "side": "R", "offset": [0, 0, 0]}]})",
            "'hands[0].state'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "state": 7, "side": "R", "offset": [0, 0, 0]}]})",
            "not a 100DOH contact state"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "state": 3, "side": "right", "offset": [0, 0, 0]}]})",
            "'hands[0].side'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "state": 3, "side": "R"}]})",
            "'hands[0].offset'"},
        BadField{
            R"({"frame": 1, "t": 0.1, "hands": [{"bbox": [1, 2, 3, 4], "score": 0.9, "state": 3, "side": "R", "offset": [0, 0, 0], "wrist_axis_angle": [1, 2]}]})",
            "'hands[0].wrist_axis_angle'"},
        BadField{R"({"frame": 1, "t": 0.1, "hands": [], "objects": [{"bbox": [1, 2, 3, 4]}]})",
                 "'objects[0].score'"},
        BadField{R"({"frame": 1, "t": 0.1, "hands": [], "objects": 3})", "'objects'"}));

}  // namespace
}  // namespace whirl::prior
