#pragma once
/// @file Reading JSON Lines files (samples.jsonl, detections.jsonl, a calibration dataset's
/// samples.jsonl) with errors that name the file and the line.

#include <functional>
#include <istream>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace whirl {

/// One line of a JSON Lines file: its number (from 1) and "<file>:<line>" for messages.
struct JsonLine {
  int number = 0;
  std::string where;
};

/// Calls f(j, line) for every line of `in` that is not blank, parsed as one JSON value; `file`
/// names the stream in messages. Every error nlohmann's parser or accessors can raise, while
/// parsing (bad syntax, NaN or Infinity, a number out of range such as 1e400) or inside f (a
/// value of the wrong type), becomes std::invalid_argument "<file>:<line>: ...". Exceptions of
/// other kinds thrown by f pass unchanged.
void ForEachJsonLine(std::istream& in, const std::string& file,
                     const std::function<void(const nlohmann::json&, const JsonLine&)>& f);

}  // namespace whirl
