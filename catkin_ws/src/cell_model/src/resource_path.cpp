#include "cell_model/resource_path.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace cell_model
{
namespace
{

std::string packageNameOf(const fs::path& package_xml)
{
  std::ifstream in(package_xml);
  std::stringstream text;
  text << in.rdbuf();
  static const std::regex name_tag(R"(<name>\s*([^<\s]+)\s*</name>)");
  std::smatch match;
  const std::string content = text.str();
  return std::regex_search(content, match, name_tag) ? match[1].str() : std::string();
}

// Depth-first crawl like rospack: a folder with package.xml is a package and is not descended
// into; folders holding CATKIN_IGNORE are skipped. Symbolic links to folders are followed.
void crawl(const fs::path& dir, int depth, std::map<std::string, std::string>& found)
{
  std::error_code ec;
  if (depth > 6 || !fs::is_directory(dir, ec) || fs::exists(dir / "CATKIN_IGNORE", ec))
    return;
  if (fs::exists(dir / "package.xml", ec))
  {
    const std::string name = packageNameOf(dir / "package.xml");
    if (!name.empty())
      found.emplace(name, dir.string());  // the first on ROS_PACKAGE_PATH wins
    return;
  }
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
  {
    const std::string leaf = it->path().filename().string();
    if (!leaf.empty() && leaf[0] != '.')
      crawl(it->path(), depth + 1, found);
  }
}

}  // namespace

std::string findPackagePath(const std::string& package)
{
  static std::mutex mutex;
  static std::map<std::string, std::string> cache;
  static std::string cached_for;
  const char* env = std::getenv("ROS_PACKAGE_PATH");
  const std::string search_path = env ? env : "";

  std::lock_guard<std::mutex> lock(mutex);
  if (search_path != cached_for || cache.count(package) == 0)
  {
    cache.clear();
    cached_for = search_path;
    std::stringstream entries(search_path);
    std::string entry;
    while (std::getline(entries, entry, ':'))
      if (!entry.empty())
        crawl(fs::path(entry), 0, cache);
  }
  auto it = cache.find(package);
  return it == cache.end() ? std::string() : it->second;
}

std::string resolveResourceUri(const std::string& uri, const std::string& base_dir)
{
  static const std::string package_scheme = "package://";
  static const std::string file_scheme = "file://";
  fs::path path;
  if (uri.rfind(package_scheme, 0) == 0)
  {
    const std::string rest = uri.substr(package_scheme.size());
    const auto slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const std::string package_dir = findPackagePath(package);
    if (package_dir.empty())
      throw ResourceError("cannot resolve '" + uri + "': package '" + package +
                          "' is not on ROS_PACKAGE_PATH");
    path = fs::path(package_dir) / (slash == std::string::npos ? "" : rest.substr(slash + 1));
  }
  else if (uri.rfind(file_scheme, 0) == 0)
  {
    path = uri.substr(file_scheme.size());
  }
  else
  {
    path = uri;
    if (path.is_relative() && !base_dir.empty())
      path = fs::path(base_dir) / path;
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ResourceError("cannot resolve '" + uri + "': file '" + path.string() + "' does not exist");
  return path.string();
}

}  // namespace cell_model
