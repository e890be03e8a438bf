// The twin's trajectory, camera and images on the wire, and back.

#include "whirl/link/twin_wire.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace whirl::link {

using nlohmann::json;

namespace {

// The model's joints that have one position, in the model's order.
std::vector<const twin::Joint*> PositionJoints(const twin::RobotModel& model) {
  std::vector<const twin::Joint*> out;
  for (const twin::Joint& j : model.joints()) {
    if (j.q_index < 0) continue;
    if (j.num_positions() != 1) {
      throw std::invalid_argument("robot model: joint '" + j.name + "' has " + std::to_string(j.num_positions()) +
                                  " positions; the link carries joints of one position");
    }
    out.push_back(&j);
  }
  return out;
}

json Vector3Json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d Vector3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number()) {
    throw std::invalid_argument(where + ": must be [x, y, z]");
  }
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

RobotDescription DescribeModel(const twin::RobotModel& model, const json& camera) {
  RobotDescription d;
  d.name = model.name();
  for (const twin::Joint* j : PositionJoints(model)) {
    if (!std::isfinite(j->max_velocity) || !(j->max_velocity > 0)) {
      throw std::invalid_argument("robot model: joint '" + j->name +
                                  "' has no finite maximum speed (URDF <limit velocity>): the robot could not check it");
    }
    d.joints.push_back({j->name, j->lower, j->upper, j->max_velocity});
  }
  d.joints.push_back({kGripperJoint, 0.0, 1.0, kGripperMaxSpeed});
  d.camera = camera;
  return d;
}

JointTrajectory ToWire(const twin::RobotModel& model, const twin::Trajectory& trajectory) {
  JointTrajectory w;
  const std::vector<const twin::Joint*> joints = PositionJoints(model);
  for (const twin::Joint* j : joints) w.joints.push_back(j->name);
  w.joints.push_back(kGripperJoint);
  for (const twin::TrajectoryStep& s : trajectory.steps) {
    JointTrajectory::Point p;
    p.t_s = s.t_s;
    for (const twin::Joint* j : joints) p.q.push_back(s.q[j->q_index]);
    p.q.push_back(s.gripper_closed ? 1.0 : 0.0);
    w.points.push_back(std::move(p));
  }
  return w;
}

json SimFields(const twin::Trajectory& trajectory, std::uint64_t episode_seed) {
  json steps = json::array();
  for (const twin::TrajectoryStep& s : trajectory.steps) {
    steps.push_back({{"segment", static_cast<int>(s.segment)},
                     {"p_BG", Vector3Json(s.p_BG)},
                     {"contact", s.contact_allowed}});
  }
  json waypoints = json::array();
  for (const Eigen::Vector3d& w : trajectory.waypoints) waypoints.push_back(Vector3Json(w));
  return {{"episode_seed", episode_seed},
          {"steps", steps},
          {"waypoints", waypoints},
          {"w_interaction", Vector3Json(trajectory.w_interaction)}};
}

twin::Trajectory FromWire(const twin::RobotModel& model, const JointTrajectory& wire, const json& sim,
                          const Eigen::VectorXd& q_default) {
  std::vector<int> index(wire.joints.size(), -1);  // wire joint -> q index (-2: the gripper)
  for (std::size_t k = 0; k < wire.joints.size(); ++k) {
    if (wire.joints[k] == kGripperJoint) {
      index[k] = -2;
    } else {
      index[k] = model.joints()[model.JointIndex(wire.joints[k])].q_index;
    }
  }
  const bool labelled = sim.is_object() && sim.contains("steps");
  if (labelled && (!sim["steps"].is_array() || sim["steps"].size() != wire.points.size())) {
    throw std::invalid_argument("sim.steps: must list one entry per trajectory point (" +
                                std::to_string(wire.points.size()) + ")");
  }
  twin::Trajectory t;
  for (std::size_t i = 0; i < wire.points.size(); ++i) {
    twin::TrajectoryStep s;
    s.t_s = wire.points[i].t_s;
    s.q = q_default;
    for (std::size_t k = 0; k < index.size(); ++k) {
      if (index[k] >= 0) s.q[index[k]] = wire.points[i].q[k];
      if (index[k] == -2) s.gripper_closed = wire.points[i].q[k] >= 0.5;
    }
    if (labelled) {
      const json& l = sim["steps"][i];
      const std::string where = "sim.steps[" + std::to_string(i) + "]";
      if (!l.is_object() || !l.contains("segment") || !l["segment"].is_number_integer() ||
          l["segment"].get<int>() < 1 || l["segment"].get<int>() > 4 || !l.contains("contact") ||
          !l["contact"].is_boolean() || !l.contains("p_BG")) {
        throw std::invalid_argument(where + ": must be {\"segment\": 1..4, \"p_BG\": [x, y, z], \"contact\": bool}");
      }
      s.segment = static_cast<twin::Segment>(l["segment"].get<int>());
      s.p_BG = Vector3(l["p_BG"], where + ".p_BG");
      s.contact_allowed = l["contact"].get<bool>();
    }
    t.steps.push_back(std::move(s));
  }
  if (labelled && sim.contains("waypoints")) {
    const json& w = sim["waypoints"];
    if (!w.is_array()) throw std::invalid_argument("sim.waypoints: must be a list of [x, y, z]");
    for (std::size_t i = 0; i < w.size(); ++i) t.waypoints.push_back(Vector3(w[i], "sim.waypoints[" + std::to_string(i) + "]"));
  }
  if (labelled && sim.contains("w_interaction")) t.w_interaction = Vector3(sim["w_interaction"], "sim.w_interaction");
  return t;
}

Eigen::VectorXd ModelPositions(const twin::RobotModel& model, const std::vector<std::string>& names,
                               const std::vector<double>& reading) {
  Eigen::VectorXd q = model.ZeroPositions();
  for (std::size_t i = 0; i < names.size() && i < reading.size(); ++i) {
    if (names[i] == kGripperJoint || !model.HasJoint(names[i])) continue;
    q[model.joints()[model.JointIndex(names[i])].q_index] = reading[i];
  }
  return q;
}

std::vector<double> WirePositions(const twin::RobotModel& model, const Eigen::VectorXd& q, bool gripper_closed) {
  std::vector<double> out;
  for (const twin::Joint* j : PositionJoints(model)) out.push_back(q[j->q_index]);
  out.push_back(gripper_closed ? 1.0 : 0.0);
  return out;
}

json CameraInfoJson(const calibration::CameraModel& c) {
  return {{"image_width", c.width_px},
          {"image_height", c.height_px},
          {"camera_matrix", {{"rows", 3}, {"cols", 3}, {"data", {c.fx_px, 0.0, c.cx_px, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 1.0}}}},
          {"distortion_model", "plumb_bob"},
          {"distortion_coefficients", {{"rows", 1}, {"cols", 5}, {"data", c.distortion}}}};
}

calibration::CameraModel CameraFromInfoJson(const json& j) {
  auto numbers = [&](const char* key, std::size_t n) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_object() || !j[key].contains("data") ||
        !j[key]["data"].is_array() || j[key]["data"].size() != n) {
      throw std::invalid_argument(std::string("camera: field '") + key + ".data' must list " + std::to_string(n) + " numbers");
    }
    std::vector<double> v;
    for (const json& x : j[key]["data"]) {
      if (!x.is_number()) throw std::invalid_argument(std::string("camera: field '") + key + ".data' must hold numbers");
      v.push_back(x.get<double>());
    }
    return v;
  };
  calibration::CameraModel c;
  if (!j.is_object() || !j.contains("image_width") || !j["image_width"].is_number_integer() ||
      !j.contains("image_height") || !j["image_height"].is_number_integer()) {
    throw std::invalid_argument("camera: fields 'image_width' and 'image_height' must be integers");
  }
  c.width_px = j["image_width"].get<int>();
  c.height_px = j["image_height"].get<int>();
  const std::vector<double> K = numbers("camera_matrix", 9), D = numbers("distortion_coefficients", 5);
  if (j.value("distortion_model", std::string()) != "plumb_bob") {
    throw std::invalid_argument("camera: field 'distortion_model' must be 'plumb_bob'");
  }
  c.fx_px = K[0];
  c.cx_px = K[2];
  c.fy_px = K[4];
  c.cy_px = K[5];
  for (int i = 0; i < 5; ++i) c.distortion[i] = D[i];
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument("camera: " + why);
  return c;
}

std::string EncodePng(const cv::Mat& image) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error("PNG encoding failed");
  }
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat DecodePng(const std::string& bytes, int type, const std::string& what) {
  if (bytes.empty()) return cv::Mat();
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::invalid_argument(what + ": not a PNG image");
  if (image.type() != type) {
    throw std::invalid_argument(what + ": a PNG of the wrong type (" + std::string(type == CV_16UC1 ? "16-bit depth" : "8-bit colour") + " expected)");
  }
  return image;
}

}  // namespace whirl::link
