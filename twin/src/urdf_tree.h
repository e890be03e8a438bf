#pragma once
// Private to whirl::twin: the tree a URDF's XML describes, checked before urdfdom reads it, so
// that a loop, a link with two parents or an unknown joint type is reported by name and line
// (urdfdom reports a link with two parents as "two root links", and says nothing of lines).

#include <string>
#include <vector>

namespace whirl::twin::internal {

struct XmlJoint {
  std::string name, type, parent, child;
  int line = 0;
};

struct XmlTree {
  std::vector<std::string> links;  // document order
  std::vector<XmlJoint> joints;    // document order
  std::string root;
};

/// The URDF types whirl models, for messages.
inline constexpr const char* kJointTypes = "fixed, prismatic, revolute, continuous, planar";

/// The links and joints of `xml` (read from `file`), checked: names given and unique, no xacro,
/// no floating or unknown joint type, every joint's links defined, one parent per link, one root,
/// no loop. Throws std::invalid_argument naming the file, the line and the element.
XmlTree CheckUrdfXml(const std::string& xml, const std::string& file);

}  // namespace whirl::twin::internal
