#pragma once
// `whirl train`'s exp.yaml for the simulated kitchen's tasks (docs/learner.md, "whirl train";
// assets/config/experiment.yaml is an example): the task files, WHIRL's parameters, the seeds, and
// which robots execute the samples — the simulated one in this process, one robot over the link
// (`robot:`), or several (`robots:`, each serving some of the tasks). The experiment folder keeps
// a resolved copy, so that `--resume DIR` continues with exactly what the run started with.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace whirl::apps {

// `robot:` — the simulated one in this process, or a robot over the link (a real Stretch's bridge
// or `whirl sim serve`) for every task.
struct RobotChoice {
  std::string kind = "simulated";  // or "stretch"
  std::string connect;             // tcp://HOST:PORT
  std::filesystem::path keys;      // absolute; empty: no CURVE
};

// One entry of `robots:`: a robot over the link and the tasks (names) it serves.
struct ServingRobot {
  std::string connect;          // tcp://HOST:PORT
  std::filesystem::path keys;   // absolute; empty: no CURVE
  std::vector<std::string> tasks;
};

struct Experiment {
  RobotChoice robot;
  std::vector<ServingRobot> robots;  // non-empty: `robots:` (then robot.kind is "simulated", unused)
  double robot_wait_s = 600.0;       // how long a lost robot's tasks wait for one of their robots
  std::vector<std::filesystem::path> tasks;  // absolute
  std::filesystem::path whirl_config;        // absolute; empty: the built-in defaults
  std::uint64_t seed = 0;
  std::uint64_t demo_seed = 1;
  std::uint64_t calibration_seed = 0;
  int calibration_poses = 20;
  bool session_gap = true;  // the gap between the human's session and the robot's (sim/session_gap.h)
};

/// Reads exp.yaml. Throws std::invalid_argument naming the file and the field: an unknown key,
/// a missing file, `robot` with `robots`, a robot serving a task the experiment does not have, a
/// task no robot serves.
Experiment LoadExperimentYaml(const std::filesystem::path& path);

/// Writes it with every path resolved (what --resume reads).
void SaveExperimentYaml(const Experiment& e, const std::filesystem::path& path);

}  // namespace whirl::apps
