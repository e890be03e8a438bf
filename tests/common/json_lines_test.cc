#include "whirl/common/json_lines.h"

#include <sstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace whirl {
namespace {

std::string ErrorOf(const std::string& text) {
  std::istringstream in(text);
  try {
    ForEachJsonLine(in, "s.jsonl", [](const nlohmann::json& j, const JsonLine&) { (void)j.at("x").get<double>(); });
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(JsonLinesTest, VisitsEveryLineThatIsNotBlank) {
  std::istringstream in("{\"x\": 1}\n\n  \r\n{\"x\": 2}\n");
  std::vector<int> lines;
  std::vector<double> xs;
  ForEachJsonLine(in, "s.jsonl", [&](const nlohmann::json& j, const JsonLine& line) {
    lines.push_back(line.number);
    xs.push_back(j.at("x").get<double>());
    EXPECT_EQ(line.where, "s.jsonl:" + std::to_string(line.number));
  });
  EXPECT_EQ(lines, (std::vector<int>{1, 4}));
  EXPECT_EQ(xs, (std::vector<double>{1, 2}));
}

// Every failure is a std::invalid_argument naming the file and the line; before, 1e400 escaped
// as nlohmann's bare out_of_range.
TEST(JsonLinesTest, ErrorsNameTheFileAndLine) {
  EXPECT_EQ(ErrorOf("{\"x\": 1}\n{\"x\": 1e400}\n").rfind("s.jsonl:2: a number out of range", 0), 0u);
  EXPECT_EQ(ErrorOf("{\"x\": 1,}\n").rfind("s.jsonl:1: invalid JSON", 0), 0u);
  EXPECT_EQ(ErrorOf("{\"x\": NaN}\n").rfind("s.jsonl:1: holds NaN or Infinity", 0), 0u);
  EXPECT_EQ(ErrorOf("{\"x\": \"one\"}\n").rfind("s.jsonl:1: ", 0), 0u);  // a type error inside f
  EXPECT_EQ(ErrorOf("{\"y\": 1}\n").rfind("s.jsonl:1: ", 0), 0u);        // a missing key through at()
  EXPECT_EQ(ErrorOf("{\"x\": 1}\n"), "");
}

TEST(JsonLinesTest, OtherExceptionsPassUnchanged) {
  std::istringstream in("{}\n");
  EXPECT_THROW(ForEachJsonLine(in, "s.jsonl", [](const nlohmann::json&, const JsonLine&) { throw std::runtime_error("mine"); }),
               std::runtime_error);
}

}  // namespace
}  // namespace whirl
