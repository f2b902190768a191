// Strategies uploaded from the HMI (a strategy file and its RAPID modules), or taken from the
// database: checked as the session executor will load them (cell_process::checkStrategyPackage,
// within bounded sizes), then stored as <dir>/<name>/<name>.yaml with the modules beside it. A
// package that fails a check stores nothing; a stored one appears atomically (a folder renamed
// into place) and replaces an earlier upload of that name. ROS-free.
#pragma once

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_process/qa_model.h"
#include "cell_process/strategy.h"

namespace cell_hmi
{

/// An upload refused: the message says why (for the page), nothing was stored.
class UploadError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

struct UploadLimits
{
  std::size_t max_strategy_bytes = 64 * 1024;
  std::size_t max_module_bytes = 1024 * 1024;  ///< each module; parsed within this (rapid::ImportLimits)
  std::size_t max_modules = 16;
  std::size_t max_stored = 100;  ///< strategies in the folder (a new name beyond: refused)
};

struct UploadFile
{
  std::string name;  ///< the file's name (no folder)
  std::string text;
};

struct UploadResult
{
  std::string name;                   ///< the stored strategy's name ("uploaded/<name>" to load it)
  std::string summary;                ///< "5 steps; modules: qa_scan (targets 48, moves 52 ...), ..."
  std::vector<std::string> warnings;  ///< the modules' (skipped statements, ...)
};

class StrategyUploads
{
public:
  /// dir is made when missing; what an interrupted store left in it (.upload-*, .old-*) is
  /// removed. Throws std::runtime_error when it cannot be made.
  StrategyUploads(std::string dir, cell_process::Catalogue catalogue, cell_process::Thresholds thresholds,
                  UploadLimits limits = {});

  /// Checks and stores. The strategy's modules are matched to the files by file name (its
  /// entries may have folders: they are cut to the file name, see withModulesBeside); a module's
  /// file name ends in .mod, .modx or .sys. Stored under the strategy's name, or `as` when given
  /// (a strategy from the database: "<name>.r<id>"). Throws UploadError naming the problem:
  /// sizes, file names, the strategy against the catalogue, each module's parse, the steps'
  /// procedures, the part's thresholds, too many stored; or a failed write. One store at a time;
  /// a replaced folder is swapped in one step (renameat2 RENAME_EXCHANGE).
  UploadResult store(const UploadFile& strategy, const std::vector<UploadFile>& modules, const std::string& as = "");

  /// The stored strategies' names, sorted.
  std::vector<std::string> names() const;
  /// The strategy file of a stored name; "" when there is none such.
  std::string path(const std::string& name) const;
  const UploadLimits& limits() const { return limits_; }

private:
  std::string dir_;
  std::mutex mutex_;
  cell_process::Catalogue catalogue_;
  cell_process::Thresholds thresholds_;
  UploadLimits limits_;
};

/// A name for a folder or file: 1-64 of [A-Za-z0-9_.-], not starting with '.'.
bool safeFileName(const std::string& name);

}  // namespace cell_hmi
