#pragma once
// A Robot for tests of the loop: it records every trajectory it is given and films nothing real.

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "whirl/twin/robot.h"

namespace whirl::testing {

/// For tests: records every trajectory it is given and returns `frames` uniform grey frames of
/// `size`, their grey level from the episode seed (so costs differ, reproducibly).
class RecordingRobot : public twin::Robot {
 public:
  explicit RecordingRobot(cv::Size size = {32, 24}, int frames = 3)
      : size_(size), frames_(frames) {}
  std::string name() const override { return "recording"; }
  twin::RobotVideo Execute(const twin::ScreenedTrajectory& screened,
                          std::uint64_t episode_seed) override {
    received_.push_back(screened.trajectory());
    twin::RobotVideo video;
    const int grey = static_cast<int>(episode_seed % 200) + 20;
    for (int i = 0; i < frames_; ++i) {
      video.colour.emplace_back(size_, CV_8UC3, cv::Scalar(grey, grey, grey + i));
      video.q_robot.push_back(screened.trajectory().steps.back().q);
      video.t_s.push_back(i);
    }
    return video;
  }
  /// Where the robot says it is before each episode (nullopt: it does not say).
  std::optional<Eigen::VectorXd> ReportedPositions() override { return reported; }
  const std::vector<twin::Trajectory>& received() const { return received_; }
  std::optional<Eigen::VectorXd> reported;

 private:
  cv::Size size_;
  int frames_;
  std::vector<twin::Trajectory> received_;
};

}  // namespace whirl::testing
