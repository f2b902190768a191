#include "cell_hmi/uploads.h"

#include <fcntl.h>
#include <stdio.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "cell_hmi/auth.h"
#include "cell_process/rapid.h"
#include "cell_process/strategy_package.h"

namespace fs = std::filesystem;

namespace cell_hmi
{

namespace
{

bool rapidFileName(const std::string& name)
{
  std::string ext = fs::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mod" || ext == ".modx" || ext == ".sys";
}

}  // namespace

bool safeFileName(const std::string& name)
{
  if (name.empty() || name.size() > 64 || name[0] == '.')
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

StrategyUploads::StrategyUploads(std::string dir, cell_process::Catalogue catalogue, cell_process::Thresholds thresholds,
                                 UploadLimits limits)
  : dir_(std::move(dir)), catalogue_(std::move(catalogue)), thresholds_(std::move(thresholds)), limits_(limits)
{
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error("the uploads folder '" + dir_ + "' cannot be made: " + ec.message());
  for (const auto& e : fs::directory_iterator(dir_, ec))
  {
    const std::string name = e.path().filename().string();
    if (name.rfind(".upload-", 0) == 0 || name.rfind(".old-", 0) == 0)
      fs::remove_all(e.path(), ec);
  }
}

UploadResult StrategyUploads::store(const UploadFile& strategy, const std::vector<UploadFile>& modules, const std::string& as)
{
  std::lock_guard<std::mutex> lock(mutex_);
  // Sizes and names first: nothing is parsed that is too large.
  if (strategy.text.empty())
    throw UploadError("no strategy file");
  if (strategy.text.size() > limits_.max_strategy_bytes)
    throw UploadError("the strategy file is larger than " + std::to_string(limits_.max_strategy_bytes) + " bytes");
  if (modules.empty())
    throw UploadError("no RAPID module: upload the strategy's modules with it");
  if (modules.size() > limits_.max_modules)
    throw UploadError("more than " + std::to_string(limits_.max_modules) + " modules");
  std::map<std::string, std::string> texts;
  for (const auto& m : modules)
  {
    if (!safeFileName(m.name))
      throw UploadError("module file name '" + m.name.substr(0, 80) + "': use 1-64 letters, digits, '_', '-' or '.'");
    if (!rapidFileName(m.name))
      throw UploadError("module file " + m.name + ": a RAPID module's file ends in .mod, .modx or .sys");
    if (m.text.size() > limits_.max_module_bytes)
      throw UploadError("module " + m.name + " is larger than " + std::to_string(limits_.max_module_bytes) + " bytes");
    if (!texts.emplace(m.name, m.text).second)
      throw UploadError("module " + m.name + " is uploaded twice");
  }
  const std::string origin = safeFileName(strategy.name) ? strategy.name : std::string("the strategy file");
  std::string yaml;
  cell_process::StrategyPackage package;
  try
  {
    yaml = cell_process::withModulesBeside(strategy.text, origin);
    cell_process::Strategy s = cell_process::parseStrategy(yaml, origin, catalogue_);
    if (!safeFileName(s.name))
      throw UploadError(origin + ": the strategy's name '" + s.name.substr(0, 80) +
                        "' cannot name a folder: use 1-64 letters, digits, '_', '-' or '.'");
    cell_process::rapid::ImportLimits import;
    import.max_bytes = limits_.max_module_bytes;
    package = cell_process::checkStrategyPackage(std::move(s), texts, thresholds_, import);
  }
  catch (const UploadError&)
  {
    throw;
  }
  catch (const std::exception& e)
  {
    throw UploadError(e.what());
  }

  UploadResult result;
  result.name = as.empty() ? package.strategy.name : as;
  if (!safeFileName(result.name))
    throw UploadError("'" + result.name.substr(0, 80) + "' cannot name a folder");
  const std::vector<std::string> stored = names();
  if (std::find(stored.begin(), stored.end(), result.name) == stored.end() && stored.size() >= limits_.max_stored)
    throw UploadError(std::to_string(stored.size()) + " strategies are stored already (at most " +
                      std::to_string(limits_.max_stored) + "): store this one under the name of an earlier one");
  result.summary = std::to_string(package.strategy.steps.size()) + " steps; modules:";
  for (const auto& entry : package.strategy.modules)
  {
    std::string key = cell_process::Strategy::moduleName(entry);  // the package's keys are lower case
    std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const auto& m = package.modules.at(key);
    result.summary += (entry == package.strategy.modules.front() ? " " : "; ") + entry + " (" +
                      cell_process::rapid::summaryLine(cell_process::rapid::count(m)) + ")";
    for (const auto& w : m.warnings)
      result.warnings.push_back(w.text());
  }

  // Written into a fresh folder, then renamed into place: a half-written upload is never seen.
  const fs::path tmp = fs::path(dir_) / (".upload-" + randomToken(8));
  const fs::path target = fs::path(dir_) / result.name;
  std::error_code ec;
  try
  {
    fs::create_directory(tmp);
    auto write = [&](const std::string& file, const std::string& text) {
      std::ofstream out(tmp / file, std::ios::binary);
      out << text;
      out.close();
      if (!out)
        throw std::runtime_error("cannot write " + file);
    };
    write(result.name + ".yaml", yaml);
    for (const auto& entry : package.strategy.modules)
      write(entry, texts.at(entry));
    if (fs::exists(target))
    {
      // Swapped in one step: the strategy is never absent, and tmp then holds the earlier one.
      if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0)
        throw std::runtime_error(std::string("cannot replace ") + result.name + ": " + std::strerror(errno));
    }
    else
      fs::rename(tmp, target);
  }
  catch (const std::exception& e)
  {
    fs::remove_all(tmp, ec);
    throw UploadError(std::string("the upload could not be stored: ") + e.what());
  }
  fs::remove_all(tmp, ec);  // the earlier one, if any
  return result;
}

std::vector<std::string> StrategyUploads::names() const
{
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec))
  {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && safeFileName(name) && fs::is_regular_file(e.path() / (name + ".yaml")))
      out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string StrategyUploads::path(const std::string& name) const
{
  if (!safeFileName(name))
    return "";
  const fs::path p = fs::path(dir_) / name / (name + ".yaml");
  return fs::is_regular_file(p) ? p.string() : "";
}

}  // namespace cell_hmi
