#pragma once
/// @file Parsing a URDF's XML with errors that name the file (and line).

#include <stdexcept>
#include <string>

#include <tinyxml.h>

namespace whirl::twin {

/// Parses `xml` into `doc` and returns its <robot> root element. Throws std::invalid_argument
/// naming `file` (and the line) for malformed XML or another root element.
inline const TiXmlElement& ParseUrdfRoot(const std::string& xml, const std::string& file,
                                         TiXmlDocument& doc) {
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw std::invalid_argument(file + ":" + std::to_string(doc.ErrorRow()) +
                                ": malformed XML: " + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot") {
    throw std::invalid_argument(file + ": not a URDF: the root element must be <robot>");
  }
  return *robot;
}

}  // namespace whirl::twin
