#pragma once
// The robots over the link of `whirl train` on the simulated kitchen's tasks: `robot: {kind:
// stretch}`, one robot for every task, or `robots:`, several at once, each serving its tasks
// (learner/robot_pool.h). Each is a real Stretch's bridge or a `whirl sim serve`.

#include <memory>
#include <string>
#include <vector>

#include "train_experiment.h"
#include "whirl/learner/robot_pool.h"
#include "whirl/link/client.h"
#include "whirl/sim/setup.h"

namespace whirl::apps {

class TrainRobots {
 public:
  /// Connects to every robot of `e` (none when its robot is the simulated one in this process).
  /// Throws link::LinkLost naming the endpoint that cannot be reached, std::invalid_argument for
  /// a simulated robot serving a task of another kitchen (its hello names its task) or a camera
  /// whose frames are not the twin's size.
  TrainRobots(const Experiment& e, const sim::SimSetup& setup);
  ~TrainRobots();

  /// Sets each task's robot_io, judge and camera to its first robot's (empty: the in-process one).
  sim::RobotBinding Binding() const;
  /// The pool that deals the samples (null unless `robots:`).
  learner::RobotPool* pool() const { return pool_.get(); }

 private:
  std::vector<std::unique_ptr<link::LinkRobot>> robots_;
  std::vector<std::vector<std::string>> tasks_;  // per robot: the tasks it serves
  std::unique_ptr<learner::RobotPool> pool_;
};

}  // namespace whirl::apps
