#pragma once
// Private helpers of the URDF reader: mesh URIs to files (ROS's package:// rules) and mesh files
// (STL, OBJ, DAE through assimp) to convex hulls. Errors are std::invalid_argument with a reason
// that the caller prefixes with the URDF file and the element at fault.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace whirl::twin::internal {

/// The file a URDF <mesh filename> names. `package://NAME/REST` is looked up as a folder NAME in
/// each of `package_paths` (or a path whose last component is NAME), then in `urdf_dir` and each
/// of its parents; the first package folder found is used, as ROS does. `file://ABS` and absolute
/// paths are taken as they are; other relative paths are resolved against `urdf_dir`. Throws if
/// the file does not exist, naming every place searched.
std::filesystem::path ResolveMeshUri(const std::string& uri, const std::filesystem::path& urdf_dir,
                                     const std::vector<std::filesystem::path>& package_paths);

/// The vertices of the convex hull of every vertex in a mesh file (m, in the mesh's frame, node
/// transforms applied; a COLLADA file's up axis is ignored as ROS does, its unit is applied).
/// Throws if assimp cannot read the file or the hull is degenerate (fewer than 4 vertices).
std::vector<Eigen::Vector3d> LoadMeshHull(const std::filesystem::path& mesh);

}  // namespace whirl::twin::internal
