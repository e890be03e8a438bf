#include "twin_pictures.h"

#include <algorithm>
#include <filesystem>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "plot.h"

namespace whirl::apps {
namespace {

using Eigen::Vector3d;

// Points outlining a collision shape, in its link frame.
std::vector<Vector3d> Outline(const twin::CollisionShape& s) {
  std::vector<Vector3d> p_S;
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox:
      for (int i = 0; i < 8; ++i) {
        p_S.emplace_back((i & 1 ? 0.5 : -0.5) * s.size.x(), (i & 2 ? 0.5 : -0.5) * s.size.y(),
                         (i & 4 ? 0.5 : -0.5) * s.size.z());
      }
      break;
    case twin::CollisionShape::Kind::kCylinder:
      for (int i = 0; i < 16; ++i) {
        const double a = i * M_PI / 8;
        for (double z : {-0.5, 0.5}) p_S.emplace_back(s.size.x() * std::cos(a), s.size.x() * std::sin(a), z * s.size.y());
      }
      break;
    case twin::CollisionShape::Kind::kSphere:
      for (int i = 0; i < 16; ++i) {
        const double a = i * M_PI / 8;
        const double r = s.size.x();
        p_S.emplace_back(r * std::cos(a), r * std::sin(a), 0);
        p_S.emplace_back(r * std::cos(a), 0, r * std::sin(a));
        p_S.emplace_back(0, r * std::cos(a), r * std::sin(a));
      }
      break;
    case twin::CollisionShape::Kind::kConvexHull:
      p_S = s.hull_vertices;
      break;
  }
  std::vector<Vector3d> p_L;
  for (const auto& p : p_S) p_L.push_back(s.X_LS * p);
  return p_L;
}

// Fills the 2-D convex hull of a shape's outline projected by `to_px`.
void FillShape(cv::Mat& canvas, const std::vector<Vector3d>& points_B,
               const std::function<std::optional<cv::Point2f>(const Vector3d&)>& to_px,
               const cv::Scalar& fill, const cv::Scalar& edge) {
  std::vector<cv::Point2f> px;
  for (const auto& p : points_B) {
    if (auto q = to_px(p)) px.push_back(*q);
  }
  if (px.size() < 3) return;
  std::vector<cv::Point2f> hull;
  cv::convexHull(px, hull);
  std::vector<cv::Point> poly(hull.begin(), hull.end());
  cv::Mat layer = canvas.clone();
  cv::fillConvexPoly(layer, poly, fill, cv::LINE_AA);
  cv::addWeighted(layer, 0.55, canvas, 0.45, 0, canvas);
  cv::polylines(canvas, poly, true, edge, 1, cv::LINE_AA);
}

void DrawRobot(cv::Mat& canvas, const twin::RobotModel& robot, const Eigen::VectorXd& q,
               const std::function<std::optional<cv::Point2f>(const Vector3d&)>& to_px,
               const cv::Scalar& fill, const cv::Scalar& edge) {
  const auto X_BL = robot.ForwardKinematics(q);
  for (size_t l = 0; l < robot.links().size(); ++l) {
    for (const auto& s : robot.links()[l].collisions) {
      std::vector<Vector3d> p_B;
      for (const auto& p : Outline(s)) p_B.push_back(X_BL[l] * p);
      FillShape(canvas, p_B, to_px, fill, edge);
    }
  }
}

void Label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45,
           cv::Scalar colour = cv::Scalar(30, 30, 30)) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Scalar VerdictColour(const std::string& reason) {
  if (reason == "ok") return {60, 170, 40};
  if (reason == "scene_collision") return {40, 40, 220};
  if (reason == "self_collision") return {0, 140, 255};
  if (reason == "joint_limit") return {180, 60, 160};
  if (reason == "velocity") return {160, 120, 0};
  if (reason == "workspace") return {120, 120, 120};
  return {60, 60, 60};  // ik
}

void DrawRobotPicture(const twin::RobotModel& robot, const Eigen::VectorXd& q, const std::string& path) {
  cv::Mat canvas(520, 1040, CV_8UC3, cv::Scalar(255, 255, 255));
  // Left: side view from +x (y to the left, z up); right: top view (x up, y to the left).
  const double scale = 300.0;  // px per m
  auto side = [&](const Vector3d& p) -> std::optional<cv::Point2f> {
    return cv::Point2f(static_cast<float>(260 - scale * p.y()), static_cast<float>(480 - scale * p.z()));
  };
  auto top = [&](const Vector3d& p) -> std::optional<cv::Point2f> {
    return cv::Point2f(static_cast<float>(780 - scale * p.y()), static_cast<float>(300 - scale * p.x()));
  };
  cv::line(canvas, {0, 480}, {520, 480}, cv::Scalar(150, 150, 150), 1);
  DrawRobot(canvas, robot, q, side, cv::Scalar(230, 180, 120), cv::Scalar(120, 80, 40));
  DrawRobot(canvas, robot, q, top, cv::Scalar(230, 180, 120), cv::Scalar(120, 80, 40));
  cv::line(canvas, {520, 0}, {520, 520}, cv::Scalar(200, 200, 200), 1);
  Label(canvas, robot.name() + ": side view from behind (-x of B): y to the left, z up", {10, 20});
  Label(canvas, "top view (x up, y to the left); 1 m = 300 px", {530, 20});
  WritePng(path, canvas);
}

std::vector<std::string> DrawDryRunPictures(const twin::RobotModel& robot, const Eigen::VectorXd& q0,
                                            const twin::Scene& scene,
                                            const std::vector<twin::Trajectory>& trajectories,
                                            const std::vector<twin::Verdict>& verdicts,
                                            const std::optional<DryRunCamera>& camera,
                                            const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> written;
  // ---- top-down view ----
  {
    Eigen::AlignedBox3d box(Vector3d(-0.5, -1.2, 0), Vector3d(0.5, 0.5, 1));
    for (const auto& t : trajectories) {
      for (const auto& s : t.steps) box.extend(s.p_BG);
    }
    for (const auto& p : scene.obstacles()) {
      if ((p - box.center()).norm() < 3.0) box.extend(p);
    }
    const int W = 900, H = 900;
    const double span = std::max(box.sizes().x(), box.sizes().y()) + 0.2;
    const double scale = (W - 80) / span;
    const Vector3d c = box.center();
    auto to_px = [&](const Vector3d& p) -> std::optional<cv::Point2f> {
      // x of B up, y of B to the left.
      return cv::Point2f(static_cast<float>(W / 2 - scale * (p.y() - c.y())),
                         static_cast<float>(H / 2 - scale * (p.x() - c.x())));
    };
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    // Scene points, darker when higher.
    for (const auto& p : scene.obstacles()) {
      const int g = std::clamp(static_cast<int>(220 - 100 * p.z()), 60, 220);
      cv::circle(img, *to_px(p), 1, cv::Scalar(g, g, g), cv::FILLED);
    }
    DrawRobot(img, robot, q0, to_px, cv::Scalar(230, 180, 120), cv::Scalar(120, 80, 40));
    for (size_t i = 0; i < trajectories.size(); ++i) {
      const cv::Scalar colour = VerdictColour(verdicts[i].reason);
      const auto& steps = trajectories[i].steps;
      for (size_t k = 1; k < steps.size(); ++k) {
        cv::line(img, *to_px(steps[k - 1].p_BG), *to_px(steps[k].p_BG), colour, 1, cv::LINE_AA);
      }
      cv::circle(img, *to_px(trajectories[i].w_interaction), 3, colour, cv::FILLED, cv::LINE_AA);
      if (verdicts[i].obstacle_B) cv::drawMarker(img, *to_px(*verdicts[i].obstacle_B), colour, cv::MARKER_TILTED_CROSS, 8, 2);
    }
    Label(img, "dry-run, top view: x of B up, y to the left; grasp-centre paths by verdict, dots = w_interaction", {10, 20});
    int y = 40;
    for (const char* r : {"ok", "scene_collision", "self_collision", "joint_limit", "velocity", "workspace", "ik"}) {
      const int n = static_cast<int>(std::count_if(verdicts.begin(), verdicts.end(), [&](const auto& v) { return v.reason == r; }));
      if (n == 0) continue;
      cv::rectangle(img, {10, y - 9}, {22, y + 1}, VerdictColour(r), cv::FILLED);
      Label(img, std::string(r) + " (" + std::to_string(n) + ")", {28, y});
      y += 18;
    }
    const std::string path = (std::filesystem::path(dir) / "dry_run_top.png").string();
    WritePng(path, img);
    written.push_back(path);
  }
  // ---- camera view ----
  if (camera) {
    cv::Mat img = camera->image.clone();
    const Eigen::Isometry3d X_CB = camera->X_BC.inverse();
    auto to_px = [&](const Vector3d& p_B) -> std::optional<cv::Point2f> {
      const auto uv = camera->camera.Project(X_CB * p_B);
      if (!uv) return std::nullopt;
      return cv::Point2f(static_cast<float>(uv->x()), static_cast<float>(uv->y()));
    };
    for (const auto& p : scene.obstacles()) {
      if (auto q = to_px(p)) cv::circle(img, *q, 1, cv::Scalar(200, 200, 0), cv::FILLED);
    }
    DrawRobot(img, robot, q0, to_px, cv::Scalar(230, 180, 120), cv::Scalar(120, 80, 40));
    for (size_t i = 0; i < trajectories.size(); ++i) {
      const cv::Scalar colour = VerdictColour(verdicts[i].reason);
      const auto& steps = trajectories[i].steps;
      for (size_t k = 1; k < steps.size(); ++k) {
        auto a = to_px(steps[k - 1].p_BG), b = to_px(steps[k].p_BG);
        if (a && b) cv::line(img, *a, *b, colour, 1, cv::LINE_AA);
      }
    }
    // The robot at the first accepted sample's contact (a key pose).
    for (size_t i = 0; i < trajectories.size(); ++i) {
      if (!verdicts[i].ok) continue;
      for (const auto& s : trajectories[i].steps) {
        if (s.segment == twin::Segment::kInteraction) {
          DrawRobot(img, robot, s.q, to_px, cv::Scalar(120, 220, 120), cv::Scalar(40, 120, 40));
          break;
        }
      }
      break;
    }
    Label(img, "dry-run through the calibration: scene (cyan), robot at start (blue) and contact (green)", {8, 18}, 0.42, cv::Scalar(255, 255, 255));
    const std::string path = (std::filesystem::path(dir) / "dry_run_camera.png").string();
    WritePng(path, img);
    written.push_back(path);
  }
  return written;
}

}  // namespace whirl::apps
