// Strategies from CAM: an ordered list of steps (phase, tool, holder, RAPID procedure, parameters),
// checked against the cell's process catalogue (cell_description/config/process/parameters.yaml).
// No ROS. The RAPID files a strategy lists are parsed elsewhere (rapid.h); here they are names.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_process/process_types.h"

namespace cell_process
{

/// A strategy or catalogue that cannot be used. The message starts with the origin (a file path or
/// the name given to parse) and names the key or step: "s.yaml: steps[2] (af_1): parameter
/// 'feed_mm_s': 120 is outside its limits 20..80".
class StrategyError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// The catalogue

/// A parameter a phase allows, with its unit and hard limits.
struct ParameterDef
{
  std::string name, unit, description;
  double min = 0.0, max = 0.0;  ///< hard limits: a strategy's limits lie within, nobody edits past
  bool integer = false;         ///< whole numbers only (passes, grid size, FEPA grade)
};

/// An end-effector of the depot.
struct ToolDef
{
  std::string name, description;
  std::vector<Phase> phases;  ///< the phases it serves
};

/// A tool holder of the warehouse (an AF abrasive).
struct HolderDef
{
  std::string name, description;
  std::vector<Phase> phases;
  double abrasive_grade = 0.0;  ///< FEPA P grade, 0 = none (then not checked)
};

/// What a working phase allows.
struct PhaseDef
{
  Phase phase = Phase::SO;
  bool robot = false;  ///< true: a step runs a RAPID procedure with a tool; false: the operator's
  std::vector<ParameterDef> parameters;  ///< in file order
};

/// The process catalogue: tools, holders, and per phase the allowed parameters.
struct Catalogue
{
  std::map<std::string, ToolDef> tools;
  std::map<std::string, HolderDef> holders;
  std::map<Phase, PhaseDef> phases;  ///< all five phases (a phase missing in the file is refused)

  const ToolDef* tool(const std::string& name) const;      ///< nullptr if unknown
  const HolderDef* holder(const std::string& name) const;  ///< nullptr if unknown
  const PhaseDef& phase(Phase phase) const;
  const ParameterDef* parameter(Phase phase, const std::string& name) const;  ///< nullptr if not allowed

  /// Throws StrategyError (unreadable file, bad YAML, unknown keys, a phase missing, bad limits).
  static Catalogue load(const std::string& path);
  static Catalogue parse(const std::string& yaml, const std::string& origin);
};

// ---------------------------------------------------------------------------------------------
// The strategy

/// One parameter of a step: its value and the limits within which it may be edited.
struct ParameterSpec
{
  std::string name, unit;  ///< unit from the catalogue
  double value = 0.0;
  double min = 0.0, max = 0.0;            ///< the strategy's limits (default: the hard limits)
  double hard_min = 0.0, hard_max = 0.0;  ///< the catalogue's hard limits
  bool editable = false;                  ///< the operator may edit it (a supervisor may edit any)
  bool integer = false;                   ///< whole numbers only
};

/// One step of a strategy.
struct StepSpec
{
  std::string id;  ///< unique within the strategy
  Phase phase = Phase::SO;
  std::string tool;       ///< end-effector from the depot; "" for an operator step (SO, MF)
  std::string holder;     ///< tool holder / abrasive from the warehouse; "" = none
  std::string module;     ///< RAPID module (a file of the strategy's modules, by its stem); "" for SO/MF
  std::string procedure;  ///< RAPID procedure in that module; "" for SO/MF
  std::string description;  ///< free notes (what the operator is to do, for SO/MF)
  std::vector<ParameterSpec> parameters;  ///< in file order

  ParameterValues values() const;  ///< name -> value
  const ParameterSpec* parameter(const std::string& name) const;  ///< nullptr if the step has none such
  ParameterSpec* parameter(const std::string& name);
  bool robot() const { return !tool.empty(); }  ///< runs a RAPID procedure with a tool (AF, FP, QA)
};

/// The part the strategy is for.
struct PartSpec
{
  std::string name;
  std::string material;  ///< e.g. steel_1.2343; "" if not given
  double size_x_m = 0.0, size_y_m = 0.0;  ///< the surface to finish, part frame
};

/// A polishing strategy from CAM.
struct Strategy
{
  std::string name;
  std::string description;
  PartSpec part;
  double target_sa_um = 0.0;         ///< the roughness to reach, Sa in micrometres
  std::vector<std::string> modules;  ///< RAPID files as written (relative to `directory`, or absolute)
  std::string home_module, home_procedure;  ///< run at the end of a session; "" = none
  std::vector<StepSpec> steps;
  std::string directory;  ///< the strategy file's folder (loadStrategy; "" from parseStrategy)

  /// The RAPID files as paths: relative entries joined to `directory`.
  std::vector<std::string> modulePaths() const;
  /// The module name of a file entry: its file name without folder and extension ("af_pass").
  static std::string moduleName(const std::string& file);
  /// Index of the step with this id; throws std::out_of_range naming it.
  std::size_t stepIndex(const std::string& id) const;
};

/// Parses and checks a strategy (YAML text) against the catalogue. Throws StrategyError.
Strategy parseStrategy(const std::string& yaml, const std::string& origin, const Catalogue& catalogue);
/// Reads a strategy file (origin = path; Strategy::directory = its folder). Throws StrategyError.
/// With text, the file's text as read and checked (to record exactly that).
Strategy loadStrategy(const std::string& path, const Catalogue& catalogue, std::string* text = nullptr);

/// "600" or "0.05": the shortest exact-enough text of a value, as the messages write it.
std::string formatValue(double value);

}  // namespace cell_process
