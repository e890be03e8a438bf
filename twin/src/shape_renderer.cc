#include "whirl/twin/shape_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <LinearMath/btConvexHullComputer.h>

#include <opencv2/imgproc.hpp>

namespace whirl::twin {
namespace {

using Eigen::Vector3d;

struct Triangle {
  Vector3d a, b, c;
};

// Triangles of a collision shape in its own frame S.
std::vector<Triangle> Triangulate(const CollisionShape& s) {
  std::vector<Triangle> out;
  switch (s.kind) {
    case CollisionShape::Kind::kBox: {
      const Vector3d h = s.size / 2;
      auto v = [&](int i) {
        return Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
      };
      const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
      for (const auto& f : faces) {
        out.push_back({v(f[0]), v(f[1]), v(f[2])});
        out.push_back({v(f[0]), v(f[2]), v(f[3])});
      }
      break;
    }
    case CollisionShape::Kind::kCylinder: {
      const double r = s.size.x(), h = s.size.y() / 2;
      constexpr int kN = 24;
      for (int i = 0; i < kN; ++i) {
        const double a0 = 2 * M_PI * i / kN, a1 = 2 * M_PI * (i + 1) / kN;
        const Vector3d p0(r * std::cos(a0), r * std::sin(a0), 0), p1(r * std::cos(a1), r * std::sin(a1), 0);
        const Vector3d up(0, 0, h);
        out.push_back({p0 - up, p1 - up, p1 + up});
        out.push_back({p0 - up, p1 + up, p0 + up});
        out.push_back({-up, p1 - up, p0 - up});
        out.push_back({up, p0 + up, p1 + up});
      }
      break;
    }
    case CollisionShape::Kind::kSphere: {
      const double r = s.size.x();
      constexpr int kLat = 10, kLon = 20;
      auto p = [&](int i, int j) {
        const double th = M_PI * i / kLat, ph = 2 * M_PI * j / kLon;
        return Vector3d(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
      };
      for (int i = 0; i < kLat; ++i) {
        for (int j = 0; j < kLon; ++j) {
          out.push_back({p(i, j), p(i + 1, j), p(i + 1, j + 1)});
          out.push_back({p(i, j), p(i + 1, j + 1), p(i, j + 1)});
        }
      }
      break;
    }
    case CollisionShape::Kind::kConvexHull: {
      std::vector<double> coords;
      for (const auto& v : s.hull_vertices) coords.insert(coords.end(), {v.x(), v.y(), v.z()});
      btConvexHullComputer hull;
      hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(s.hull_vertices.size()), 0, 0);
      auto vtx = [&](const btConvexHullComputer::Edge* e) {
        const btVector3& b = hull.vertices[e->getSourceVertex()];
        return Vector3d(b.x(), b.y(), b.z());
      };
      for (int f = 0; f < hull.faces.size(); ++f) {
        const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
        const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace();
        while (e->getNextEdgeOfFace() != first) {
          out.push_back({vtx(first), vtx(e), vtx(e->getNextEdgeOfFace())});
          e = e->getNextEdgeOfFace();
        }
      }
      break;
    }
  }
  return out;
}

// One triangle (in C, in front of the near plane) into the ideal image: the pixels whose centre
// it covers take its depth, label and colour where it is nearer than what is there.
void RasteriseTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                       std::uint16_t label, const cv::Vec3b& col, IdealImage& im) {
  const int IW = im.width, IH = im.height;
  const double fx = im.fx, fy = im.fy;
  const double ua = fx * a.x() / a.z() + im.cx, va = fy * a.y() / a.z() + im.cy;
  const double ub = fx * b.x() / b.z() + im.cx, vb = fy * b.y() / b.z() + im.cy;
  const double uc = fx * c.x() / c.z() + im.cx, vc = fy * c.y() / c.z() + im.cy;
  const double area = (ub - ua) * (vc - va) - (vb - va) * (uc - ua);
  if (std::abs(area) < 1e-12) return;
  const int u0 = std::max(0, static_cast<int>(std::floor(std::min({ua, ub, uc}))));
  const int u1 = std::min(IW - 1, static_cast<int>(std::ceil(std::max({ua, ub, uc}))));
  const int v0 = std::max(0, static_cast<int>(std::floor(std::min({va, vb, vc}))));
  const int v1 = std::min(IH - 1, static_cast<int>(std::ceil(std::max({va, vb, vc}))));
  const double inv_area = 1.0 / area;
  const double iza = 1.0 / a.z(), izb = 1.0 / b.z(), izc = 1.0 / c.z();
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const double w0 = ((ub - u) * (vc - v) - (vb - v) * (uc - u)) * inv_area;
      const double w1 = ((uc - u) * (va - v) - (vc - v) * (ua - u)) * inv_area;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      // 1/z is affine in screen space: perspective-correct depth.
      const float z = static_cast<float>(1.0 / (w0 * iza + w1 * izb + w2 * izc));
      const int i = v * IW + u;
      if (z < im.z_m[i]) {
        im.z_m[i] = z;
        im.label[i] = label;
        im.colour_bgr[i] = col;
      }
    }
  }
}

}  // namespace

ShapeRenderer::ShapeRenderer(const calibration::CameraModel& camera, const Pose& X_WC)
    : camera_(camera), X_WC_(X_WC) {
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument("shape renderer: " + why);
  const int W = camera.width_px, H = camera.height_px;
  std::vector<Eigen::Vector2d> xy(static_cast<size_t>(W) * H);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const auto n = camera.PixelToNormalized(Eigen::Vector2d(u, v));
      xy[v * W + u] = n.value_or(Eigen::Vector2d(NAN, NAN));
      if (!n) continue;
      xmin = std::min(xmin, n->x());
      xmax = std::max(xmax, n->x());
      ymin = std::min(ymin, n->y());
      ymax = std::max(ymax, n->y());
    }
  }
  if (xmin > xmax) throw std::invalid_argument("shape renderer: the lens model inverts nowhere");
  ideal_cx_ = -xmin * camera.fx_px + 1.0;
  ideal_cy_ = -ymin * camera.fy_px + 1.0;
  ideal_width_ = static_cast<int>(std::ceil((xmax - xmin) * camera.fx_px)) + 3;
  ideal_height_ = static_cast<int>(std::ceil((ymax - ymin) * camera.fy_px)) + 3;
  source_index_.assign(xy.size(), -1);
  map_x_ = cv::Mat(H, W, CV_32FC1, cv::Scalar(-1));
  map_y_ = cv::Mat(H, W, CV_32FC1, cv::Scalar(-1));
  for (size_t i = 0; i < xy.size(); ++i) {
    if (!xy[i].allFinite()) continue;
    map_x_.at<float>(static_cast<int>(i / W), static_cast<int>(i % W)) = static_cast<float>(camera.fx_px * xy[i].x() + ideal_cx_);
    map_y_.at<float>(static_cast<int>(i / W), static_cast<int>(i % W)) = static_cast<float>(camera.fy_px * xy[i].y() + ideal_cy_);
    const int ix = static_cast<int>(std::lround(camera.fx_px * xy[i].x() + ideal_cx_));
    const int iy = static_cast<int>(std::lround(camera.fy_px * xy[i].y() + ideal_cy_));
    if (ix >= 0 && iy >= 0 && ix < ideal_width_ && iy < ideal_height_) source_index_[i] = iy * ideal_width_ + ix;
  }
}

IdealImage ShapeRenderer::Rasterise(const std::vector<RenderShape>& shapes,
                                    const std::vector<std::uint16_t>& hidden_labels,
                                    const Eigen::Vector3d& light) const {
  IdealImage im;
  im.width = ideal_width_;
  im.height = ideal_height_;
  im.fx = camera_.fx_px;
  im.fy = camera_.fy_px;
  im.cx = ideal_cx_;
  im.cy = ideal_cy_;
  const size_t n_px = static_cast<size_t>(im.width) * im.height;
  im.z_m.assign(n_px, std::numeric_limits<float>::infinity());
  im.label.assign(n_px, 0);
  im.colour_bgr.assign(n_px, cv::Vec3b(205, 215, 225));  // a pale wall beyond
  const Pose X_CW = X_WC_.inverse();
  const Vector3d light_W = light.normalized();
  constexpr double kNear = kNearM;
  for (const RenderShape& rs : shapes) {
    if (std::find(hidden_labels.begin(), hidden_labels.end(), rs.label) != hidden_labels.end()) {
      continue;
    }
    const Pose X_CS = X_CW * rs.X_WL * rs.shape.X_LS;
    const Pose X_WS = rs.X_WL * rs.shape.X_LS;
    for (const Triangle& t : Triangulate(rs.shape)) {
      Vector3d n_W = X_WS.linear() * (t.b - t.a).cross(t.c - t.a);
      if (n_W.norm() < 1e-15) continue;
      n_W.normalize();
      const double shade = 0.35 + 0.65 * std::abs(n_W.dot(light_W));
      const cv::Vec3b col(cv::saturate_cast<uchar>(rs.colour_bgr[0] * shade),
                          cv::saturate_cast<uchar>(rs.colour_bgr[1] * shade),
                          cv::saturate_cast<uchar>(rs.colour_bgr[2] * shade));
      // Clip against the near plane z = kNear (Sutherland-Hodgman, one plane): a polygon of up
      // to four vertices, drawn as a fan.
      const Vector3d in[3] = {X_CS * t.a, X_CS * t.b, X_CS * t.c};
      Vector3d poly[4];
      int n = 0;
      for (int k = 0; k < 3; ++k) {
        const Vector3d& p = in[k];
        const Vector3d& q = in[(k + 1) % 3];
        const bool p_in = p.z() >= kNear, q_in = q.z() >= kNear;
        if (p_in) poly[n++] = p;
        if (p_in != q_in) poly[n++] = p + (q - p) * ((kNear - p.z()) / (q.z() - p.z()));
      }
      for (int k = 1; k + 1 < n; ++k) {
        RasteriseTriangle(poly[0], poly[k], poly[k + 1], rs.label, col, im);
      }
    }
  }

  return im;
}

cv::Mat ShapeRenderer::Labels(const IdealImage& ideal) const {
  const int W = camera_.width_px, H = camera_.height_px;
  cv::Mat label = cv::Mat::zeros(H, W, CV_16UC1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int s = SourceIndex(u, v);
      if (s >= 0) label.at<std::uint16_t>(v, u) = ideal.label[s];
    }
  }
  return label;
}

cv::Mat ShapeRenderer::Colour(const IdealImage& ideal) const {
  // cv::Mat over the buffer without copying; remap only reads it.
  const cv::Mat image(ideal.height, ideal.width, CV_8UC3,
                      const_cast<cv::Vec3b*>(ideal.colour_bgr.data()));
  cv::Mat out;
  cv::remap(image, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  return out;
}

std::vector<RenderShape> ShapesOf(const RobotModel& model, const Eigen::VectorXd& q, const Pose& X_WB,
                                  std::uint16_t label, const cv::Vec3b& colour_bgr) {
  std::vector<RenderShape> out;
  const auto X_BL = model.ForwardKinematics(q);
  for (size_t l = 0; l < model.links().size(); ++l) {
    for (const CollisionShape& s : model.links()[l].collisions) out.push_back({s, X_WB * X_BL[l], label, colour_bgr});
  }
  return out;
}

calibration::CameraModel ScaledCamera(const calibration::CameraModel& camera, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("camera scale must be > 0, got " + std::to_string(scale));
  }
  calibration::CameraModel scaled = camera;
  scaled.width_px = static_cast<int>(std::lround(camera.width_px * scale));
  scaled.height_px = static_cast<int>(std::lround(camera.height_px * scale));
  if (scaled.width_px < 8 || scaled.height_px < 8) {
    throw std::invalid_argument("camera scale " + std::to_string(scale) + " leaves " +
                                std::to_string(scaled.width_px) + "x" +
                                std::to_string(scaled.height_px) + " px (at least 8x8 needed)");
  }
  // Scale the actual ratio of the rounded sizes, so that the image's edges stay where they were.
  const double sx = static_cast<double>(scaled.width_px) / camera.width_px;
  const double sy = static_cast<double>(scaled.height_px) / camera.height_px;
  scaled.fx_px = camera.fx_px * sx;
  scaled.fy_px = camera.fy_px * sy;
  scaled.cx_px = (camera.cx_px + 0.5) * sx - 0.5;
  scaled.cy_px = (camera.cy_px + 0.5) * sy - 0.5;
  return scaled;
}

}  // namespace whirl::twin
