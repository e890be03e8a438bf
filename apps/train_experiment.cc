// exp.yaml of `whirl train` on the simulated kitchen's tasks: reading, checking and writing it.

#include "train_experiment.h"

#include <algorithm>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "whirl/common/file_io.h"
#include "whirl/common/yaml_file.h"
#include "whirl/sim/task.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

// robot: simulated, or {kind: simulated | stretch, connect: tcp://HOST:PORT, keys: DIR}.
RobotChoice ReadRobotChoice(const YAML::Node& v, const YamlFields& r) {
  RobotChoice c;
  if (v.IsScalar()) {
    c.kind = r.String(v, "robot");
  } else if (v.IsMap()) {
    for (const auto& kv : v) {
      const std::string key = "robot." + r.Key(kv.first, "robot");
      if (key == "robot.kind") {
        c.kind = r.String(kv.second, key);
      } else if (key == "robot.connect") {
        c.connect = r.String(kv.second, key);
      } else if (key == "robot.keys") {
        c.keys = fs::absolute(r.ResolvePath(kv.second, key));
        if (!fs::is_directory(c.keys)) r.Fail(key, "names " + c.keys.string() + ", which is not a folder");
      } else {
        r.Unknown(key);
      }
    }
  } else {
    r.Fail("robot", "must be 'simulated' or {kind: stretch, connect: tcp://HOST:4710, keys: DIR}");
  }
  if (c.kind != "simulated" && c.kind != "stretch") {
    r.Fail("robot", "kind '" + c.kind + "' is not one of simulated, stretch");
  }
  if (c.kind == "stretch" && c.connect.rfind("tcp://", 0) != 0) {
    r.Fail("robot.connect", "kind stretch needs connect: tcp://HOST:PORT (the robot's command endpoint)");
  }
  if (c.kind == "simulated" && (!c.connect.empty() || !c.keys.empty())) {
    r.Fail("robot", "connect and keys are for kind: stretch");
  }
  return c;
}

// One entry of robots: {connect: tcp://HOST:PORT, tasks: [NAME, ...], keys: DIR}.
ServingRobot ReadServingRobot(const YAML::Node& v, const YamlFields& r, const std::string& field) {
  if (!v.IsMap()) r.Fail(field, "must be {connect: tcp://HOST:PORT, tasks: [task names], keys: DIR (optional)}");
  ServingRobot s;
  for (const auto& kv : v) {
    const std::string key = field + "." + r.Key(kv.first, field);
    const YAML::Node& x = kv.second;
    if (key == field + ".connect") {
      s.connect = r.String(x, key);
      if (s.connect.rfind("tcp://", 0) != 0) r.Fail(key, "'" + s.connect + "' is not tcp://HOST:PORT (the robot's command endpoint)");
    } else if (key == field + ".keys") {
      s.keys = fs::absolute(r.ResolvePath(x, key));
      if (!fs::is_directory(s.keys)) r.Fail(key, "names " + s.keys.string() + ", which is not a folder");
    } else if (key == field + ".tasks") {
      if (!x.IsSequence() || x.size() == 0) r.Fail(key, "must be a non-empty list of task names");
      for (std::size_t j = 0; j < x.size(); ++j) s.tasks.push_back(r.String(x[j], key + "[" + std::to_string(j) + "]"));
    } else {
      r.Unknown(key);
    }
  }
  if (s.connect.empty()) r.Fail(field + ".connect", "is missing");
  if (s.tasks.empty()) r.Fail(field + ".tasks", "is missing");
  return s;
}

// Every robot serves tasks of the experiment, and every task has a robot.
void CheckRobotsServe(const Experiment& e, const YamlFields& r) {
  std::vector<std::string> names;
  for (const fs::path& t : e.tasks) names.push_back(sim::LoadTaskYaml(t).name);
  auto listed = [&] {
    std::string text;
    for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
    return text;
  };
  for (std::size_t i = 0; i < e.robots.size(); ++i) {
    for (std::size_t j = 0; j < e.robots[i].tasks.size(); ++j) {
      const std::string& t = e.robots[i].tasks[j];
      if (std::find(names.begin(), names.end(), t) == names.end()) {
        r.Fail("robots[" + std::to_string(i) + "].tasks[" + std::to_string(j) + "]",
               "'" + t + "' is not one of the experiment's tasks (" + listed() + ")");
      }
    }
  }
  for (const std::string& n : names) {
    const bool served = std::any_of(e.robots.begin(), e.robots.end(), [&](const ServingRobot& s) {
      return std::find(s.tasks.begin(), s.tasks.end(), n) != s.tasks.end();
    });
    if (!served) r.Fail("robots", "no robot serves task '" + n + "'");
  }
}

}  // namespace

Experiment LoadExperimentYaml(const fs::path& path) {
  const YAML::Node root = LoadYamlDocument(path);
  const std::string file = path.string();
  if (!root.IsMap()) throw std::invalid_argument(file + ": not a YAML mapping");
  const YamlFields r(file);
  auto resolve = [&](const YAML::Node& v, const std::string& key) {
    const fs::path p = fs::absolute(r.ResolvePath(v, key));  // --resume reads it from another folder
    if (!fs::is_regular_file(p)) r.Fail(key, "names " + p.string() + ", which is not a file");
    return p;
  };
  Experiment e;
  bool has_tasks = false, has_robot = false;
  for (const auto& kv : root) {
    const std::string key = r.Key(kv.first, "");
    const YAML::Node& v = kv.second;
    if (key == "robot") {
      e.robot = ReadRobotChoice(v, r);
      has_robot = true;
    } else if (key == "robots") {
      if (!v.IsSequence() || v.size() == 0) r.Fail(key, "must be a non-empty list of {connect, tasks, keys}");
      for (std::size_t i = 0; i < v.size(); ++i) e.robots.push_back(ReadServingRobot(v[i], r, "robots[" + std::to_string(i) + "]"));
    } else if (key == "robot_wait_s") {
      e.robot_wait_s = r.Number(v, key);
      if (!(e.robot_wait_s >= 0 && e.robot_wait_s <= 7 * 24 * 3600.0)) r.Fail(key, "must be in 0 .. 604800 (s)");
    } else if (key == "tasks") {
      if (!v.IsSequence() || v.size() == 0) {
        throw std::invalid_argument(file + ": field 'tasks' must be a non-empty list of task files");
      }
      for (std::size_t i = 0; i < v.size(); ++i) {
        e.tasks.push_back(resolve(v[i], "tasks[" + std::to_string(i) + "]"));
      }
      has_tasks = true;
    } else if (key == "whirl") {
      e.whirl_config = resolve(v, key);
    } else if (key == "seed") {
      e.seed = r.WholeNumber(v, key);
    } else if (key == "demo_seed") {
      e.demo_seed = r.WholeNumber(v, key);
    } else if (key == "calibration_seed") {
      e.calibration_seed = r.WholeNumber(v, key);
    } else if (key == "calibration_poses") {
      const int n = r.Integer(v, key);
      if (n < 4 || n > 1000) r.Fail(key, "must be in 4 .. 1000");
      e.calibration_poses = n;
    } else if (key == "session_gap") {
      e.session_gap = r.Bool(v, key);
    } else {
      r.Unknown(key);
    }
  }
  if (!has_tasks) throw std::invalid_argument(file + ": field 'tasks' is missing");
  if (has_robot && !e.robots.empty()) r.Fail("robots", "takes the place of 'robot': give one of them");
  if (!e.robots.empty()) CheckRobotsServe(e, r);
  return e;
}

void SaveExperimentYaml(const Experiment& e, const fs::path& path) {
  YAML::Emitter out;
  out << YAML::Comment("whirl train: this experiment as it was started (paths resolved); --resume reads it");
  out << YAML::BeginMap;
  if (e.robots.empty()) {
    out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap << YAML::Key << "kind" << YAML::Value << e.robot.kind;
    if (!e.robot.connect.empty()) out << YAML::Key << "connect" << YAML::Value << e.robot.connect;
    if (!e.robot.keys.empty()) out << YAML::Key << "keys" << YAML::Value << e.robot.keys.string();
    out << YAML::EndMap;
  } else {
    out << YAML::Key << "robots" << YAML::Value << YAML::BeginSeq;
    for (const ServingRobot& s : e.robots) {
      out << YAML::BeginMap << YAML::Key << "connect" << YAML::Value << s.connect;
      if (!s.keys.empty()) out << YAML::Key << "keys" << YAML::Value << s.keys.string();
      out << YAML::Key << "tasks" << YAML::Value << YAML::Flow << s.tasks << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "robot_wait_s" << YAML::Value << e.robot_wait_s;
  }
  out << YAML::Key << "tasks" << YAML::Value << YAML::BeginSeq;
  for (const fs::path& t : e.tasks) out << t.string();
  out << YAML::EndSeq;
  if (!e.whirl_config.empty()) out << YAML::Key << "whirl" << YAML::Value << e.whirl_config.string();
  out << YAML::Key << "seed" << YAML::Value << e.seed;
  out << YAML::Key << "demo_seed" << YAML::Value << e.demo_seed;
  out << YAML::Key << "calibration_seed" << YAML::Value << e.calibration_seed;
  out << YAML::Key << "calibration_poses" << YAML::Value << e.calibration_poses;
  out << YAML::Key << "session_gap" << YAML::Value << e.session_gap;
  out << YAML::EndMap;
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}


}  // namespace whirl::apps
