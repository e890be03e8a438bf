#include "whirl/prior/detections.h"
#include "whirl/common/file_io.h"
#include "whirl/common/json_lines.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace whirl::prior {
namespace {

using nlohmann::json;

// j[key]; `field` is its full name in messages ("hands[0].state").
const json& Require(const json& j, const std::string& key, const std::string& field,
                    const std::string& where) {
  if (!j.contains(key)) throw std::invalid_argument(where + ": missing field '" + field + "'");
  return j.at(key);
}

double Number(const json& v, const std::string& field, const std::string& where) {
  // JSON has no NaN literal; a writer that emits one produces null or a string.
  if (!v.is_number()) {
    throw std::invalid_argument(where + ": field '" + field + "' is not a finite number");
  }
  return v.get<double>();
}

// An integer; 3.0 is accepted too, because detectors that keep their output in float arrays
// (100DOH's numpy detections) write the state that way.
int Integer(const json& v, const std::string& field, const std::string& where) {
  const double x = Number(v, field, where);
  if (x != std::floor(x) || std::abs(x) > 1e9) {
    throw std::invalid_argument(where + ": field '" + field + "' = " + v.dump() +
                                " is not an integer");
  }
  return static_cast<int>(x);
}

template <size_t N>
std::array<double, N> Numbers(const json& j, const std::string& key, const std::string& field,
                              const std::string& where) {
  const json& arr = Require(j, key, field, where);
  if (!arr.is_array() || arr.size() != N) {
    throw std::invalid_argument(where + ": field '" + field + "' must be a list of " +
                                std::to_string(N) + " numbers");
  }
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    out[i] = Number(arr[i], field + "[" + std::to_string(i) + "]", where);
  }
  return out;
}

std::array<double, 4> Box(const json& j, const std::string& field, const std::string& where) {
  const auto b = Numbers<4>(j, "bbox", field, where);
  if (b[2] < b[0] || b[3] < b[1]) {
    throw std::invalid_argument(where + ": field '" + field + "' = " + j.at("bbox").dump() +
                                " is not [x1, y1, x2, y2] with x1 <= x2 and y1 <= y2");
  }
  return b;
}

double Score(const json& j, const std::string& field, const std::string& where) {
  const double s = Number(Require(j, "score", field, where), field, where);
  if (!(s >= 0.0 && s <= 1.0)) {
    throw std::invalid_argument(where + ": field '" + field + "' = " + std::to_string(s) +
                                " is outside [0, 1]");
  }
  return s;
}

HandDetection ParseHand(const json& h, const std::string& field, const std::string& where) {
  if (!h.is_object())
    throw std::invalid_argument(where + ": field '" + field + "' is not an object");
  HandDetection hand;
  hand.bbox_px = Box(h, field + ".bbox", where);
  hand.score = Score(h, field + ".score", where);
  const int state = Integer(Require(h, "state", field + ".state", where), field + ".state", where);
  if (state < 0 || state > 4) {
    throw std::invalid_argument(where + ": field '" + field + ".state' = " + std::to_string(state) +
                                " is not a 100DOH contact state (0 none, 1 self, 2 other person, "
                                "3 portable object, 4 stationary object)");
  }
  hand.state = static_cast<ContactState>(state);
  const json& side = Require(h, "side", field + ".side", where);
  if (!side.is_string() || (side != "L" && side != "R")) {
    throw std::invalid_argument(where + ": field '" + field + ".side' = " + side.dump() +
                                " is not \"L\" or \"R\"");
  }
  hand.side = side == "L" ? HandSide::kLeft : HandSide::kRight;
  hand.offset = Numbers<3>(h, "offset", field + ".offset", where);
  if (h.contains("wrist_axis_angle") && !h.at("wrist_axis_angle").is_null()) {
    const auto w = Numbers<3>(h, "wrist_axis_angle", field + ".wrist_axis_angle", where);
    hand.wrist_axis_angle_C = Eigen::Vector3d(w[0], w[1], w[2]);
  }
  return hand;
}

DetectionFrame ParseFrame(const json& j, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + ": not a JSON object");
  DetectionFrame f;
  f.frame = Integer(Require(j, "frame", "frame", where), "frame", where);
  if (f.frame < 0) {
    throw std::invalid_argument(where + ": field 'frame' = " + std::to_string(f.frame) +
                                " is negative");
  }
  f.t_s = Number(Require(j, "t", "t", where), "t", where);
  const json& hands = Require(j, "hands", "hands", where);
  if (!hands.is_array()) throw std::invalid_argument(where + ": field 'hands' is not a list");
  for (size_t i = 0; i < hands.size(); ++i) {
    f.hands.push_back(ParseHand(hands[i], "hands[" + std::to_string(i) + "]", where));
  }
  if (j.contains("objects") && !j.at("objects").is_null()) {
    const json& objects = j.at("objects");
    if (!objects.is_array()) throw std::invalid_argument(where + ": field 'objects' is not a list");
    for (size_t i = 0; i < objects.size(); ++i) {
      const std::string field = "objects[" + std::to_string(i) + "]";
      if (!objects[i].is_object()) {
        throw std::invalid_argument(where + ": field '" + field + "' is not an object");
      }
      ObjectDetection o;
      o.bbox_px = Box(objects[i], field + ".bbox", where);
      o.score = Score(objects[i], field + ".score", where);
      f.objects.push_back(o);
    }
  }
  return f;
}

json Array(const double* v, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

bool IsObjectContact(ContactState state) {
  return state == ContactState::kPortableObject || state == ContactState::kStationaryObject;
}

const char* HandSideName(HandSide side) { return side == HandSide::kLeft ? "L" : "R"; }

Eigen::Vector2d HandDetection::CentrePx() const {
  return {0.5 * (bbox_px[0] + bbox_px[2]), 0.5 * (bbox_px[1] + bbox_px[3])};
}

Detections LoadDetectionsJsonl(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": file not found or unreadable");
  return ParseDetectionsJsonl(in, path);
}

Detections ParseDetectionsJsonl(std::istream& in, const std::filesystem::path& path) {
  Detections d;
  d.source = path;
  ForEachJsonLine(in, path.string(), [&](const nlohmann::json& j, const JsonLine& line) {
    const std::string& where = line.where;
    DetectionFrame f = ParseFrame(j, where);
    f.line = line.number;
    if (!d.frames.empty()) {
      const DetectionFrame& prev = d.frames.back();
      if (f.frame <= prev.frame) {
        throw std::invalid_argument(
            where + ": frames out of order: field 'frame' = " + std::to_string(f.frame) +
            " does not follow frame " + std::to_string(prev.frame) + " (line " +
            std::to_string(prev.line) + "); frame indices must increase");
      }
      if (f.t_s < prev.t_s) {
        throw std::invalid_argument(where +
                                    ": frames out of order: field 't' = " + std::to_string(f.t_s) +
                                    " s is before t = " + std::to_string(prev.t_s) +
                                    " s of frame " + std::to_string(prev.frame) + " (line " +
                                    std::to_string(prev.line) + "); t must not decrease");
      }
    }
    d.frames.push_back(std::move(f));
  });
  if (d.frames.empty())
    throw std::invalid_argument(path.string() + ": holds no frames (empty file)");
  return d;
}

std::string DetectionsJsonLine(const DetectionFrame& f) {
  nlohmann::ordered_json j;
  j["frame"] = f.frame;
  j["t"] = f.t_s;
  j["hands"] = nlohmann::ordered_json::array();
  for (const HandDetection& h : f.hands) {
    nlohmann::ordered_json o;
    o["bbox"] = Array(h.bbox_px.data(), 4);
    o["score"] = h.score;
    o["state"] = static_cast<int>(h.state);
    o["side"] = HandSideName(h.side);
    o["offset"] = Array(h.offset.data(), 3);
    if (h.wrist_axis_angle_C) o["wrist_axis_angle"] = Array(h.wrist_axis_angle_C->data(), 3);
    j["hands"].push_back(o);
  }
  j["objects"] = nlohmann::ordered_json::array();
  for (const ObjectDetection& ob : f.objects) {
    j["objects"].push_back({{"bbox", Array(ob.bbox_px.data(), 4)}, {"score", ob.score}});
  }
  return j.dump();
}

void SaveDetectionsJsonl(const Detections& detections, const std::filesystem::path& path) {
  std::string text;
  for (const DetectionFrame& f : detections.frames) text += DetectionsJsonLine(f) + "\n";
  WriteTextFileAtomically(path, text);
}

}  // namespace whirl::prior
