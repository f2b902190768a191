// Resolution of the resource URIs that URDF files use for meshes.
#pragma once

#include <stdexcept>
#include <string>

namespace cell_model
{

/// A resource URI could not be turned into an existing file. what() names the URI and the file.
class ResourceError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Directory of the catkin/ROS package called `package` (the <name> in its package.xml), found the
/// way rospack finds it: by crawling the directories of ROS_PACKAGE_PATH. Empty if there is none.
/// Results are cached per process (thread-safe).
std::string findPackagePath(const std::string& package);

/// Turns a URDF resource reference into an existing file path:
///   package://<package>/<relative>   through findPackagePath,
///   file:///<absolute path>,
///   an absolute path, or a path relative to `base_dir` (the folder of the URDF file).
/// Throws ResourceError naming the URI (and the path tried) when the file does not exist.
std::string resolveResourceUri(const std::string& uri, const std::string& base_dir = "");

}  // namespace cell_model
