#include "cell_hmi/uploads.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "cell_hmi/auth.h"
#include "cell_process/rapid.h"
#include "cell_process/strategy_package.h"

namespace fs = std::filesystem;

namespace cell_hmi
{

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
}

UploadResult StrategyUploads::store(const UploadFile& strategy, const std::vector<UploadFile>& modules)
{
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
  result.name = package.strategy.name;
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
  const fs::path old = fs::path(dir_) / (".old-" + randomToken(8));
  std::error_code ec;
  bool moved_old = false;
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
      fs::rename(target, old);
      moved_old = true;
    }
    fs::rename(tmp, target);
  }
  catch (const std::exception& e)
  {
    fs::remove_all(tmp, ec);
    if (moved_old)
      fs::rename(old, target, ec);
    throw UploadError(std::string("the upload could not be stored: ") + e.what());
  }
  if (moved_old)
    fs::remove_all(old, ec);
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
