#include "mesh_loader.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <LinearMath/btConvexHullComputer.h>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace whirl::twin::internal {
namespace {

namespace fs = std::filesystem;

bool IsDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string JoinPaths(const std::vector<fs::path>& paths) {
  std::string out;
  for (const fs::path& p : paths) out += (out.empty() ? "" : ", ") + p.string();
  return out.empty() ? "none" : out;
}

// The folder of package `name`: a child NAME of a search folder, or the search folder itself
// when it is called NAME. Empty when not found; `searched` collects the folders looked in.
fs::path FindPackage(const std::string& name, const fs::path& urdf_dir,
                     const std::vector<fs::path>& package_paths, std::vector<fs::path>* searched) {
  auto try_folder = [&](const fs::path& dir) -> fs::path {
    searched->push_back(dir);
    if (IsDirectory(dir / name)) return dir / name;
    if (dir.filename() == name && IsDirectory(dir)) return dir;
    return {};
  };
  for (const fs::path& p : package_paths) {
    if (fs::path found = try_folder(p); !found.empty()) return found;
  }
  fs::path dir = fs::absolute(urdf_dir).lexically_normal();
  while (true) {
    if (fs::path found = try_folder(dir); !found.empty()) return found;
    if (!dir.has_relative_path()) break;  // reached the filesystem root
    dir = dir.parent_path();
  }
  return {};
}

void CollectVertices(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_MN,
                     std::vector<double>* coords) {
  const aiMatrix4x4 X = X_MN * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      coords->insert(coords->end(), {p.x, p.y, p.z});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    CollectVertices(scene, *node.mChildren[c], X, coords);
  }
}

// True when four of the points are affinely independent, up to 1e-6 of the points' extent
// (btConvexHullComputer returns a flat hull for coplanar points).
bool HasVolume(const std::vector<Eigen::Vector3d>& v) {
  if (v.size() < 4) return false;
  auto farthest = [&v](auto&& distance) {
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i) {
      if (distance(v[i]) > distance(v[best])) best = i;
    }
    return v[best];
  };
  const Eigen::Vector3d a = v[0];
  const Eigen::Vector3d b = farthest([&](const Eigen::Vector3d& p) { return (p - a).norm(); });
  const double extent = (b - a).norm();
  if (!(extent > 0)) return false;
  const Eigen::Vector3d u = (b - a) / extent;
  auto off_line = [&](const Eigen::Vector3d& p) { return ((p - a) - (p - a).dot(u) * u).norm(); };
  const Eigen::Vector3d c = farthest(off_line);
  if (off_line(c) < 1e-6 * extent) return false;
  const Eigen::Vector3d n = u.cross(c - a).normalized();
  auto off_plane = [&](const Eigen::Vector3d& p) { return std::abs(n.dot(p - a)); };
  return off_plane(farthest(off_plane)) >= 1e-6 * extent;
}

}  // namespace

fs::path ResolveMeshUri(const std::string& uri, const fs::path& urdf_dir,
                        const std::vector<fs::path>& package_paths) {
  static const std::string kPackage = "package://";
  static const std::string kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
      throw std::invalid_argument("'" + uri + "' is not of the form package://NAME/PATH");
    }
    const std::string name = rest.substr(0, slash);
    const fs::path relative = rest.substr(slash + 1);
    std::vector<fs::path> searched;
    const fs::path package = FindPackage(name, urdf_dir, package_paths, &searched);
    if (package.empty()) {
      throw std::invalid_argument("package '" + name + "' of '" + uri +
                                  "' not found; searched for a folder '" + name +
                                  "' in: " + JoinPaths(searched));
    }
    const fs::path file = package / relative;
    if (!IsFile(file)) {
      throw std::invalid_argument("'" + uri + "': package '" + name + "' is at " +
                                  package.string() + " but has no file " + relative.string());
    }
    return file;
  }
  fs::path file;
  if (uri.rfind(kFile, 0) == 0) {
    file = uri.substr(kFile.size());
  } else if (const size_t scheme = uri.find("://"); scheme != std::string::npos) {
    throw std::invalid_argument("'" + uri + "' has the URI scheme '" + uri.substr(0, scheme) +
                                "'; whirl reads package://, file:// and file paths");
  } else {
    file = uri;
  }
  if (file.is_relative()) file = urdf_dir / file;
  if (!IsFile(file)) {
    throw std::invalid_argument("mesh file '" + uri + "' not found (looked for " + file.string() +
                                ")");
  }
  return file;
}

std::vector<Eigen::Vector3d> LoadMeshHull(const fs::path& mesh) {
  Assimp::Importer importer;
  // URDF meshes are in the link's frame with z up (ROS, REP-103): do not turn a COLLADA file's
  // up axis into assimp's y-up convention. Its <unit> is still applied by assimp's root node.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(mesh.string(), aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw std::invalid_argument("mesh " + mesh.string() +
                                " cannot be read: " + importer.GetErrorString());
  }
  std::vector<double> coords;
  CollectVertices(*scene, *scene->mRootNode, aiMatrix4x4(), &coords);
  const int count = static_cast<int>(coords.size() / 3);
  if (count < 4) {
    throw std::invalid_argument("mesh " + mesh.string() + " has " + std::to_string(count) +
                                " vertices; a convex hull needs at least 4");
  }
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * static_cast<int>(sizeof(double)), count, /*shrink=*/0.0,
               /*shrinkClamp=*/0.0);
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(hull.vertices.size());
  for (int i = 0; i < hull.vertices.size(); ++i) {
    const btVector3& v = hull.vertices[i];
    vertices.emplace_back(v.x(), v.y(), v.z());
  }
  if (!HasVolume(vertices)) {
    throw std::invalid_argument("mesh " + mesh.string() +
                                " is flat or degenerate: its vertices span no volume");
  }
  return vertices;
}

}  // namespace whirl::twin::internal
