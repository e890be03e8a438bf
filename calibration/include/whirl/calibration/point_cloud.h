#pragma once
/// @file whirl's own point cloud (no PCL in the public headers), its crop box and its files: PCD
/// (PCL) or PLY, chosen by the file extension (docs/file-formats.md, "Point clouds (.pcd, .ply)").

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace whirl::calibration {

/// Points p_AQ (m) in the frame named by `frame` ("B" for the robot base, "C" for the camera).
///
/// Organized (height > 1): one point per pixel, row-major, `points[v * width + u]`, with NaN for
/// pixels that have no point. Unorganized (height == 1): `width == points.size()` and every point
/// is finite.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  int width = 0;
  int height = 1;
  std::string frame = "B";
  /// Header comments, one line each without the marker ('#' in PCD, 'comment' in PLY): what a
  /// file says about itself (a scene records its voxel edge here). Saved and loaded.
  std::vector<std::string> comments;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool is_organized() const { return height > 1; }

  /// True when the layout above holds (sizes agree, no infinities, no NaN unless organized, a
  /// frame name); otherwise writes the reason, naming the first bad point, to `why` (when given).
  bool IsValid(std::string* why) const;
};

/// The points inside `box_m` (expressed in the cloud's frame, bounds inclusive). An organized
/// cloud stays organized, with NaN outside the box; an unorganized one keeps the points inside,
/// in order.
PointCloud CropToBox(const PointCloud& cloud, const Eigen::AlignedBox3f& box_m);

/// Writes a binary PCD (`.pcd`) or binary PLY (`.ply`) file of pcl::PointXYZ through a temporary
/// and a rename; organized clouds keep their width and height; `comments` go into the header.
/// Throws std::invalid_argument
/// naming the file for another extension, an invalid cloud or a cloud with no points, and
/// std::runtime_error when the file cannot be written.
void SavePointCloud(const PointCloud& cloud, const std::filesystem::path& path);

/// Reads a `.pcd` or `.ply` file. The files do not record a frame: the caller names it (the lift
/// writes clouds in B); the header's comments fill `comments`. An organized file may hold NaN points; in an unorganized one (a scene)
/// every point must be finite. Throws std::invalid_argument naming the file for another
/// extension, a missing or unreadable file, a cloud with no (finite) points, or non-finite points
/// (how many, and the index of the first).
PointCloud LoadPointCloud(const std::filesystem::path& path, const std::string& frame = "B");

}  // namespace whirl::calibration
