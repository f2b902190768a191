// A strategy with its RAPID modules, checked as a session runs it: the one check the session
// executor makes when it loads a strategy and the HMI makes before it stores an upload. No ROS.
#pragma once

#include <map>
#include <string>

#include "cell_process/qa_model.h"
#include "cell_process/rapid.h"
#include "cell_process/strategy.h"

namespace cell_process
{

struct StrategyPackage
{
  Strategy strategy;
  std::map<std::string, rapid::Module> modules;  ///< by module name (the file's stem), lower case
};

/// Parses the strategy's modules and checks them against it. module_texts maps each entry of
/// strategy.modules, as written, to its text; each is parsed within `limits`. Checked: a text for
/// every entry and none for anything else; no two entries with one stem; every robot step's module
/// among them, with its procedure, and the home procedure; the part has QA thresholds. Throws
/// std::runtime_error naming the file, step or part (a module's parse error as rapid::ParseError,
/// "file:line:column: what"). The modules' warnings are in StrategyPackage::modules.
StrategyPackage checkStrategyPackage(Strategy strategy, const std::map<std::string, std::string>& module_texts,
                                     const Thresholds& thresholds, const rapid::ImportLimits& limits = {});

/// A strategy's YAML text with its `modules` entries cut to their file names ("../modules/af.mod"
/// -> "af.mod"), for a strategy stored with its modules beside it (an upload, a strategy from the
/// database). The rest is kept as parsed (comments are dropped). Throws StrategyError "origin:
/// ..." for text that is not YAML or a map, or two entries with one file name.
std::string withModulesBeside(const std::string& yaml, const std::string& origin);

}  // namespace cell_process
