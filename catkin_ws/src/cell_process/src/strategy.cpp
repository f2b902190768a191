#include "cell_process/strategy.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace cell_process
{

std::string formatValue(double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

namespace
{

std::string lower(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string joined(const std::vector<std::string>& items)
{
  std::string out;
  for (const auto& item : items)
    out += (out.empty() ? "" : ", ") + item;
  return out;
}

std::string readFile(const std::string& path, const char* what)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw StrategyError(path + ": cannot read the " + what);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Where in the document a check is: "origin: steps[2] (af_1): parameter 'feed_mm_s'".
class Where
{
public:
  Where(std::string origin, std::string path = "") : origin_(std::move(origin)), path_(std::move(path)) {}
  Where operator/(const std::string& part) const { return Where(origin_, path_.empty() ? part : path_ + ": " + part); }
  [[noreturn]] void fail(const std::string& message) const
  {
    throw StrategyError(origin_ + ": " + (path_.empty() ? "" : path_ + ": ") + message);
  }

private:
  std::string origin_, path_;
};

YAML::Node loadYaml(const std::string& text, const std::string& origin)
{
  try
  {
    return YAML::Load(text);
  }
  catch (const YAML::ParserException& e)
  {
    throw StrategyError(origin + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

/// Refuses a node that is not a mapping, unknown keys and repeated keys.
void checkKeys(const YAML::Node& node, const Where& where, const std::string& what,
               const std::vector<std::string>& allowed)
{
  if (!node.IsMap())
    where.fail(what + " must be a mapping");
  std::set<std::string> seen;
  for (const auto& entry : node)
  {
    if (!entry.first.IsScalar())
      where.fail("a key of " + what + " is not a plain name");
    const std::string key = entry.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      where.fail("unknown key '" + key + "' (" + (allowed.empty() ? std::string("none allowed") : joined(allowed)) + ")");
    if (!seen.insert(key).second)
      where.fail("key '" + key + "' is given twice");
  }
}

std::string text(const YAML::Node& node, const std::string& key, const Where& where, bool required)
{
  const YAML::Node value = node[key];
  if (!value || value.IsNull())
  {
    if (required)
      where.fail("missing '" + key + "'");
    return "";
  }
  if (!value.IsScalar())
    where.fail("'" + key + "' must be a plain value");
  if (required && value.Scalar().empty())
    where.fail("'" + key + "' is empty");
  return value.Scalar();
}

double number(const YAML::Node& value, const std::string& key, const Where& where)
{
  if (!value.IsScalar())
    where.fail("'" + key + "' must be a number");
  double out = 0.0;
  try
  {
    out = value.as<double>();
  }
  catch (const YAML::Exception&)
  {
    where.fail("'" + key + "' is not a number ('" + value.Scalar() + "')");
  }
  if (!std::isfinite(out))
    where.fail("'" + key + "' is not a finite number ('" + value.Scalar() + "')");
  return out;
}

double number(const YAML::Node& node, const std::string& key, const Where& where, bool required, double fallback)
{
  const YAML::Node value = node[key];
  if (!value || value.IsNull())
  {
    if (required)
      where.fail("missing '" + key + "'");
    return fallback;
  }
  return number(value, key, where);
}

bool flag(const YAML::Node& node, const std::string& key, const Where& where, bool fallback)
{
  const YAML::Node value = node[key];
  if (!value || value.IsNull())
    return fallback;
  try
  {
    if (value.IsScalar())
      return value.as<bool>();
  }
  catch (const YAML::Exception&)
  {
  }
  where.fail("'" + key + "' must be true or false");
}

Phase phaseOf(const std::string& name, const Where& where)
{
  try
  {
    return parsePhase(name);
  }
  catch (const std::invalid_argument& e)
  {
    where.fail(e.what());
  }
}

std::vector<Phase> phaseList(const YAML::Node& node, const Where& where)
{
  const YAML::Node list = node["phases"];
  if (!list || !list.IsSequence() || list.size() == 0)
    where.fail("'phases' must be a non-empty list of phases");
  std::vector<Phase> out;
  for (const auto& item : list)
  {
    if (!item.IsScalar())
      where.fail("'phases' must list phase names");
    out.push_back(phaseOf(item.Scalar(), where));
  }
  return out;
}

bool isWhole(double value) { return std::floor(value) == value; }

std::string phasesText(const std::vector<Phase>& phases)
{
  std::vector<std::string> names;
  for (Phase p : phases)
    names.push_back(phaseName(p));
  return joined(names);
}

bool serves(const std::vector<Phase>& phases, Phase phase)
{
  return std::find(phases.begin(), phases.end(), phase) != phases.end();
}

const std::vector<Phase> kAllPhases = {Phase::SO, Phase::QA, Phase::AF, Phase::FP, Phase::MF};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Catalogue

const ToolDef* Catalogue::tool(const std::string& name) const
{
  const auto it = tools.find(name);
  return it == tools.end() ? nullptr : &it->second;
}

const HolderDef* Catalogue::holder(const std::string& name) const
{
  const auto it = holders.find(name);
  return it == holders.end() ? nullptr : &it->second;
}

const PhaseDef& Catalogue::phase(Phase p) const
{
  const auto it = phases.find(p);
  if (it == phases.end())
    throw std::out_of_range(std::string("the catalogue has no phase ") + phaseName(p));
  return it->second;
}

const ParameterDef* Catalogue::parameter(Phase p, const std::string& name) const
{
  const auto it = phases.find(p);
  if (it == phases.end())
    return nullptr;
  for (const auto& def : it->second.parameters)
    if (def.name == name)
      return &def;
  return nullptr;
}

Catalogue Catalogue::load(const std::string& path)
{
  return parse(readFile(path, "process catalogue"), path);
}

Catalogue Catalogue::parse(const std::string& yaml, const std::string& origin)
{
  const Where top(origin);
  const YAML::Node root = loadYaml(yaml, origin);
  checkKeys(root, top, "the catalogue", {"tools", "holders", "phases"});
  Catalogue out;

  const YAML::Node tools = root["tools"];
  if (!tools || !tools.IsMap() || tools.size() == 0)
    top.fail("'tools' must map each depot end-effector to its phases");
  for (const auto& entry : tools)
  {
    ToolDef def;
    def.name = entry.first.Scalar();
    const Where where = top / ("tools." + def.name);
    checkKeys(entry.second, where, "a tool", {"phases", "description"});
    def.phases = phaseList(entry.second, where);
    def.description = text(entry.second, "description", where, false);
    out.tools[def.name] = def;
  }

  const YAML::Node holders = root["holders"];
  if (holders && !holders.IsNull())
  {
    if (!holders.IsMap())
      top.fail("'holders' must map each warehouse holder to its phases");
    for (const auto& entry : holders)
    {
      HolderDef def;
      def.name = entry.first.Scalar();
      const Where where = top / ("holders." + def.name);
      checkKeys(entry.second, where, "a holder", {"phases", "abrasive_grade", "description"});
      def.phases = phaseList(entry.second, where);
      def.abrasive_grade = number(entry.second, "abrasive_grade", where, false, 0.0);
      def.description = text(entry.second, "description", where, false);
      if (out.tools.count(def.name))
        where.fail("'" + def.name + "' is a tool and a holder");
      out.holders[def.name] = def;
    }
  }

  const YAML::Node phases = root["phases"];
  if (!phases || !phases.IsMap())
    top.fail("'phases' must map each phase to its parameters");
  for (const auto& entry : phases)
  {
    const Where where = top / ("phases." + entry.first.Scalar());
    PhaseDef def;
    def.phase = phaseOf(entry.first.Scalar(), where);
    if (out.phases.count(def.phase))
      where.fail(std::string("phase ") + phaseName(def.phase) + " is given twice");
    checkKeys(entry.second, where, "a phase", {"robot", "parameters"});
    if (!entry.second["robot"])
      where.fail("missing 'robot'");
    def.robot = flag(entry.second, "robot", where, false);
    const YAML::Node parameters = entry.second["parameters"];
    if (parameters && !parameters.IsNull())
    {
      if (!parameters.IsMap())
        where.fail("'parameters' must be a mapping");
      for (const auto& p : parameters)
      {
        ParameterDef param;
        param.name = p.first.Scalar();
        const Where pw = where / ("parameter '" + param.name + "'");
        checkKeys(p.second, pw, "a parameter", {"unit", "min", "max", "integer", "description"});
        param.unit = text(p.second, "unit", pw, true);
        param.min = number(p.second, "min", pw, true, 0.0);
        param.max = number(p.second, "max", pw, true, 0.0);
        param.integer = flag(p.second, "integer", pw, false);
        param.description = text(p.second, "description", pw, false);
        if (param.min > param.max)
          pw.fail("min " + formatValue(param.min) + " is above max " + formatValue(param.max));
        if (std::any_of(def.parameters.begin(), def.parameters.end(),
                        [&](const ParameterDef& d) { return d.name == param.name; }))
          pw.fail("given twice");
        def.parameters.push_back(param);
      }
    }
    out.phases[def.phase] = def;
  }
  for (Phase p : kAllPhases)
    if (!out.phases.count(p))
      top.fail(std::string("'phases' lacks phase ") + phaseName(p));
  for (const auto& t : out.tools)
    for (Phase p : t.second.phases)
      if (!out.phases.at(p).robot)
        top.fail("tools." + t.first + ": phase " + phaseName(p) + " is the operator's: no tool serves it");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Strategy

ParameterValues StepSpec::values() const
{
  ParameterValues out;
  for (const auto& p : parameters)
    out[p.name] = p.value;
  return out;
}

const ParameterSpec* StepSpec::parameter(const std::string& name) const
{
  for (const auto& p : parameters)
    if (p.name == name)
      return &p;
  return nullptr;
}

ParameterSpec* StepSpec::parameter(const std::string& name)
{
  for (auto& p : parameters)
    if (p.name == name)
      return &p;
  return nullptr;
}

std::string Strategy::moduleName(const std::string& file)
{
  std::string name = file;
  const auto slash = name.find_last_of("/\\");
  if (slash != std::string::npos)
    name = name.substr(slash + 1);
  const auto dot = name.find('.');
  if (dot != std::string::npos)
    name = name.substr(0, dot);
  return name;
}

std::vector<std::string> Strategy::modulePaths() const
{
  std::vector<std::string> out;
  for (const auto& m : modules)
  {
    if (!m.empty() && m[0] == '/')
      out.push_back(m);
    else if (directory.empty())
      out.push_back(m);
    else
      out.push_back(directory + "/" + m);
  }
  return out;
}

std::size_t Strategy::stepIndex(const std::string& id) const
{
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (steps[i].id == id)
      return i;
  throw std::out_of_range("strategy '" + name + "' has no step '" + id + "'");
}

namespace
{

ParameterSpec parseParameter(const std::string& name, const YAML::Node& node, const ParameterDef& def, const Where& where)
{
  ParameterSpec p;
  p.name = name;
  p.unit = def.unit;
  p.hard_min = def.min;
  p.hard_max = def.max;
  p.integer = def.integer;
  if (node.IsScalar())  // shorthand: `passes: 2` = {value: 2} (fixed, the hard limits)
  {
    p.value = number(node, "value", where);
    p.min = def.min;
    p.max = def.max;
  }
  else
  {
    checkKeys(node, where, "a parameter", {"value", "editable", "min", "max"});
    p.value = number(node, "value", where, true, 0.0);
    p.editable = flag(node, "editable", where, false);
    p.min = number(node, "min", where, false, def.min);
    p.max = number(node, "max", where, false, def.max);
  }
  if (p.min > p.max)
    where.fail("its limits " + formatValue(p.min) + ".." + formatValue(p.max) + " are reversed");
  if (p.min < def.min || p.max > def.max)
    where.fail("limits " + formatValue(p.min) + ".." + formatValue(p.max) + " are outside the catalogue's hard limits " +
               formatValue(def.min) + ".." + formatValue(def.max) + " " + def.unit);
  if (def.integer && !(isWhole(p.value) && isWhole(p.min) && isWhole(p.max)))
    where.fail(formatValue(p.value) + " is not a whole number (nor may its limits be)");
  if (p.value < p.min || p.value > p.max)
    where.fail(formatValue(p.value) + " is outside its limits " + formatValue(p.min) + ".." + formatValue(p.max));
  return p;
}

const char* const idChars = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.";

}  // namespace

Strategy parseStrategy(const std::string& yaml, const std::string& origin, const Catalogue& catalogue)
{
  const Where top(origin);
  const YAML::Node root = loadYaml(yaml, origin);
  checkKeys(root, top, "a strategy", {"strategy", "description", "part", "target_sa_um", "modules", "home", "steps"});
  Strategy s;
  s.name = text(root, "strategy", top, true);
  s.description = text(root, "description", top, false);

  const YAML::Node part = root["part"];
  if (!part)
    top.fail("missing 'part'");
  const Where pw = top / "part";
  checkKeys(part, pw, "'part'", {"name", "material", "size_x_m", "size_y_m"});
  s.part.name = text(part, "name", pw, true);
  s.part.material = text(part, "material", pw, false);
  s.part.size_x_m = number(part, "size_x_m", pw, true, 0.0);
  s.part.size_y_m = number(part, "size_y_m", pw, true, 0.0);
  if (s.part.size_x_m <= 0.0 || s.part.size_y_m <= 0.0)
    pw.fail("its size must be positive");

  s.target_sa_um = number(root, "target_sa_um", top, true, 0.0);
  if (s.target_sa_um <= 0.0)
    top.fail("'target_sa_um' must be positive");

  std::vector<std::string> module_names;  // lower case stems
  const YAML::Node modules = root["modules"];
  if (modules && !modules.IsNull())
  {
    if (!modules.IsSequence())
      top.fail("'modules' must be a list of RAPID files");
    for (std::size_t i = 0; i < modules.size(); ++i)
    {
      const Where mw = top / ("modules[" + std::to_string(i) + "]");
      if (!modules[i].IsScalar() || modules[i].Scalar().empty())
        mw.fail("must be a file name");
      const std::string file = modules[i].Scalar();
      const std::string name = lower(Strategy::moduleName(file));
      if (name.empty())
        mw.fail("'" + file + "' has no module name");
      if (std::find(module_names.begin(), module_names.end(), name) != module_names.end())
        mw.fail("module '" + Strategy::moduleName(file) + "' is listed twice");
      module_names.push_back(name);
      s.modules.push_back(file);
    }
  }
  std::vector<std::string> listed;
  for (const auto& m : s.modules)
    listed.push_back(Strategy::moduleName(m));
  const auto checkModule = [&](const std::string& module, const Where& where) {
    if (std::find(module_names.begin(), module_names.end(), lower(module)) == module_names.end())
      where.fail("module '" + module + "' is not among the strategy's modules (" +
                 (listed.empty() ? std::string("none") : joined(listed)) + ")");
  };

  const YAML::Node home = root["home"];
  if (home && !home.IsNull())
  {
    const Where hw = top / "home";
    checkKeys(home, hw, "'home'", {"module", "procedure"});
    s.home_module = text(home, "module", hw, true);
    s.home_procedure = text(home, "procedure", hw, true);
    checkModule(s.home_module, hw);
  }

  const YAML::Node steps = root["steps"];
  if (!steps || !steps.IsSequence() || steps.size() == 0)
    top.fail("'steps' must be a non-empty list");
  std::map<std::string, std::size_t> ids;
  for (std::size_t i = 0; i < steps.size(); ++i)
  {
    const YAML::Node node = steps[i];
    Where where = top / ("steps[" + std::to_string(i) + "]");
    StepSpec step;
    if (node.IsMap() && node["id"] && node["id"].IsScalar())
      where = top / ("steps[" + std::to_string(i) + "] (" + node["id"].Scalar() + ")");
    checkKeys(node, where, "a step", {"id", "phase", "tool", "holder", "module", "procedure", "description", "parameters"});
    step.id = text(node, "id", where, true);
    if (step.id.find_first_not_of(idChars) != std::string::npos)
      where.fail("step id '" + step.id + "' may use only letters, digits, '_', '-' and '.'");
    const auto dup = ids.find(step.id);
    if (dup != ids.end())
      where.fail("duplicate step id '" + step.id + "' (also steps[" + std::to_string(dup->second) + "])");
    ids[step.id] = i;
    step.phase = phaseOf(text(node, "phase", where, true), where);
    const PhaseDef& phase = catalogue.phase(step.phase);
    const std::string pname = phaseName(step.phase);
    step.tool = text(node, "tool", where, false);
    step.holder = text(node, "holder", where, false);
    step.module = text(node, "module", where, false);
    step.procedure = text(node, "procedure", where, false);
    step.description = text(node, "description", where, false);

    if (phase.robot)
    {
      if (step.tool.empty())
        where.fail("missing 'tool' (an " + pname + " step works with an end-effector from the depot)");
      const ToolDef* tool = catalogue.tool(step.tool);
      if (!tool)
      {
        std::vector<std::string> names;
        for (const auto& t : catalogue.tools)
          names.push_back(t.first);
        where.fail("unknown tool '" + step.tool + "' (the depot has " + joined(names) + ")");
      }
      if (!serves(tool->phases, step.phase))
        where.fail("tool '" + step.tool + "' does not serve phase " + pname + " (it serves " + phasesText(tool->phases) + ")");
      if (step.module.empty())
        where.fail("missing 'module' (an " + pname + " step runs a RAPID procedure)");
      if (step.procedure.empty())
        where.fail("missing 'procedure' (an " + pname + " step runs a RAPID procedure)");
      checkModule(step.module, where);
      if (!step.holder.empty())
      {
        const HolderDef* holder = catalogue.holder(step.holder);
        if (!holder)
        {
          std::vector<std::string> names;
          for (const auto& h : catalogue.holders)
            names.push_back(h.first);
          where.fail("unknown holder '" + step.holder + "' (the warehouse has " +
                     (names.empty() ? std::string("none") : joined(names)) + ")");
        }
        if (!serves(holder->phases, step.phase))
          where.fail("holder '" + step.holder + "' does not serve phase " + pname + " (it serves " +
                     phasesText(holder->phases) + ")");
      }
    }
    else
    {
      for (const char* key : {"tool", "holder", "module", "procedure"})
        if (node[key])
          where.fail("'" + std::string(key) + "' is not for an " + pname + " step (the operator's: no tool, no procedure)");
    }

    const YAML::Node parameters = node["parameters"];
    if (parameters && !parameters.IsNull())
    {
      if (!parameters.IsMap())
        where.fail("'parameters' must be a mapping");
      std::set<std::string> seen;
      for (const auto& entry : parameters)
      {
        const std::string name = entry.first.Scalar();
        const Where paw = where / ("parameter '" + name + "'");
        if (!seen.insert(name).second)
          paw.fail("given twice");
        const ParameterDef* def = catalogue.parameter(step.phase, name);
        if (!def)
        {
          std::vector<std::string> names;
          for (const auto& d : phase.parameters)
            names.push_back(d.name);
          paw.fail("not a parameter of phase " + pname + " (" +
                   (names.empty() ? std::string("it has none") : joined(names)) + ")");
        }
        step.parameters.push_back(parseParameter(name, entry.second, *def, paw));
      }
    }
    if (!step.holder.empty())
    {
      const HolderDef* holder = catalogue.holder(step.holder);
      const ParameterSpec* grade = step.parameter("abrasive_grade");
      if (holder->abrasive_grade > 0.0 && grade && grade->value != holder->abrasive_grade)
        where.fail("parameter 'abrasive_grade': " + formatValue(grade->value) + " does not match holder '" +
                   step.holder + "' (P" + formatValue(holder->abrasive_grade) + ")");
    }
    s.steps.push_back(step);
  }
  return s;
}

Strategy loadStrategy(const std::string& path, const Catalogue& catalogue, std::string* text)
{
  const std::string yaml = readFile(path, "strategy");
  Strategy s = parseStrategy(yaml, path, catalogue);
  if (text)
    *text = yaml;
  const auto slash = path.find_last_of('/');
  s.directory = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  return s;
}

}  // namespace cell_process
