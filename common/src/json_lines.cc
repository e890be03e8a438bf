#include "whirl/common/json_lines.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace whirl {

void ForEachJsonLine(std::istream& in, const std::string& file,
                     const std::function<void(const nlohmann::json&, const JsonLine&)>& f) {
  std::string text;
  JsonLine line;
  while (std::getline(in, text)) {
    ++line.number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    line.where = file + ":" + std::to_string(line.number);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::out_of_range& e) {
      throw std::invalid_argument(line.where + ": a number out of range (" + std::string(e.what()) + ")");
    } catch (const nlohmann::json::exception& e) {
      if (text.find("NaN") != std::string::npos || text.find("Infinity") != std::string::npos) {
        throw std::invalid_argument(line.where + ": holds NaN or Infinity, which is not valid JSON");
      }
      throw std::invalid_argument(line.where + ": invalid JSON (" + std::string(e.what()) + ")");
    }
    try {
      f(j, line);
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(line.where + ": " + std::string(e.what()));
    }
  }
}

}  // namespace whirl
