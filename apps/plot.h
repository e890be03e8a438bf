#pragma once
// Small PNG charts for people (residual plots, learning curves), drawn with OpenCV.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

namespace whirl::apps {

struct Series {
  std::vector<double> x, y;
  cv::Scalar colour{200, 80, 30};
  std::string label;
  /// kMarkers: hollow diamonds (a reference's values, e.g. the paper's, beside the measured ones).
  enum class Kind { kPoints, kLine, kBars, kMarkers } kind = Kind::kPoints;
};

/// One chart with axes, ticks, a title and a legend, drawn into `canvas` inside `area`.
struct Chart {
  std::string title, x_label, y_label;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<Series> series;
  /// Horizontal reference lines (value, colour, label).
  struct Rule {
    double y;
    cv::Scalar colour;
    std::string label;
  };
  std::vector<Rule> rules;
  /// Ticks on whole numbers of x only (iterations).
  bool integer_x = false;

  /// Draws the chart; the legend goes in the corner of the plot that covers the fewest drawn
  /// points (lines sampled along their length).
  void Draw(cv::Mat& canvas, const cv::Rect& area) const;

 private:
  void DrawLegend(cv::Mat& canvas, const cv::Rect& plot, const std::vector<cv::Point>& drawn) const;
};

/// Writes a PNG; throws std::runtime_error naming the file when it cannot.
void WritePng(const std::string& path, const cv::Mat& image);

/// results.json as the commands write it.
using Json = nlohmann::ordered_json;

/// A PNG of results.json's rates: a panel per task type (columns) and split (rows), a line per
/// method. Throws std::runtime_error naming the file when it cannot be written.
/// `reference`, when given: method -> type -> a value drawn at the last iteration of the train
/// panels as a hollow marker in the method's colour (the paper's Table 1), labelled `reference_label`.
using ReferenceValues = std::map<std::string, std::map<std::string, double>>;
void DrawLearningCurves(const Json& results, const std::vector<std::string>& methods,
                        const std::string& title, int iterations, const std::filesystem::path& path,
                        const ReferenceValues& reference = {}, const std::string& reference_label = "");

}  // namespace whirl::apps
