#include "train_robots.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "live_commands.h"

namespace whirl::apps {
namespace {

void Print(const std::string& line) {
  std::printf("  %s\n", line.c_str());
  std::fflush(stdout);
}

// A simulated robot on the other end stands in one task's kitchen (its hello names the task):
// it may serve that task only.
void CheckKitchen(link::LinkRobot& robot, const std::string& connect, const std::vector<std::string>& tasks) {
  const nlohmann::json& hello = robot.client().hello();
  if (!hello.contains("sim") || !hello["sim"].is_object() || !hello["sim"].contains("task")) return;
  const std::string served = hello["sim"]["task"].get<std::string>();
  for (const std::string& t : tasks) {
    if (t != served) {
      throw std::invalid_argument("the simulated robot at " + connect + " stands in the kitchen of task '" + served +
                                  "', not of task '" + t + "' (one `whirl sim serve --task` per kitchen)");
    }
  }
}

}  // namespace

TrainRobots::TrainRobots(const Experiment& e, const sim::SimSetup& setup) {
  if (!e.robots.empty()) {
    std::vector<learner::PooledRobot> pooled;
    for (const ServingRobot& s : e.robots) {
      robots_.push_back(ConnectLive({s.connect, s.keys.string()}, setup.robot(), "link " + s.connect + ": "));
      CheckKitchen(*robots_.back(), s.connect, s.tasks);
      tasks_.push_back(s.tasks);
      pooled.push_back({s.connect, robots_.back().get(), robots_.back().get(), s.tasks});
    }
    learner::RobotPoolOptions o;
    o.wait_s = e.robot_wait_s;
    o.log = [](const std::string& line) { Print("robots: " + line); };
    pool_ = std::make_unique<learner::RobotPool>(std::move(pooled), o);
  } else if (e.robot.kind == "stretch") {
    std::vector<std::string> all;
    for (const auto& t : setup.tasks()) all.push_back(t->name);
    robots_.push_back(ConnectLive({e.robot.connect, e.robot.keys.string()}, setup.robot()));
    CheckKitchen(*robots_.back(), e.robot.connect, all);
    tasks_.push_back(all);
  }
}

TrainRobots::~TrainRobots() = default;

sim::RobotBinding TrainRobots::Binding() const {
  if (robots_.empty()) return {};
  return [this](const sim::Task& task, learner::WhirlTask* t) {
    bool bound = false;
    for (std::size_t r = 0; r < robots_.size(); ++r) {
      if (std::find(tasks_[r].begin(), tasks_[r].end(), task.name) == tasks_[r].end()) continue;
      link::LinkRobot* robot = robots_[r].get();
      const calibration::CameraModel& c = robot->camera();
      if (c.width_px != t->camera.width_px || c.height_px != t->camera.height_px) {
        throw std::invalid_argument("task '" + task.name + "': the robot at " + robot->client().options().connect +
                                    " gives " + std::to_string(c.width_px) + "x" + std::to_string(c.height_px) +
                                    " frames, the twin expects " + std::to_string(t->camera.width_px) + "x" +
                                    std::to_string(t->camera.height_px));
      }
      if (bound) continue;
      t->robot_io = robot;
      t->judge = robot;
      t->camera = c;
      bound = true;
    }
  };
}

}  // namespace whirl::apps
