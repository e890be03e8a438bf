#include "plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace whirl::apps {
namespace {

std::string Format(double v) {
  char buf[32];
  if (std::abs(v) < 1e-12) v = 0.0;
  if (std::abs(v) >= 100 || v == std::floor(v)) {
    std::snprintf(buf, sizeof(buf), "%.0f", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.2g", v);
  }
  return buf;
}

double NiceStep(double range) {
  const double raw = range / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10 * mag;
}

}  // namespace

void Chart::Draw(cv::Mat& canvas, const cv::Rect& area) const {
  const cv::Scalar black(30, 30, 30), grey(215, 215, 215);
  const int left = area.x + 60, right = area.x + area.width - 15;
  const int top = area.y + 44, bottom = area.y + area.height - 45;
  const double xr = x_max - x_min > 0 ? x_max - x_min : 1.0;
  const double yr = y_max - y_min > 0 ? y_max - y_min : 1.0;
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(left + (x - x_min) / xr * (right - left)),
                     static_cast<int>(bottom - (y - y_min) / yr * (bottom - top)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(canvas, title, {left, area.y + 20}, font, 0.5, black, 1, cv::LINE_AA);
  // Grid and ticks.
  const double xs = integer_x ? std::max(1.0, std::round(NiceStep(xr))) : NiceStep(xr), ys = NiceStep(yr);
  for (double x = std::ceil(x_min / xs) * xs; x <= x_max + 1e-9; x += xs) {
    cv::line(canvas, px(x, y_min), px(x, y_max), grey, 1);
    cv::putText(canvas, Format(x), px(x, y_min) + cv::Point(-8, 16), font, 0.38, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y_min / ys) * ys; y <= y_max + 1e-9; y += ys) {
    cv::line(canvas, px(x_min, y), px(x_max, y), grey, 1);
    cv::putText(canvas, Format(y), px(x_min, y) + cv::Point(-45, 4), font, 0.38, black, 1, cv::LINE_AA);
  }
  cv::rectangle(canvas, {left, top}, {right, bottom}, black, 1);
  cv::putText(canvas, x_label, {(left + right) / 2 - 40, bottom + 36}, font, 0.42, black, 1, cv::LINE_AA);
  cv::putText(canvas, y_label, {area.x + 4, top - 6}, font, 0.42, black, 1, cv::LINE_AA);
  for (const Rule& r : rules) {
    cv::line(canvas, px(x_min, r.y), px(x_max, r.y), r.colour, 1, cv::LINE_AA);
    cv::putText(canvas, r.label, px(x_min, r.y) + cv::Point(4, -4), font, 0.38, r.colour, 1, cv::LINE_AA);
  }
  const cv::Rect clip(left, top, right - left + 1, bottom - top + 1);
  std::vector<cv::Point> drawn;  // for the legend's placement
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      const cv::Point p = px(s.x[i], s.y[i]);
      drawn.push_back(p);
      if (s.kind == Series::Kind::kLine && i > 0) {
        const cv::Point q = px(s.x[i - 1], s.y[i - 1]);
        for (int k = 1; k < 20; ++k) drawn.push_back(q + (p - q) * (k / 20.0));
      }
      switch (s.kind) {
        case Series::Kind::kPoints:
          if (clip.contains(p)) cv::circle(canvas, p, 2, s.colour, cv::FILLED, cv::LINE_AA);
          break;
        case Series::Kind::kLine:
          if (i > 0) cv::line(canvas, px(s.x[i - 1], s.y[i - 1]), p, s.colour, 2, cv::LINE_AA);
          cv::circle(canvas, p, 3, s.colour, cv::FILLED, cv::LINE_AA);
          break;
        case Series::Kind::kMarkers:
          cv::polylines(canvas, std::vector<cv::Point>{p + cv::Point(0, -6), p + cv::Point(6, 0), p + cv::Point(0, 6),
                                                       p + cv::Point(-6, 0)},
                        true, s.colour, 2, cv::LINE_AA);
          break;
        case Series::Kind::kBars: {
          const double half = 0.35;
          cv::Point a = px(s.x[i] - half, std::max(y_min, 0.0));
          cv::Point b = px(s.x[i] + half, std::min(s.y[i], y_max));
          cv::rectangle(canvas, a, b, s.colour, cv::FILLED);
          break;
        }
      }
    }
  }
  DrawLegend(canvas, clip, drawn);
}

// The legend in the plot's corner that covers the fewest drawn points.
void Chart::DrawLegend(cv::Mat& canvas, const cv::Rect& plot, const std::vector<cv::Point>& drawn) const {
  std::vector<const Series*> labelled;
  for (const Series& s : series) {
    if (!s.label.empty()) labelled.push_back(&s);
  }
  if (labelled.empty()) return;
  int width = 0;
  for (const Series* s : labelled) {
    int baseline = 0;
    width = std::max(width, cv::getTextSize(s->label, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &baseline).width);
  }
  const cv::Size box(width + 24, 16 * static_cast<int>(labelled.size()) + 6);
  const std::vector<cv::Point> corners = {{plot.x + plot.width - box.width - 4, plot.y + 4},
                                          {plot.x + 4, plot.y + 4},
                                          {plot.x + plot.width - box.width - 4, plot.y + plot.height - box.height - 4},
                                          {plot.x + 4, plot.y + plot.height - box.height - 4}};
  cv::Rect best;
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  for (const cv::Point& c : corners) {
    const cv::Rect r(c, box);
    const auto n = static_cast<std::size_t>(
        std::count_if(drawn.begin(), drawn.end(), [&](const cv::Point& p) { return r.contains(p); }));
    if (n < fewest) {
      fewest = n;
      best = r;
    }
  }
  cv::rectangle(canvas, best, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(canvas, best, cv::Scalar(200, 200, 200), 1);
  int y = best.y + 14;
  for (const Series* s : labelled) {
    const cv::Point mark(best.x + 9, y - 4);
    if (s->kind == Series::Kind::kMarkers) {  // a reference in every method's colour: drawn grey here
      cv::polylines(canvas, std::vector<cv::Point>{mark + cv::Point(0, -5), mark + cv::Point(5, 0),
                                                   mark + cv::Point(0, 5), mark + cv::Point(-5, 0)},
                    true, cv::Scalar(90, 90, 90), 2, cv::LINE_AA);
    } else {
      cv::rectangle(canvas, mark - cv::Point(5, 5), mark + cv::Point(5, 5), s->colour, cv::FILLED);
    }
    cv::putText(canvas, s->label, {best.x + 19, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(30, 30, 30), 1,
                cv::LINE_AA);
    y += 16;
  }
}

void WritePng(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw std::runtime_error(path + ": cannot write the PNG");
}

namespace {
// The reference's value of each method for `type` at the last iteration, one hollow marker each in
// the method's colour; the first carries the legend's label.
void AddReference(const ReferenceValues& reference, const std::string& label, const std::vector<std::string>& methods,
                  const std::string& type, int iterations, const cv::Scalar* colours, Chart* chart) {
  bool labelled = false;
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const auto m = reference.find(methods[k]);
    if (m == reference.end()) continue;
    const auto v = m->second.find(type);
    if (v == m->second.end()) continue;
    Series s;
    s.kind = Series::Kind::kMarkers;
    s.colour = colours[k % 5];
    s.x = {static_cast<double>(iterations - 1)};
    s.y = {v->second};
    if (!labelled) s.label = label;
    labelled = true;
    chart->series.push_back(s);
  }
}
}  // namespace

void DrawLearningCurves(const Json& results, const std::vector<std::string>& methods,
                        const std::string& title, int iterations, const std::filesystem::path& path,
                        const ReferenceValues& reference, const std::string& reference_label) {
  const cv::Scalar colours[] = {{200, 80, 30}, {40, 160, 40}, {40, 40, 200}, {150, 60, 150}, {0, 140, 200}};
  std::vector<std::string> types, splits;
  for (const std::string& m : methods) {
    if (!results.contains(m)) continue;
    for (const auto& [type, by_split] : results[m].items()) {
      if (std::find(types.begin(), types.end(), type) == types.end()) types.push_back(type);
      for (const auto& [split, rates] : by_split.items()) {
        if (std::find(splits.begin(), splits.end(), split) == splits.end()) splits.push_back(split);
      }
    }
  }
  std::sort(splits.begin(), splits.end(), [](const std::string& a, const std::string& b) { return a > b; });  // train first
  const int panel_w = 380, panel_h = 280, header = 30;
  const int cols = std::max<int>(1, types.size()), rows = std::max<int>(1, splits.size());
  cv::Mat canvas(header + rows * panel_h, cols * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(canvas, title, {10, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (int r = 0; r < static_cast<int>(splits.size()); ++r) {
    for (int c = 0; c < static_cast<int>(types.size()); ++c) {
      Chart chart;
      chart.title = types[c] + ", " + splits[r] + " instances";
      chart.x_label = "iteration";
      chart.y_label = "success rate";
      chart.x_min = -0.2;
      chart.x_max = iterations - 0.8;
      chart.y_min = 0.0;
      chart.y_max = 1.05;
      chart.integer_x = true;
      int k = 0;
      for (const std::string& m : methods) {
        Series s;
        s.kind = Series::Kind::kLine;
        s.colour = colours[k++ % 5];
        s.label = m;
        if (!results.contains(m) || !results[m].contains(types[c]) || !results[m][types[c]].contains(splits[r])) continue;
        const Json& rates = results[m][types[c]][splits[r]];
        for (std::size_t i = 0; i < rates.size(); ++i) {
          if (rates[i].is_null()) continue;
          s.x.push_back(static_cast<double>(i));
          s.y.push_back(rates[i].get<double>());
        }
        chart.series.push_back(s);
      }
      if (splits[r] == "train") AddReference(reference, reference_label, methods, types[c], iterations, colours, &chart);
      chart.Draw(canvas, cv::Rect(c * panel_w, header + r * panel_h, panel_w, panel_h));
    }
  }
  WritePng(path.string(), canvas);
}

}  // namespace whirl::apps
