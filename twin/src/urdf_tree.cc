#include "urdf_tree.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <tinyxml.h>

#include "whirl/twin/urdf_xml.h"

namespace whirl::twin::internal {
namespace {

std::string Attribute(const TiXmlElement& e, const char* name) {
  const char* value = e.Attribute(name);
  return value == nullptr ? std::string() : std::string(value);
}

// One <joint>: its name (not among `joint_names`, to which it is added), a type whirl models,
// and its parent and child links.
XmlJoint ReadJoint(const TiXmlElement* e, const std::string& where,
                   std::set<std::string>& joint_names) {
  XmlJoint j;
  j.line = e->Row();
  j.name = Attribute(*e, "name");
  if (j.name.empty()) throw std::invalid_argument(where + "<joint> without a name");
  if (!joint_names.insert(j.name).second) {
    throw std::invalid_argument(where + "joint '" + j.name + "' is defined twice");
  }
  j.type = Attribute(*e, "type");
  if (j.type == "floating") {
    throw std::invalid_argument(where + "joint '" + j.name + "' is floating; whirl models " +
                                kJointTypes + " joints (the base's motion is its own joints)");
  }
  if (j.type != "fixed" && j.type != "prismatic" && j.type != "revolute" &&
      j.type != "continuous" && j.type != "planar") {
    throw std::invalid_argument(
        where + "joint '" + j.name + "' has " +
        (j.type.empty() ? std::string("no type") : "the unknown type '" + j.type + "'") +
        " (URDF joint types: " + kJointTypes + ")");
  }
  for (auto [element, field] : {std::pair{"parent", &j.parent}, std::pair{"child", &j.child}}) {
    const TiXmlElement* p = e->FirstChildElement(element);
    *field = p == nullptr ? std::string() : Attribute(*p, "link");
    if (field->empty()) {
      throw std::invalid_argument(where + "joint '" + j.name + "' has no <" + element +
                                  " link=\"...\"/>");
    }
  }
  return j;
}

// Every joint's links exist, no joint connects a link to itself, no link has two parents: the
// parent joint of each link.
std::map<std::string, const XmlJoint*> ParentJoints(const XmlTree& tree,
                                                    const std::map<std::string, int>& link_line,
                                                    const std::string& file) {
  std::map<std::string, const XmlJoint*> parent_of;
  for (const XmlJoint& j : tree.joints) {
    const std::string where = file + ":" + std::to_string(j.line) + ": joint '" + j.name + "' ";
    for (const std::string* link : {&j.parent, &j.child}) {
      if (!link_line.count(*link)) {
        throw std::invalid_argument(where + "names the link '" + *link + "', which is not defined");
      }
    }
    if (j.parent == j.child) {
      throw std::invalid_argument(where + "connects the link '" + j.parent + "' to itself");
    }
    const auto [it, inserted] = parent_of.emplace(j.child, &j);
    if (!inserted) {
      throw std::invalid_argument(file + ": link '" + j.child + "' has two parents: joint '" +
                                  it->second->name + "' (line " + std::to_string(it->second->line) +
                                  ", from '" + it->second->parent + "') and joint '" + j.name +
                                  "' (line " + std::to_string(j.line) + ", from '" + j.parent +
                                  "')");
    }
  }
  return parent_of;
}

// The links without a parent joint: one, or an error naming them.
std::vector<std::string> Roots(const XmlTree& tree,
                               const std::map<std::string, const XmlJoint*>& parent_of,
                               const std::string& file) {
  std::vector<std::string> roots;
  for (const std::string& link : tree.links) {
    if (!parent_of.count(link)) roots.push_back(link);
  }
  if (roots.size() > 1) {
    std::string names;
    for (size_t i = 0; i < roots.size() && i < 5; ++i) names += (i ? ", '" : "'") + roots[i] + "'";
    throw std::invalid_argument(file + ": " + std::to_string(roots.size()) + " links (" + names +
                                (roots.size() > 5 ? ", ..." : "") +
                                ") have no parent joint; a URDF is a tree with one root link");
  }
  return roots;
}

void CheckNoLoop(const XmlTree& tree, const std::map<std::string, const XmlJoint*>& parent_of,
                 const std::vector<std::string>& roots, const std::string& file) {
  // Every link has at most one parent; a link not reachable from the root lies on a loop (or
  // hangs from one). Walk its parents until a link repeats to name the loop.
  std::map<std::string, std::vector<std::string>> children;
  for (const XmlJoint& j : tree.joints) children[j.parent].push_back(j.child);
  std::set<std::string> reached;
  std::vector<std::string> stack = roots;
  while (!stack.empty()) {
    const std::string link = stack.back();
    stack.pop_back();
    reached.insert(link);
    for (const std::string& c : children[link]) stack.push_back(c);
  }
  for (const std::string& link : tree.links) {
    if (reached.count(link)) continue;
    // path[i + 1] is the parent of path[i]; stop when a parent is already on the path.
    std::vector<std::string> path = {link};
    while (true) {
      const std::string parent = parent_of.at(path.back())->parent;
      const auto start = std::find(path.begin(), path.end(), parent);
      if (start != path.end()) {
        std::string loop = parent;
        for (auto it = path.rbegin(); it.base() != start; ++it) loop += " -> " + *it;
        throw std::invalid_argument(file + ": kinematic loop through links " + loop +
                                    "; a URDF must be a tree");
      }
      path.push_back(parent);
    }
  }
}

}  // namespace

XmlTree CheckUrdfXml(const std::string& xml, const std::string& file) {
  TiXmlDocument doc;
  const TiXmlElement* robot = &ParseUrdfRoot(xml, file, doc);
  XmlTree tree;
  std::map<std::string, int> link_line;
  std::set<std::string> joint_names;
  for (const TiXmlElement* e = robot->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const std::string where = file + ":" + std::to_string(e->Row()) + ": ";
    const std::string tag = e->ValueStr();
    if (tag.rfind("xacro:", 0) == 0) {
      throw std::invalid_argument(where + "<" + tag + "> is a xacro macro; run xacro first");
    }
    if (tag == "link") {
      const std::string name = Attribute(*e, "name");
      if (name.empty()) throw std::invalid_argument(where + "<link> without a name");
      if (!link_line.emplace(name, e->Row()).second) {
        throw std::invalid_argument(where + "link '" + name + "' is defined twice (first on line " +
                                    std::to_string(link_line[name]) + ")");
      }
      tree.links.push_back(name);
    } else if (tag == "joint") {
      tree.joints.push_back(ReadJoint(e, where, joint_names));
    }
  }
  if (tree.links.empty()) throw std::invalid_argument(file + ": the robot has no <link>");
  const std::map<std::string, const XmlJoint*> parent_of = ParentJoints(tree, link_line, file);
  const std::vector<std::string> roots = Roots(tree, parent_of, file);
  CheckNoLoop(tree, parent_of, roots, file);
  if (roots.empty()) throw std::invalid_argument(file + ": no root link");
  tree.root = roots.front();
  return tree;
}

}  // namespace whirl::twin::internal
