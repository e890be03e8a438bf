// The physics' files and options: the kitchen URDF's dynamics (<inertial>, <dynamics>, the
// <gazebo> spring extension), option checks and outcome.json.

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <tinyxml.h>

#include "whirl/sim/physics.h"
#include "whirl/twin/urdf_xml.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Reads the numbers of one URDF element; every message names the file, the line and the element.
struct DynamicsReader {
  std::string file;

  std::string Where(const TiXmlElement& e) const {
    return file + ":" + std::to_string(e.Row()) + ": ";
  }
  [[noreturn]] void Fail(const TiXmlElement& e, const std::string& what) const {
    throw std::invalid_argument(Where(e) + what);
  }
  // The whole text must be a finite number.
  double Parse(const TiXmlElement& e, const std::string& text, const std::string& what) const {
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\n')) ++end;
    if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      Fail(e, what + " is '" + text + "', not a number");
    }
    return v;
  }
  double Attribute(const TiXmlElement& e, const char* name, const std::string& what,
                   std::optional<double> fallback) const {
    const char* value = e.Attribute(name);
    if (value == nullptr) {
      if (fallback) return *fallback;
      Fail(e, what + " has no attribute '" + name + "'");
    }
    return Parse(e, value, what + " " + name);
  }
  Eigen::Vector3d Triple(const TiXmlElement& e, const char* name, const std::string& what) const {
    const char* value = e.Attribute(name);
    if (value == nullptr) return Eigen::Vector3d::Zero();
    std::istringstream in(value);
    Eigen::Vector3d v;
    std::string word;
    for (int i = 0; i < 3; ++i) {
      if (!(in >> word)) Fail(e, what + " " + name + "=\"" + value + "\" needs 3 numbers");
      v[i] = Parse(e, word, what + " " + name);
    }
    if (in >> word) Fail(e, what + " " + name + "=\"" + value + "\" has more than 3 numbers");
    return v;
  }
  double Text(const TiXmlElement& e, const std::string& what) const {
    const char* text = e.GetText();
    return Parse(e, text == nullptr ? "" : text, what);
  }
};

// URDF <origin xyz rpy>: R = Rz(yaw) Ry(pitch) Rx(roll).
Pose ReadOrigin(const DynamicsReader& r, const TiXmlElement* origin, const std::string& what) {
  Pose X = Pose::Identity();
  if (origin == nullptr) return X;
  X.translation() = r.Triple(*origin, "xyz", what + " <origin>");
  const Eigen::Vector3d rpy = r.Triple(*origin, "rpy", what + " <origin>");
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

LinkInertial ReadInertial(const DynamicsReader& r, const TiXmlElement& inertial,
                          const std::string& link) {
  const std::string what = "link '" + link + "' <inertial>";
  LinkInertial out;
  out.X_LCom = ReadOrigin(r, inertial.FirstChildElement("origin"), what);
  const TiXmlElement* mass = inertial.FirstChildElement("mass");
  if (mass == nullptr) r.Fail(inertial, what + " has no <mass>");
  out.mass_kg = r.Attribute(*mass, "value", what + " <mass>", std::nullopt);
  if (out.mass_kg < 0) {
    r.Fail(*mass, what + " <mass value=\"" + FormatNumber(out.mass_kg) + "\">: a mass must be >= 0 (kg)");
  }
  const TiXmlElement* inertia = inertial.FirstChildElement("inertia");
  if (inertia == nullptr) r.Fail(inertial, what + " has no <inertia>");
  const std::string w = what + " <inertia>";
  const double ixx = r.Attribute(*inertia, "ixx", w, 0.0), iyy = r.Attribute(*inertia, "iyy", w, 0.0),
               izz = r.Attribute(*inertia, "izz", w, 0.0), ixy = r.Attribute(*inertia, "ixy", w, 0.0),
               ixz = r.Attribute(*inertia, "ixz", w, 0.0), iyz = r.Attribute(*inertia, "iyz", w, 0.0);
  out.inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  if (out.mass_kg > 0) {
    const Eigen::Vector3d principal =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(out.inertia, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(principal.minCoeff() > 0)) {
      r.Fail(*inertia, w + " is not positive definite (principal moments " + FormatNumber(principal[0]) +
                           ", " + FormatNumber(principal[1]) + ", " + FormatNumber(principal[2]) +
                           " kg m^2)");
    }
  }
  return out;
}

}  // namespace

KitchenDynamics LoadKitchenDynamics(const fs::path& urdf) {
  const std::string file = urdf.string();
  std::error_code ec;
  if (!fs::exists(urdf, ec)) throw std::invalid_argument(file + ": file not found");
  std::ifstream f(urdf, std::ios::binary);
  if (!f) throw std::invalid_argument(file + ": cannot be opened");
  std::ostringstream text;
  text << f.rdbuf();
  TiXmlDocument doc;
  const TiXmlElement* robot = &twin::ParseUrdfRoot(text.str(), file, doc);
  const DynamicsReader r{file};
  KitchenDynamics out;
  std::set<std::string> fixed_joints;
  for (const TiXmlElement* e = robot->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    const char* name_attr = e->Attribute("name");
    const std::string name = name_attr == nullptr ? "" : name_attr;
    if (e->ValueStr() == "link") {
      if (const TiXmlElement* inertial = e->FirstChildElement("inertial")) {
        out.links[name] = ReadInertial(r, *inertial, name);
      }
    } else if (e->ValueStr() == "joint") {
      const char* type_attr = e->Attribute("type");
      const std::string type = type_attr == nullptr ? "" : type_attr;
      if (type != "prismatic" && type != "revolute" && type != "continuous") {
        fixed_joints.insert(name);
        continue;
      }
      JointDynamics d;
      if (const TiXmlElement* dyn = e->FirstChildElement("dynamics")) {
        const std::string what = "joint '" + name + "' <dynamics>";
        d.damping = r.Attribute(*dyn, "damping", what, 0.0);
        d.friction = r.Attribute(*dyn, "friction", what, 0.0);
        if (d.damping < 0) {
          r.Fail(*dyn, what + " damping=\"" + FormatNumber(d.damping) + "\" must be >= 0 (N s/m or N m s/rad)");
        }
        if (d.friction < 0) {
          r.Fail(*dyn, what + " friction=\"" + FormatNumber(d.friction) + "\" must be >= 0 (N or N m)");
        }
      }
      out.joints[name] = d;
    }
  }
  // Gazebo's spring extension: <gazebo reference="joint"><springStiffness>k</springStiffness>
  // <springReference>q0</springReference></gazebo>. Other <gazebo> elements are not physics.
  for (const TiXmlElement* e = robot->FirstChildElement("gazebo"); e != nullptr;
       e = e->NextSiblingElement("gazebo")) {
    const TiXmlElement* stiffness = e->FirstChildElement("springStiffness");
    const TiXmlElement* reference = e->FirstChildElement("springReference");
    if (stiffness == nullptr && reference == nullptr) continue;
    const char* ref_attr = e->Attribute("reference");
    const std::string ref = ref_attr == nullptr ? "" : ref_attr;
    const auto it = out.joints.find(ref);
    if (it == out.joints.end()) {
      r.Fail(*e, "<gazebo reference=\"" + ref + "\"> gives a spring, but '" + ref + "' is " +
                     (fixed_joints.count(ref) ? "a fixed joint" : "not a joint of the URDF") +
                     " (a spring needs a prismatic, revolute or continuous joint)");
    }
    const std::string what = "<gazebo reference=\"" + ref + "\">";
    if (stiffness != nullptr) {
      it->second.spring_stiffness = r.Text(*stiffness, what + " <springStiffness>");
      if (it->second.spring_stiffness < 0) {
        r.Fail(*stiffness, what + " <springStiffness> " + FormatNumber(it->second.spring_stiffness) +
                               " must be >= 0 (N m/rad or N/m)");
      }
    }
    if (reference != nullptr) it->second.spring_reference = r.Text(*reference, what + " <springReference>");
  }
  return out;
}

bool GraspOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(min_cross_angle_rad >= 0 && min_cross_angle_rad <= M_PI / 2)) {
    return fail("grasp.min_cross_angle_rad must be in [0, pi/2]");
  }
  if (!(aperture_half_m > 0)) return fail("grasp.aperture_half_m must be > 0");
  if (!(pad_reach_m > 0)) return fail("grasp.pad_reach_m must be > 0");
  if (!(break_force_n > 0) || !std::isfinite(break_force_n)) return fail("grasp.break_force_n must be > 0");
  if (!(drift_limit_m > 0)) return fail("grasp.drift_limit_m must be > 0");
  return true;
}

bool PhysicsOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(time_step_s > 0 && time_step_s <= 0.05)) return fail("time_step_s must be in (0, 0.05] s");
  if (!(gravity_m_s2 >= 0) || !std::isfinite(gravity_m_s2)) return fail("gravity_m_s2 must be >= 0");
  if (!grasp.IsValid(why)) return false;
  if (!(stop_force_n > 0)) return fail("stop_force_n must be > 0");
  if (!(stop_penetration_m > 0)) return fail("stop_penetration_m must be > 0");
  if (!(stop_force_filter_s > 0)) return fail("stop_force_filter_s must be > 0");
  if (!(contact_record_depth_m >= 0)) return fail("contact_record_depth_m must be >= 0");
  if (!(max_push_force_n > 0)) return fail("max_push_force_n must be > 0");
  return true;
}

const char* ToString(GraspEnd end) {
  switch (end) {
    case GraspEnd::kNever:
      return "never";
    case GraspEnd::kReleased:
      return "released";
    case GraspEnd::kBrokeForce:
      return "broke_force";
    case GraspEnd::kBrokeDrift:
      return "broke_drift";
  }
  return "unknown";
}

std::string OutcomeJson(const EpisodeOutcome& outcome, const Task& task) {
  nlohmann::ordered_json j;
  j["task"] = task.name;
  j["object_joint"] = task.object_joint;
  j["goal"] = ToString(task.goal);
  j["success_displacement_min"] = task.success.joint_displacement_min;
  j["joint_start"] = outcome.joint_start;
  j["joint_end"] = outcome.joint_end;
  j["object_displacement"] = outcome.object_displacement;
  j["success"] = outcome.success;
  j["grasped"] = outcome.grasped;
  j["grasp_t_s"] = outcome.grasp_t_s;
  j["grasp_end"] = ToString(outcome.grasp_end);
  j["grasp_end_t_s"] = outcome.grasp_end_t_s;
  j["grasp_miss"] = outcome.grasp_miss;
  nlohmann::ordered_json contacts = nlohmann::ordered_json::array();
  for (const ContactRecord& c : outcome.contacts) {
    contacts.push_back({{"robot_link", c.robot_link},
                        {"kitchen_link", c.kitchen_link},
                        {"first_t_s", c.first_t_s},
                        {"last_t_s", c.last_t_s},
                        {"max_force_n", c.max_force_n},
                        {"max_penetration_m", c.max_penetration_m}});
  }
  j["contacts"] = contacts;
  j["stopped"] = outcome.stopped;
  j["stop_reason"] = outcome.stop_reason;
  j["push_capped_steps"] = outcome.push_capped_steps;
  j["stop_t_s"] = outcome.stop_t_s;
  j["duration_s"] = outcome.duration_s;
  return j.dump(2) + "\n";
}

}  // namespace whirl::sim
