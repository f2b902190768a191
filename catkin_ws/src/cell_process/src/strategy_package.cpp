#include "cell_process/strategy_package.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace cell_process
{
namespace
{

std::string lower(std::string s)
{
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

StrategyPackage checkStrategyPackage(Strategy strategy, const std::map<std::string, std::string>& module_texts,
                                     const Thresholds& thresholds, const rapid::ImportLimits& limits)
{
  const std::string& origin = strategy.name;
  try
  {
    thresholds.part(strategy.part.name);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::runtime_error("strategy '" + origin + "': " + e.what());
  }
  for (const auto& [entry, text] : module_texts)
    if (std::find(strategy.modules.begin(), strategy.modules.end(), entry) == strategy.modules.end())
      throw std::runtime_error("strategy '" + origin + "': module file '" + entry + "' is not among its modules");
  StrategyPackage package;
  for (const auto& entry : strategy.modules)
  {
    const auto text = module_texts.find(entry);
    if (text == module_texts.end())
      throw std::runtime_error("strategy '" + origin + "': module file '" + entry + "' is missing");
    const std::string name = lower(Strategy::moduleName(entry));
    if (package.modules.count(name))
      throw std::runtime_error("strategy '" + origin + "': two module files named '" + Strategy::moduleName(entry) + "'");
    package.modules.emplace(name, rapid::parseModule(text->second, entry, limits));
  }
  auto need = [&](const std::string& where, const std::string& module, const std::string& procedure) {
    const auto m = package.modules.find(lower(module));
    if (m == package.modules.end())
      throw std::runtime_error("strategy '" + origin + "': " + where + ": module '" + module + "' is not among the strategy's modules");
    try
    {
      m->second.procedure(procedure);  // its message names the PROCs the module has
    }
    catch (const std::out_of_range& e)
    {
      throw std::runtime_error("strategy '" + origin + "': " + where + ": " + e.what());
    }
  };
  for (const auto& s : strategy.steps)
    if (s.robot())
      need("step " + s.id, s.module, s.procedure);
  if (!strategy.home_procedure.empty())
    need("home", strategy.home_module, strategy.home_procedure);
  package.strategy = std::move(strategy);
  return package;
}

std::string withModulesBeside(const std::string& yaml, const std::string& origin)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml);
  }
  catch (const YAML::Exception& e)
  {
    throw StrategyError(origin + ": not YAML: " + e.what());
  }
  if (!root.IsMap())
    throw StrategyError(origin + ": a strategy is a YAML map");
  YAML::Node modules = root["modules"];
  if (modules && modules.IsSequence())
  {
    std::set<std::string> seen;
    for (std::size_t i = 0; i < modules.size(); ++i)
    {
      if (!modules[i].IsScalar())
        continue;  // parseStrategy names it
      const std::string entry = modules[i].Scalar();
      const std::string file = entry.substr(entry.find_last_of("/\\") + 1);  // as Strategy::moduleName cuts
      if (!seen.insert(file).second)
        throw StrategyError(origin + ": modules[" + std::to_string(i) + "]: a second module file named '" + file + "'");
      modules[i] = file;
    }
  }
  YAML::Emitter out;
  out << root;
  if (!out.good())
    throw StrategyError(origin + ": cannot be written: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace cell_process
