// The definitions of point_cloud.h: the cloud's invariants, the crop box, and PCD / PLY files
// through PCL.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "whirl/calibration/point_cloud.h"

namespace whirl::calibration {
namespace {

enum class CloudFormat { kPcd, kPly };

CloudFormat FormatOf(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  throw std::invalid_argument(path.string() + ": unknown point cloud extension '" +
                              path.extension().string() + "' (expected .pcd or .ply)");
}

std::size_t CountFinite(const std::vector<Eigen::Vector3f>& points) {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); }));
}

// The header's comment lines, with their markers: PCD lines starting with '#' before DATA; PLY
// "comment" lines before end_header. Reads at most 64 KiB.
std::vector<std::string> ReadHeaderComments(const std::filesystem::path& path, CloudFormat format) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> out;
  std::string line;
  std::size_t read = 0;
  while (read < 65536 && std::getline(in, line)) {
    read += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (format == CloudFormat::kPcd) {
      if (line.rfind("DATA", 0) == 0) break;
      if (line.rfind("#", 0) == 0 && line.rfind("# .PCD", 0) != 0) {
        const std::size_t text = line.find_first_not_of(' ', 1);
        out.push_back(text == std::string::npos ? "" : line.substr(text));
      }
    } else {
      if (line.rfind("end_header", 0) == 0) break;
      if (line.rfind("comment ", 0) == 0 && line != "comment PCL generated") out.push_back(line.substr(8));
    }
  }
  return out;
}

// Inserts the comment lines into the header of a file PCL wrote: after the first line of a PCD
// (its "# .PCD" banner), after "format" in a PLY.
void InsertHeaderComments(const std::filesystem::path& path, CloudFormat format,
                          const std::vector<std::string>& comments) {
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::size_t at = bytes.find('\n');
  if (format == CloudFormat::kPly && at != std::string::npos) at = bytes.find('\n', at + 1);
  if (at == std::string::npos) throw std::runtime_error(path.string() + ": the written header has no line end");
  std::string lines;
  for (const std::string& c : comments) {
    if (c.find('\n') != std::string::npos || c.find('\r') != std::string::npos) {
      throw std::invalid_argument("point cloud comment '" + c + "' holds a line break");
    }
    lines += (format == CloudFormat::kPcd ? "# " : "comment ") + c + "\n";
  }
  bytes.insert(at + 1, lines);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path.string() + ": cannot write the header comments");
}

}  // namespace

bool PointCloud::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (frame.empty()) return fail("frame is empty");
  if (width < 0 || height < 1) {
    return fail("width " + std::to_string(width) + " and height " + std::to_string(height) +
                " must be >= 0 and >= 1");
  }
  if (static_cast<std::int64_t>(width) * height != static_cast<std::int64_t>(points.size())) {
    return fail("width x height = " + std::to_string(width) + " x " + std::to_string(height) +
                " but the cloud has " + std::to_string(points.size()) + " points");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (p.allFinite()) continue;
    if ((p.array().isInf()).any()) return fail("point " + std::to_string(i) + " is infinite");
    if (!is_organized()) {
      return fail("point " + std::to_string(i) + " is NaN in an unorganized cloud");
    }
  }
  return true;
}

PointCloud CropToBox(const PointCloud& cloud, const Eigen::AlignedBox3f& box_m) {
  PointCloud out;
  out.frame = cloud.frame;
  auto inside = [&box_m](const Eigen::Vector3f& p) {
    return (p.array() >= box_m.min().array()).all() && (p.array() <= box_m.max().array()).all();
  };
  if (cloud.is_organized()) {
    out.width = cloud.width;
    out.height = cloud.height;
    out.points.reserve(cloud.points.size());
    for (const auto& p : cloud.points) {
      out.points.push_back(
          inside(p) ? p : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    }
    return out;
  }
  for (const auto& p : cloud.points) {
    if (inside(p)) out.points.push_back(p);
  }
  out.width = static_cast<int>(out.points.size());
  out.height = 1;
  return out;
}

void SavePointCloud(const PointCloud& cloud, const std::filesystem::path& path) {
  const std::string file = path.string();
  const CloudFormat format = FormatOf(path);
  std::string why;
  if (!cloud.IsValid(&why)) throw std::invalid_argument(file + ": cannot save the cloud: " + why);
  if (CountFinite(cloud.points) == 0) {
    throw std::invalid_argument(file + ": cannot save a cloud with no points");
  }
  pcl::PointCloud<pcl::PointXYZ> pc;
  pc.width = static_cast<std::uint32_t>(cloud.width);
  pc.height = static_cast<std::uint32_t>(cloud.height);
  pc.points.resize(cloud.points.size());
  bool dense = true;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    pc.points[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    dense = dense && p.allFinite();
  }
  pc.is_dense = dense;

  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = file + ".tmp";
  int status = -1;
  try {
    if (format == CloudFormat::kPcd) {
      status = pcl::io::savePCDFileBinary(tmp.string(), pc);
    } else {
      // Without the "camera" element, which PCL's own PLY reader only partly understands.
      status = pcl::PLYWriter().write(tmp.string(), pc, /*binary=*/true, /*use_camera=*/false);
    }
  } catch (const pcl::PCLException& e) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(file + ": cannot write the point cloud: " + e.what());
  }
  if (status != 0) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(file + ": cannot write the point cloud");
  }
  if (!cloud.comments.empty()) {
    try {
      InsertHeaderComments(tmp, format, cloud.comments);
    } catch (...) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(file + ": cannot move the written cloud into place: " + ec.message());
  }
}

PointCloud LoadPointCloud(const std::filesystem::path& path, const std::string& frame) {
  const std::string file = path.string();
  const CloudFormat format = FormatOf(path);
  const char* format_name = format == CloudFormat::kPcd ? "PCD" : "PLY";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::invalid_argument(file + ": file not found");
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(file + ": not a regular file");
  }
  pcl::PCLPointCloud2 blob;
  int status = -1;
  try {
    status = format == CloudFormat::kPcd ? pcl::io::loadPCDFile(file, blob)
                                         : pcl::io::loadPLYFile(file, blob);
  } catch (const pcl::PCLException& e) {
    throw std::invalid_argument(file + ": cannot read as " + format_name + ": " + e.what());
  }
  if (status < 0) throw std::invalid_argument(file + ": cannot read as " + format_name);
  for (const char* name : {"x", "y", "z"}) {
    const bool has = std::any_of(blob.fields.begin(), blob.fields.end(),
                                 [name](const pcl::PCLPointField& f) { return f.name == name; });
    if (!has) throw std::invalid_argument(file + ": the cloud has no field '" + name + "'");
  }
  // Checked before the conversion, which indexes the first point.
  if (static_cast<std::size_t>(blob.width) * blob.height == 0 || blob.data.empty()) {
    throw std::invalid_argument(file + ": the cloud has no points");
  }
  pcl::PointCloud<pcl::PointXYZ> pc;
  pcl::fromPCLPointCloud2(blob, pc);
  if (pc.points.empty()) throw std::invalid_argument(file + ": the cloud has no points");
  if (static_cast<std::size_t>(pc.width) * pc.height != pc.points.size()) {
    throw std::invalid_argument(file + ": width x height = " + std::to_string(pc.width) + " x " +
                                std::to_string(pc.height) + " but the file holds " +
                                std::to_string(pc.points.size()) + " points");
  }

  PointCloud cloud;
  cloud.frame = frame;
  cloud.comments = ReadHeaderComments(path, format);
  cloud.width = static_cast<int>(pc.width);
  cloud.height = static_cast<int>(pc.height);
  cloud.points.resize(pc.points.size());
  std::size_t bad = 0, first_bad = 0;
  for (std::size_t i = 0; i < pc.points.size(); ++i) {
    const pcl::PointXYZ& q = pc.points[i];
    Eigen::Vector3f& p = cloud.points[i];
    p = Eigen::Vector3f(q.x, q.y, q.z);
    // Organized clouds mark pixels without a point by NaN; anything else non-finite is bad.
    const bool ok = p.allFinite() || (cloud.is_organized() && !p.array().isInf().any());
    if (!ok && bad++ == 0) first_bad = i;
  }
  if (bad > 0) {
    throw std::invalid_argument(
        file + ": " + std::to_string(bad) + " of " + std::to_string(pc.points.size()) +
        (cloud.is_organized() ? " points are infinite" : " points are not finite") +
        " (the first at index " + std::to_string(first_bad) + ")" +
        (cloud.is_organized() ? "" : "; an unorganized cloud (a scene) must be all finite"));
  }
  if (CountFinite(cloud.points) == 0) {
    throw std::invalid_argument(file + ": the organized cloud has no finite points");
  }
  return cloud;
}

}  // namespace whirl::calibration
