#include "whirl/live/robot_session.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "whirl/link/twin_wire.h"

namespace whirl::live {

using nlohmann::json;

namespace {

// The capture reply's joints: names and positions of one length, every position finite.
void ReadJoints(const json& h, const std::string& where, std::vector<std::string>* names, std::vector<double>* q) {
  if (!h.contains("joints") || !h["joints"].is_array() || !h.contains("q") || !h["q"].is_array() ||
      h["joints"].size() != h["q"].size()) {
    throw std::runtime_error(where + ": needs lists 'joints' and 'q' of one length");
  }
  for (std::size_t i = 0; i < h["q"].size(); ++i) {
    if (!h["joints"][i].is_string() || !h["q"][i].is_number() || !std::isfinite(h["q"][i].get<double>())) {
      throw std::runtime_error(where + ": joints[" + std::to_string(i) + "] must be a name with a finite position");
    }
    names->push_back(h["joints"][i].get<std::string>());
    q->push_back(h["q"][i].get<double>());
  }
}

}  // namespace

LiveFrame CaptureFrame(link::LinkRobot& robot, const twin::RobotModel& model) {
  const std::string where = "capture from " + robot.client().options().connect;
  if (!robot.client().connected()) robot.client().Connect();
  const link::Reply r = robot.client().Request(link::MessageType::kCapture, json::object(), 10.0);
  if (const auto refusal = link::RefusalOf(r.header)) {
    throw std::runtime_error(where + " refused: " + link::ToString(refusal->code) + ": " + refusal->message);
  }
  if (r.frames.size() != 2) throw std::runtime_error(where + ": expected 2 frames (colour, depth), got " +
                                                     std::to_string(r.frames.size()));
  LiveFrame f;
  std::vector<std::string> names;
  std::vector<double> reading;
  ReadJoints(r.header, where, &names, &reading);
  for (std::size_t i = 0; i < names.size(); ++i) f.joints[names[i]] = reading[i];
  f.q = link::ModelPositions(model, names, reading);
  f.t_s = r.header.value("t", 0.0);
  f.colour_png = r.frames[0];
  f.depth_png = r.frames[1];
  try {
    f.colour_bgr = link::DecodePng(f.colour_png, CV_8UC3, where + ": colour");
    if (!f.depth_png.empty()) f.depth_mm = link::DecodePng(f.depth_png, CV_16UC1, where + ": depth");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  const calibration::CameraModel& cam = robot.capture_camera();
  for (const cv::Mat* m : {&f.colour_bgr, &f.depth_mm}) {
    if (!m->empty() && (m->cols != cam.width_px || m->rows != cam.height_px)) {
      throw std::runtime_error(where + ": a " + std::to_string(m->cols) + "x" + std::to_string(m->rows) +
                               " frame from a camera the robot describes as " + std::to_string(cam.width_px) + "x" +
                               std::to_string(cam.height_px));
    }
  }
  if (r.header.contains("sim")) f.extra["sim"] = r.header["sim"];
  return f;
}

std::map<std::string, double> JointMap(const twin::RobotModel& model, const Eigen::VectorXd& q) {
  std::map<std::string, double> out;
  for (const twin::Joint& j : model.joints()) {
    if (j.q_index >= 0 && j.num_positions() == 1) out[j.name] = q[j.q_index];
  }
  return out;
}

Eigen::VectorXd PostureNow(link::LinkRobot& robot) {
  const std::optional<Eigen::VectorXd> q = robot.ReportedPositions();
  if (!q) throw link::LinkLost("the robot at " + robot.client().options().connect + " does not report its joints");
  return *q;
}

std::string DescribeVerdict(const twin::Verdict& v) {
  std::string out = v.reason;
  if (!v.link.empty()) out += " at " + v.link;
  if (!v.detail.empty()) out += " (" + v.detail + ")";
  if (v.step >= 0) out += ", step " + std::to_string(v.step);
  return out;
}

void MoveTo(link::LinkRobot& robot, const twin::RobotModel& model, const twin::StretchIk& ik,
            const twin::SafetyFilter& filter, const Eigen::VectorXd& q_target, const MoveOptions& options,
            const std::string& what) {
  const Eigen::VectorXd q_from = PostureNow(robot);
  twin::Verdict verdict;
  const twin::Trajectory move = options.leave_contact
                                    ? twin::MakeReturnMove(model, ik, q_from, q_target, options.trajectory)
                                    : twin::MakeJointMove(model, ik, q_from, q_target, options.trajectory);
  const auto screened = filter.Check(move, &verdict);
  if (!screened) throw MoveScreenedOut(what + " fails the twin's screen: " + DescribeVerdict(verdict));
  const twin::RobotVideo video = robot.Execute(*screened, 0);
  if (video.stopped) throw MoveRefused(what + ": the robot stopped: " + video.stop_reason);
  const Eigen::VectorXd q_end = PostureNow(robot);
  for (const twin::Joint& j : model.joints()) {
    if (j.q_index < 0) continue;
    for (int k = 0; k < j.num_positions(); ++k) {
      const double off = std::abs(q_end[j.q_index + k] - q_target[j.q_index + k]);
      if (off > options.arrival_tolerance) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), ": the robot ended %.4g from the target in %s", off, j.name.c_str());
        throw MoveRefused(what + buf);
      }
    }
  }
}

}  // namespace whirl::live
