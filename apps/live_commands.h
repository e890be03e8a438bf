#pragma once
// The live sessions' command-line pieces (docs/live-training.md): connecting to a robot over the
// link, and the `--connect` forms of `calibrate capture`, `calibrate check`, `scene` and `record`.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "whirl/link/client.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"

namespace whirl::apps {

/// --connect tcp://HOST:PORT and --keys DIR on a command.
struct LinkArgs {
  std::string connect;
  std::string keys;
};
void AddLinkArgs(CLI::App* cmd, LinkArgs& args, bool required);

/// Connects (LinkLost when the robot cannot be reached in 10 s; std::invalid_argument when its
/// joints are not the model's), with the link's lines on stdout.
/// Its link's lines are printed after `log_prefix`.
std::unique_ptr<link::LinkRobot> ConnectLive(const LinkArgs& args, const twin::RobotModel& model,
                                             const std::string& log_prefix = "link: ");

/// `whirl calibrate capture --connect ... --out DIR`.
void AddCalibrateCapture(CLI::App& cal, int* exit_code);
/// `whirl calibrate check --connect ...`: exit 0 when the calibration holds, 1 otherwise.
int RunCalibrateCheckLive(const LinkArgs& link, const std::string& calibration, const std::string& tag_yaml,
                          int poses, double max_mm, double max_deg);
/// `whirl scene --connect ... --calibration FILE --out scene.pcd`.
void RunSceneLive(const LinkArgs& link, const std::string& calibration, const twin::SceneOptions& options,
                  const std::string& out, const std::string& colour_out);
/// `whirl record --connect ... --out DIR`.
void AddRecordCommand(CLI::App& app, int* exit_code);

}  // namespace whirl::apps
