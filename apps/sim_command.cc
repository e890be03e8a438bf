// `whirl sim ...`: the simulated kitchen. `sim calibration` renders tag views of the Stretch's
// gripper through a task's camera, as a calibration dataset with its ground truth.

#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "whirl/twin/sim_calibration.h"
#include "whirl/twin/task.h"

namespace whirl::apps {

void AddSimCommands(CLI::App& app, int* exit_code) {
  CLI::App* sim = app.add_subcommand("sim", "The simulated kitchen: datasets and episodes without a robot");
  sim->require_subcommand(1);
  {
    CLI::App* cmd = sim->add_subcommand(
        "calibration", "Render tag views of the Stretch's gripper as a calibration dataset (with ground truth)");
    auto task = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto options = std::make_shared<twin::SimCalibrationOptions>();
    auto no_depth = std::make_shared<bool>(false);
    cmd->add_option("--task", *task, "Task YAML (assets/tasks/*.yaml): kitchen, camera, robot placement")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out", *out, "Dataset folder to write")->required();
    cmd->add_option("--seed", options->seed, "Seed of the poses and the sensor noise")->capture_default_str();
    cmd->add_option("--poses", options->poses, "Number of robot poses")->capture_default_str();
    cmd->add_option("--tag-size", options->tag_size_m, "Edge of the black square (m)")->capture_default_str();
    cmd->add_flag("--no-depth", *no_depth, "Write no depth frames");
    cmd->callback([=] {
      const twin::Task t = twin::LoadTaskYaml(*task);
      const twin::RobotModel robot = twin::RobotModel::LoadUrdf(t.robot_urdf);
      twin::SimCalibrationOptions o = *options;
      o.depth = !*no_depth;
      std::fprintf(stderr, "rendering %d tag views in %s...\n", o.poses, t.name.c_str());
      const twin::SimCalibrationTruth truth = twin::WriteSimCalibrationDataset(t, robot, o, *out);
      const Eigen::Vector3d p = truth.X_BC.translation();
      std::printf("wrote %d frames (%d poses drawn) to %s; true X_BC translation [%.4f, %.4f, %.4f] m "
                  "(ground_truth.yaml)\n",
                  truth.frames, truth.attempts, out->c_str(), p.x(), p.y(), p.z());
      *exit_code = 0;
    });
  }
}

}  // namespace whirl::apps
