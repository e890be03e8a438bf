#include "whirl/twin/rgbd_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <LinearMath/btConvexHullComputer.h>

#include <opencv2/imgproc.hpp>

#include "whirl/calibration/synthetic_dataset.h"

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

}  // namespace

SimulatedRgbdCamera::SimulatedRgbdCamera(const calibration::CameraModel& camera, const Pose& X_WC)
    : camera_(camera), X_WC_(X_WC) {
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument("simulated camera: " + why);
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
  if (xmin > xmax) throw std::invalid_argument("simulated camera: the lens model inverts nowhere");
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

RgbdFrame SimulatedRgbdCamera::Render(const std::vector<RenderShape>& shapes,
                                      const std::vector<RenderTag>& tags,
                                      const RgbdOptions& options) const {
  const int IW = ideal_width_, IH = ideal_height_;
  const double fx = camera_.fx_px, fy = camera_.fy_px;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> zbuf(static_cast<size_t>(IW) * IH, kInf);
  std::vector<std::uint16_t> lbuf(zbuf.size(), 0);
  std::vector<cv::Vec3b> cbuf(zbuf.size(), cv::Vec3b(205, 215, 225));  // a pale wall beyond
  const Pose X_CW = X_WC_.inverse();
  const Vector3d light_W = options.light_W.normalized();
  constexpr double kNear = 0.02;

  auto RasteriseTriangle = [&](const Vector3d& a, const Vector3d& b, const Vector3d& c,
                               std::uint16_t label, const cv::Vec3b& col, std::vector<float>& zb,
                               std::vector<std::uint16_t>& lb, std::vector<cv::Vec3b>& cb) {
    const double ua = fx * a.x() / a.z() + ideal_cx_, va = fy * a.y() / a.z() + ideal_cy_;
    const double ub = fx * b.x() / b.z() + ideal_cx_, vb = fy * b.y() / b.z() + ideal_cy_;
    const double uc = fx * c.x() / c.z() + ideal_cx_, vc = fy * c.y() / c.z() + ideal_cy_;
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
        if (z < zb[i]) {
          zb[i] = z;
          lb[i] = label;
          cb[i] = col;
        }
      }
    }
  };

  for (const RenderShape& rs : shapes) {
    if (std::find(options.hidden_labels.begin(), options.hidden_labels.end(), rs.label) != options.hidden_labels.end()) {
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
        RasteriseTriangle(poly[0], poly[k], poly[k + 1], rs.label, col, zbuf, lbuf, cbuf);
      }
    }
  }

  // Tags: every ideal pixel whose ray meets the tag's plane inside the printed tag, in front of
  // (or on, within 5 mm) what is already drawn.
  for (const RenderTag& tag : tags) {
    if (std::find(options.hidden_labels.begin(), options.hidden_labels.end(), tag.label) != options.hidden_labels.end()) {
      continue;
    }
    const calibration::TagBitmap bm = calibration::MakeTagBitmap(tag.family, tag.id);
    const double cell = tag.size_m / bm.border_cells;
    const double half = 0.5 * bm.total_cells * cell;
    const Pose X_CT = X_CW * tag.X_WT;
    const Pose X_TC = X_CT.inverse();
    const Vector3d n_C = X_CT.linear().col(2);
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    bool visible = true;
    for (double sx : {-half, half}) {
      for (double sy : {-half, half}) {
        const Vector3d p = X_CT * Vector3d(sx, sy, 0);
        if (p.z() < kNear) visible = false;
        umin = std::min(umin, fx * p.x() / p.z() + ideal_cx_);
        umax = std::max(umax, fx * p.x() / p.z() + ideal_cx_);
        vmin = std::min(vmin, fy * p.y() / p.z() + ideal_cy_);
        vmax = std::max(vmax, fy * p.y() / p.z() + ideal_cy_);
      }
    }
    if (!visible) continue;
    for (int v = std::max(0, static_cast<int>(vmin)); v <= std::min(IH - 1, static_cast<int>(vmax) + 1); ++v) {
      for (int u = std::max(0, static_cast<int>(umin)); u <= std::min(IW - 1, static_cast<int>(umax) + 1); ++u) {
        const Vector3d ray((u - ideal_cx_) / fx, (v - ideal_cy_) / fy, 1.0);
        const double denom = n_C.dot(ray);
        if (std::abs(denom) < 1e-9) continue;
        const double z = n_C.dot(X_CT.translation()) / denom;
        const int i = v * IW + u;
        if (z < kNear || z > zbuf[i] + 0.005) continue;
        // 4x4 supersampling of the printed cells: anti-aliased edges, as a real lens gives.
        double sum = 0;
        int inside = 0;
        for (int sy = 0; sy < 4; ++sy) {
          for (int sx = 0; sx < 4; ++sx) {
            const Vector3d r((u - 0.375 + 0.25 * sx - ideal_cx_) / fx, (v - 0.375 + 0.25 * sy - ideal_cy_) / fy, 1.0);
            const Vector3d p_T = X_TC * ((n_C.dot(X_CT.translation()) / n_C.dot(r)) * r);
            const int col = static_cast<int>(std::floor((p_T.x() + half) / cell));
            const int row = static_cast<int>(std::floor((p_T.y() + half) / cell));
            if (col < 0 || row < 0 || col >= bm.total_cells || row >= bm.total_cells) {
              sum += 0.299 * cbuf[i][2] + 0.587 * cbuf[i][1] + 0.114 * cbuf[i][0];  // what is behind
              continue;
            }
            sum += bm.px[row * bm.total_cells + col] > 127 ? 235.0 : 25.0;
            ++inside;
          }
        }
        if (inside == 0) continue;
        const uchar g = cv::saturate_cast<uchar>(sum / 16.0);
        if (inside >= 8) {
          zbuf[i] = static_cast<float>(std::min<double>(zbuf[i], z));
          lbuf[i] = tag.label;
        }
        cbuf[i] = cv::Vec3b(g, g, g);
      }
    }
  }

  // Through the lens, then the sensors.
  const int W = camera_.width_px, H = camera_.height_px;
  RgbdFrame out;
  out.depth_mm = cv::Mat::zeros(H, W, CV_16UC1);
  out.label = cv::Mat::zeros(H, W, CV_16UC1);
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + 3);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int band = options.invalid_band_px_at_640 * W / 640;
  // Colour: bilinear through the lens (sub-pixel edges survive), then sensor noise.
  const cv::Mat ideal(IH, IW, CV_8UC3, cbuf.data());
  cv::remap(ideal, out.colour_bgr, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  if (options.colour_noise_dn > 0) {
    cv::Mat noise(H, W, CV_32FC1);
    cv::RNG noise_rng(options.seed * 0xD1B54A32D192ED03ULL + 11);
    noise_rng.fill(noise, cv::RNG::NORMAL, 0.0, options.colour_noise_dn);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        cv::Vec3b& c = out.colour_bgr.at<cv::Vec3b>(v, u);
        for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(c[k] + noise.at<float>(v, u));
      }
    }
  }
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int s = source_index_[v * W + u];
      if (s < 0) continue;
      out.label.at<std::uint16_t>(v, u) = lbuf[s];
      double z = zbuf[s];
      if (!std::isfinite(z)) continue;
      if (options.depth_noise) {
        if (u < band || U(rng) < options.dropout_fraction) continue;
        z += options.noise.SigmaM(z, camera_.fx_px) * N(rng);
      }
      if (z < options.min_depth_m || z > options.max_depth_m) continue;
      out.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z * 1000.0));
    }
  }
  if (options.colour_blur_px > 0) {
    cv::GaussianBlur(out.colour_bgr, out.colour_bgr, cv::Size(0, 0), options.colour_blur_px);
  }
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

}  // namespace whirl::twin
