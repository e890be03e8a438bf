#include "whirl/twin/robot_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <tinyxml.h>

#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include "mesh_loader.h"
#include "whirl/common/file_io.h"
#include "urdf_tree.h"

namespace whirl::twin {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument(path.string() + ": file not found");
  if (fs::is_directory(path, ec)) {
    throw std::invalid_argument(path.string() + ": is a folder, not a URDF file");
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument(path.string() + ": cannot be opened");
  std::ostringstream text;
  text << f.rdbuf();
  return text.str();
}

// Collects urdfdom's console_bridge messages (which it would print to stderr) for our error.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml, const std::string& file) {
  // console_bridge's output handler is process-wide.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CapturedLog log;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw std::invalid_argument(file + ": urdfdom rejects the URDF: " + e.what());
  }
  if (model == nullptr) {
    throw std::invalid_argument(file + ": urdfdom rejects the URDF: " +
                                (log.messages().empty() ? "no reason given" : log.messages()));
  }
  return model;
}

Pose ToPose(const urdf::Pose& p) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Whether a <visual> draws exactly a <collision>: the same geometry (kind, sizes; a mesh's file
// and scale) at the same origin, to 1e-9.
bool SameGeometry(const urdf::Visual& v, const urdf::Collision& c) {
  if (!v.geometry || !c.geometry || v.geometry->type != c.geometry->type) return false;
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9; };
  auto near3 = [&near](const urdf::Vector3& a, const urdf::Vector3& b) {
    return near(a.x, b.x) && near(a.y, b.y) && near(a.z, b.z);
  };
  const urdf::Rotation& rv = v.origin.rotation;
  const urdf::Rotation& rc = c.origin.rotation;
  // q and -q are one rotation.
  const double dot = rv.x * rc.x + rv.y * rc.y + rv.z * rc.z + rv.w * rc.w;
  if (!near3(v.origin.position, c.origin.position) || !near(std::abs(dot), 1.0)) return false;
  switch (c.geometry->type) {
    case urdf::Geometry::BOX:
      return near3(static_cast<const urdf::Box&>(*v.geometry).dim,
                   static_cast<const urdf::Box&>(*c.geometry).dim);
    case urdf::Geometry::CYLINDER: {
      const auto& a = static_cast<const urdf::Cylinder&>(*v.geometry);
      const auto& b = static_cast<const urdf::Cylinder&>(*c.geometry);
      return near(a.radius, b.radius) && near(a.length, b.length);
    }
    case urdf::Geometry::SPHERE:
      return near(static_cast<const urdf::Sphere&>(*v.geometry).radius,
                  static_cast<const urdf::Sphere&>(*c.geometry).radius);
    case urdf::Geometry::MESH: {
      const auto& a = static_cast<const urdf::Mesh&>(*v.geometry);
      const auto& b = static_cast<const urdf::Mesh&>(*c.geometry);
      return a.filename == b.filename && near3(a.scale, b.scale);
    }
    default:
      return false;
  }
}

// The colour of the link's <visual> that draws the collision `c`, if it has one.
std::optional<Eigen::Vector3d> VisualColour(const urdf::Link& link, const urdf::Collision& c) {
  std::vector<urdf::VisualSharedPtr> visuals = link.visual_array;
  if (visuals.empty() && link.visual) visuals.push_back(link.visual);
  for (const urdf::VisualSharedPtr& v : visuals) {
    if (!v || !v->material || !SameGeometry(*v, c)) continue;
    const urdf::Color& k = v->material->color;
    const Eigen::Vector3d rgb(k.r, k.g, k.b);
    if (rgb.allFinite() && (rgb.array() >= 0).all() && (rgb.array() <= 1).all()) return rgb;
  }
  return std::nullopt;
}

// Reads one link's collision elements; meshes become convex hulls (cached by file).
std::vector<CollisionShape> ReadCollisions(
    const urdf::Link& link, const std::string& file, const fs::path& urdf_dir,
    const std::vector<fs::path>& package_paths,
    std::map<std::string, std::vector<Eigen::Vector3d>>* hull_cache) {
  std::vector<urdf::CollisionSharedPtr> elements = link.collision_array;
  if (elements.empty() && link.collision) elements.push_back(link.collision);
  std::vector<CollisionShape> shapes;
  for (size_t i = 0; i < elements.size(); ++i) {
    const std::string where =
        file + ": link '" + link.name + "', <collision> " + std::to_string(i) + ": ";
    const urdf::Collision& c = *elements[i];
    if (!c.geometry) throw std::invalid_argument(where + "no <geometry>");
    CollisionShape s;
    s.X_LS = ToPose(c.origin);
    auto require_positive = [&where](double v, const char* what) {
      if (!(v > 0) || !std::isfinite(v)) {
        throw std::invalid_argument(where + what + " is " + FormatNumber(v) +
                                    "; it must be positive");
      }
    };
    switch (c.geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*c.geometry);
        s.kind = CollisionShape::Kind::kBox;
        s.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        for (int k = 0; k < 3; ++k) require_positive(s.size[k], "a box size");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(*c.geometry);
        s.kind = CollisionShape::Kind::kCylinder;
        s.size = Eigen::Vector3d(cylinder.radius, cylinder.length, 0);
        require_positive(cylinder.radius, "the cylinder radius");
        require_positive(cylinder.length, "the cylinder length");
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(*c.geometry);
        s.kind = CollisionShape::Kind::kSphere;
        s.size = Eigen::Vector3d(sphere.radius, 0, 0);
        require_positive(sphere.radius, "the sphere radius");
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& mesh = static_cast<const urdf::Mesh&>(*c.geometry);
        const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
        if (!scale.allFinite() || (scale.array() == 0).any()) {
          throw std::invalid_argument(where + "mesh scale has a zero or non-finite entry");
        }
        std::vector<Eigen::Vector3d>* hull = nullptr;
        try {
          const fs::path path = internal::ResolveMeshUri(mesh.filename, urdf_dir, package_paths);
          const std::string key = fs::weakly_canonical(path).string();
          auto it = hull_cache->find(key);
          if (it == hull_cache->end()) {
            it = hull_cache->emplace(key, internal::LoadMeshHull(path)).first;
          }
          hull = &it->second;
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(where + e.what());
        }
        s.kind = CollisionShape::Kind::kConvexHull;
        s.hull_vertices.reserve(hull->size());
        for (const Eigen::Vector3d& v : *hull) s.hull_vertices.push_back(scale.cwiseProduct(v));
        break;
      }
      default:
        throw std::invalid_argument(where + "unknown geometry type");
    }
    s.colour_rgb = VisualColour(link, c);
    shapes.push_back(std::move(s));
  }
  return shapes;
}

Joint ReadJoint(const urdf::Joint& u, const std::string& file) {
  const std::string where = file + ": joint '" + u.name + "': ";
  Joint j;
  j.name = u.name;
  j.X_PJ = ToPose(u.parent_to_joint_origin_transform);
  switch (u.type) {
    case urdf::Joint::FIXED:
      j.type = JointType::kFixed;
      break;
    case urdf::Joint::PRISMATIC:
      j.type = JointType::kPrismatic;
      break;
    case urdf::Joint::REVOLUTE:
      j.type = JointType::kRevolute;
      break;
    case urdf::Joint::CONTINUOUS:
      j.type = JointType::kContinuous;
      break;
    case urdf::Joint::PLANAR:
      j.type = JointType::kPlanar;
      break;
    default:
      throw std::invalid_argument(where + "unsupported joint type");
  }
  if (j.type == JointType::kFixed) return j;
  const Eigen::Vector3d axis(u.axis.x, u.axis.y, u.axis.z);
  if (!axis.allFinite() || axis.norm() < 1e-9) {
    throw std::invalid_argument(where + "the <axis> is zero or not finite");
  }
  j.axis = axis.normalized();
  if (u.limits) {
    if (j.type != JointType::kContinuous) {
      j.lower = u.limits->lower;
      j.upper = u.limits->upper;
    }
    // Exporters (SolidWorks' sw_urdf_exporter, used for the Stretch) write velocity="0" for
    // "not given"; a joint that may not move at all would be a fixed joint.
    if (u.limits->velocity > 0) j.max_velocity = u.limits->velocity;
  }
  if (!(j.lower <= j.upper)) {
    throw std::invalid_argument(where + "lower limit " + FormatNumber(j.lower) +
                                " is above its upper limit " + FormatNumber(j.upper));
  }
  return j;
}

const char* Unit(const Joint& j) { return j.type == JointType::kPrismatic ? "m" : "rad"; }

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t k = 0; k <= b.size(); ++k) row[k] = k;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t k = 1; k <= b.size(); ++k) {
      const size_t up = row[k];
      row[k] = std::min({row[k] + 1, row[k - 1] + 1, diagonal + (a[i - 1] == b[k - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

int Joint::num_positions() const {
  switch (type) {
    case JointType::kFixed:
      return 0;
    case JointType::kPlanar:
      return 2;
    default:
      return 1;
  }
}

RobotModel RobotModel::LoadUrdf(const fs::path& urdf, const std::vector<fs::path>& package_paths) {
  const std::string file = urdf.string();
  const std::string xml = ReadFile(urdf);
  const internal::XmlTree tree = internal::CheckUrdfXml(xml, file);
  const urdf::ModelInterfaceSharedPtr u = ParseWithUrdfdom(xml, file);
  const fs::path urdf_dir = fs::absolute(urdf).parent_path();

  RobotModel model;
  model.name_ = u->getName();
  // Children in document order, so the configuration order follows the file.
  std::map<std::string, std::vector<const internal::XmlJoint*>> child_joints;
  for (const internal::XmlJoint& j : tree.joints) child_joints[j.parent].push_back(&j);

  // Depth-first from the root, a joint created with its child link: links_[i]'s parent joint is
  // joints_[i - 1], parents precede children and the q indices of movable joints are in
  // topological order.
  std::map<std::string, std::vector<Eigen::Vector3d>> hull_cache;
  struct Pending {
    std::string link, joint;  // joint: the parent joint, empty for the root
    int parent_link = -1;
  };
  std::vector<Pending> stack = {{tree.root, "", -1}};
  while (!stack.empty()) {
    const Pending next = stack.back();
    stack.pop_back();
    const urdf::LinkConstSharedPtr ulink = u->getLink(next.link);
    if (!ulink) {
      throw std::invalid_argument(file + ": urdfdom did not read the link '" + next.link + "'");
    }
    const int index = static_cast<int>(model.links_.size());
    Link link;
    link.name = next.link;
    link.collisions = ReadCollisions(*ulink, file, urdf_dir, package_paths, &hull_cache);
    if (!next.joint.empty()) {
      const urdf::JointConstSharedPtr ujoint = u->getJoint(next.joint);
      if (!ujoint) {
        throw std::invalid_argument(file + ": urdfdom did not read the joint '" + next.joint + "'");
      }
      Joint joint = ReadJoint(*ujoint, file);
      joint.parent_link = next.parent_link;
      joint.child_link = index;
      if (joint.type != JointType::kFixed) {
        joint.q_index = model.num_positions_;
        model.num_positions_ += joint.num_positions();
      }
      link.parent_joint = static_cast<int>(model.joints_.size());
      model.joint_index_[joint.name] = link.parent_joint;
      model.joints_.push_back(std::move(joint));
    }
    model.link_index_[link.name] = index;
    model.links_.push_back(std::move(link));
    model.order_.push_back(index);
    // Pushed in reverse, so the first child in the file is visited first.
    const auto& children = child_joints[next.link];
    for (auto it = children.rbegin(); it != children.rend(); ++it) {
      stack.push_back({(*it)->child, (*it)->name, index});
    }
  }
  const size_t n = model.links_.size();
  model.adjacent_.assign(n * n, 0);
  for (size_t a = 0; a < n; ++a) {
    model.adjacent_[a * n + a] = 1;
    const int ja = model.links_[a].parent_joint;
    if (ja < 0) continue;
    const Joint& joint_a = model.joints_[ja];
    const auto p = static_cast<size_t>(joint_a.parent_link);
    model.adjacent_[a * n + p] = model.adjacent_[p * n + a] = 1;
    if (joint_a.type != JointType::kFixed) continue;
    for (size_t b = 0; b < n; ++b) {
      const int jb = model.links_[b].parent_joint;
      if (jb >= 0 && model.joints_[jb].type == JointType::kFixed &&
          model.joints_[jb].parent_link == joint_a.parent_link) {
        model.adjacent_[a * n + b] = model.adjacent_[b * n + a] = 1;
      }
    }
  }
  return model;
}

int RobotModel::LinkIndex(const std::string& name) const {
  const auto it = link_index_.find(name);
  if (it == link_index_.end()) {
    throw std::invalid_argument("robot '" + name_ + "' has no link '" + name + "'");
  }
  return it->second;
}

int RobotModel::JointIndex(const std::string& name) const {
  const auto it = joint_index_.find(name);
  if (it == joint_index_.end()) {
    throw std::invalid_argument("robot '" + name_ + "' has no joint '" + name + "'");
  }
  return it->second;
}

bool RobotModel::HasJoint(const std::string& name) const { return joint_index_.count(name) > 0; }

Eigen::VectorXd RobotModel::ZeroPositions() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(num_positions_);
  for (const Joint& j : joints_) {
    for (int k = 0; k < j.num_positions(); ++k)
      q[j.q_index + k] = std::clamp(0.0, j.lower, j.upper);
  }
  return q;
}

Eigen::VectorXd RobotModel::PositionsFromMap(const std::map<std::string, double>& positions,
                                             const Eigen::VectorXd& start,
                                             const std::string& where) const {
  const std::string prefix = where.empty() ? "" : where + ": ";
  if (start.size() != num_positions_) {
    throw std::invalid_argument(prefix + "start configuration has " + std::to_string(start.size()) +
                                " positions; robot '" + name_ + "' has " +
                                std::to_string(num_positions_));
  }
  Eigen::VectorXd q = start;
  for (const auto& [name, value] : positions) {
    const auto it = joint_index_.find(name);
    if (it == joint_index_.end()) {
      std::vector<std::pair<size_t, std::string>> by_distance;
      for (const Joint& j : joints_) {
        if (j.q_index >= 0) by_distance.emplace_back(EditDistance(name, j.name), j.name);
      }
      std::stable_sort(by_distance.begin(), by_distance.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      std::string names;
      for (size_t i = 0; i < by_distance.size() && i < 6; ++i) {
        names += (i ? ", " : "") + by_distance[i].second;
      }
      if (by_distance.size() > 6) names += ", ...";
      throw std::invalid_argument(prefix + "joint '" + name + "' is not in robot '" + name_ +
                                  "' (its movable joints, closest first: " + names + ")");
    }
    const Joint& j = joints_[it->second];
    if (j.type == JointType::kFixed) {
      throw std::invalid_argument(prefix + "joint '" + name + "' is fixed; it has no position");
    }
    if (j.type == JointType::kPlanar) {
      throw std::invalid_argument(prefix + "joint '" + name +
                                  "' is planar (two positions); it cannot be set from one value");
    }
    if (!std::isfinite(value)) {
      throw std::invalid_argument(prefix + "joint '" + name + "' has the non-finite position " +
                                  FormatNumber(value));
    }
    if (value < j.lower || value > j.upper) {
      throw std::invalid_argument(prefix + "joint '" + name + "' = " + FormatNumber(value) + " " +
                                  Unit(j) + " is outside its limits [" + FormatNumber(j.lower) +
                                  ", " + FormatNumber(j.upper) + "] " + Unit(j));
    }
    q[j.q_index] = value;
  }
  return q;
}

std::vector<Pose> RobotModel::ForwardKinematics(const Eigen::VectorXd& q) const {
  std::vector<Pose> X_BL(links_.size());
  ForwardKinematics(q, &X_BL);
  return X_BL;
}

void RobotModel::ForwardKinematics(const Eigen::VectorXd& q, std::vector<Pose>* X_BL) const {
  if (q.size() != num_positions_) {
    throw std::invalid_argument("ForwardKinematics: q has " + std::to_string(q.size()) +
                                " positions; robot '" + name_ + "' has " +
                                std::to_string(num_positions_));
  }
  if (X_BL->size() != links_.size()) X_BL->resize(links_.size());
  std::vector<Pose>& X = *X_BL;
  X[0].setIdentity();
  // joints_[i] is the parent joint of links_[i + 1] (LoadUrdf), and parents come first.
  for (size_t i = 0; i < joints_.size(); ++i) {
    const Joint& j = joints_[i];
    Pose& X_BC = X[i + 1];
    X_BC = X[j.parent_link] * j.X_PJ;  // X_BJ: the joint frame at zero position
    switch (j.type) {
      case JointType::kFixed:
        break;
      case JointType::kPrismatic:
        X_BC.translation() += X_BC.linear() * (q[j.q_index] * j.axis);
        break;
      case JointType::kRevolute:
      case JointType::kContinuous:
        X_BC.linear() = X_BC.linear() * Eigen::AngleAxisd(q[j.q_index], j.axis).toRotationMatrix();
        break;
      case JointType::kPlanar: {
        // In-plane directions: x and y of J after the shortest rotation taking z to the axis.
        const Eigen::Matrix3d R_JA =
            Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), j.axis).toRotationMatrix();
        X_BC.translation() +=
            X_BC.linear() * (R_JA.col(0) * q[j.q_index] + R_JA.col(1) * q[j.q_index + 1]);
        break;
      }
    }
  }
}

bool RobotModel::AreAdjacent(int link_a, int link_b) const {
  const int n = static_cast<int>(links_.size());
  if (link_a < 0 || link_b < 0 || link_a >= n || link_b >= n) {
    throw std::invalid_argument(
        "AreAdjacent: link index " + std::to_string(link_a < 0 || link_a >= n ? link_a : link_b) +
        " is not in robot '" + name_ + "' (" + std::to_string(n) + " links)");
  }
  return adjacent_[static_cast<size_t>(link_a) * n + link_b];
}

void SaveJointsYaml(const std::map<std::string, double>& joints, const fs::path& path, const std::string& about) {
  YAML::Emitter out;
  if (!about.empty()) out << YAML::Comment(about);
  out << YAML::BeginMap;
  for (const auto& [name, v] : joints) out << YAML::Key << name << YAML::Value << v;
  out << YAML::EndMap;
  WriteTextFileAtomically(path, std::string(out.c_str()) + "\n");
}

std::map<std::string, double> LoadJointsYaml(const fs::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument(file + ": file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(file + ": invalid YAML: " + e.what());
  }
  if (root.IsNull()) return {};  // an empty file names no joint
  if (!root.IsMap()) {
    throw std::invalid_argument(file + ": not a YAML mapping from joint name to position");
  }
  std::map<std::string, double> positions;
  for (const auto& entry : root) {
    const std::string line = std::to_string(entry.first.Mark().line + 1);
    if (!entry.first.IsScalar()) {
      throw std::invalid_argument(file + ":" + line + ": a key that is not a joint name");
    }
    const std::string name = entry.first.Scalar();
    const std::string where = file + ":" + line + ": entry '" + name + "'";
    if (!entry.second.IsScalar()) {
      throw std::invalid_argument(where + " must be a number (m or rad)");
    }
    double value = 0;
    try {
      value = entry.second.as<double>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(where + " is '" + entry.second.Scalar() +
                                  "', not a number (m or rad)");
    }
    if (!std::isfinite(value)) throw std::invalid_argument(where + " is not finite");
    if (!positions.emplace(name, value).second) {
      throw std::invalid_argument(where + " appears twice");
    }
  }
  return positions;
}

}  // namespace whirl::twin
