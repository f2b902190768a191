// The session: a tick-driven state machine that runs a strategy's steps in the cell. No ROS, no
// clock, no threads: the executor (the ROS layer) calls update() with what it sees (CellView) and
// the time, carries out the Requests it gets, and reports each one with complete(). The session
// requests; the safety manager decides (a refused phase is a failed SetPhase).
//
// A robot step (AF, FP, QA) goes through these stages, each skipped when the cell already shows it:
//   conditions   its end-effector in the depot or on the flange, its holder in the warehouse (or
//                already on that tool); AF/FP: nobody in the cabin. Otherwise the step Waits,
//                the reason naming the tool, the holder or the persons.
//   tool change  ChangeTool when the flange has another tool, none, or the tool carries another
//                holder; then until view.tool_on_flange is the tool.
//   doors        AF/FP: CloseDoors unless all doors are closed; then until view.all_doors_closed.
//                (QA: any door state.)
//   phase        SetPhase unless view.safety_phase is the step's phase; then until it is.
//   executing    RunProcedure (AF, FP) or Measure (QA: one request that runs the scan procedure
//                and records the measurement); the step is Done when it completes ok.
// An operator step (SO, MF, and the MF step an intervention inserts) goes:
//   phase        SetPhase first (a collaborative phase before any door opens),
//   doors        OpenDoors unless the entry doors are open; then until view.entry_doors_open,
//   operator     AwaitOperator (the text says what to do); the session is AwaitingConfirm until
//                the operator's confirm() (refused while anybody is in the cabin).
// Before a motion request (ChangeTool, RunProcedure, Measure) the step also waits while the safety
// manager reports STARTING, STOPPED, PROTECTIVE_STOP or EMERGENCY_STOP, and while view.robot_busy
// (e.g. a stopped program still winding down after an intervention). While a motion request is out,
// a safety stop shows as the step's reason (informative; the step stays Running).
//
// Conditions read from the view (tool, holder, persons, doors, phase, safety state) clear by
// themselves: the step goes on at the first update() that shows them right, and a condition that
// goes wrong again before the step executes blocks it again (e.g. a door opened after CloseDoors:
// a new CloseDoors). A failed request (complete(id, false, why)), e.g. the safety manager refusing
// a phase, holds the step (Waiting, reason = why) until the operator calls resume() or start():
// the session does not retry a refusal by itself. A retry re-evaluates the step from its first
// stage and forgets completions the view has not confirmed yet (their requests go out again).
//
// One stage request is outstanding at a time. Motion control requests (PauseMotion,
// ResumeMotion, StopMotion) go out beside it, at the next update() after the operator's action:
// a running procedure's request stays outstanding until its procedure ends or is stopped.
// Requests have unique increasing ids; a request the session gave up (intervention, abort, stop)
// is abandoned: its completion is ignored (an info event), an unknown id's completion too (a
// warning event).
//
// Step indices are stable: the strategy's steps are 0..n-1; each intervention's MF step is
// appended (n, n+1, ...) and listed in SessionStatus::order before the step it interrupted.
// Not thread-safe: one thread drives a session.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cell_process/strategy.h"

namespace cell_process
{

/// Request::step of a request that belongs to no step (the homing at the end, a stop between steps).
constexpr std::size_t kNoStep = static_cast<std::size_t>(-1);

/// What the executor sees of the cell at an update().
struct CellView
{
  std::set<std::string> depot;      ///< end-effectors in the depot (not on the flange)
  std::set<std::string> warehouse;  ///< holders/abrasives available in the warehouse
  std::string tool_on_flange;       ///< "" = none
  std::string holder_on_flange;     ///< the holder on the flange's tool; "" = none or unknown (then
                                    ///< the session's own record of its ChangeTools counts)
  bool all_doors_closed = false;
  bool entry_doors_open = false;
  std::string safety_phase;  ///< the phase the safety manager confirms (its latched safety/phase), "" unknown
  std::string safety_state;  ///< e.g. FULL_SPEED, REDUCED_SPEED, PROTECTIVE_STOP, EMERGENCY_STOP; "" unknown
  int persons_in_cabin = 0;  ///< from the scanners
  bool robot_busy = false;   ///< a program is running: no new motion request goes out meanwhile
};

/// When each of the executor's inputs last arrived (steady seconds; negative: never).
struct InputArrivals
{
  double cell_io_s = -1.0;
  double safety_state_s = -1.0;
  double scanners_s = -1.0;
};

/// `latest` with every input not heard for max_age_s (or never) read as what is safe to assume:
/// scanners silent, the cabin is not known to be empty (at least one person); cell I/O silent, no
/// door is known closed or open and no tool known in the depot; the safety state silent, unknown.
/// A session then waits (no step starts, no confirm); it never reads silence as "all clear".
/// `stale`, if given, gets the silent inputs' names with their ages.
CellView freshView(const CellView& latest, const InputArrivals& arrivals, double now_s, double max_age_s,
                   std::vector<std::string>* stale = nullptr);

/// Something the executor is to do, then report with Session::complete(id, ...).
struct Request
{
  enum class Kind
  {
    SetPhase,      ///< ask the safety manager for `phase`
    CloseDoors,    ///< close all doors (for `phase`)
    OpenDoors,     ///< open the entry doors for the operator
    ChangeTool,    ///< mount `tool` with `holder` ("" none) from the depot/warehouse
    RunProcedure,  ///< run RAPID `module`.`procedure` with `parameters` (also the homing, step kNoStep)
    Measure,       ///< QA: run `module`.`procedure` scanning and record the measurement (`parameters`: the grid)
    PauseMotion,   ///< hold the robot's motion (the procedure stays loaded)
    ResumeMotion,  ///< go on after PauseMotion
    StopMotion,    ///< stop the program (the outstanding motion request is abandoned)
    AwaitOperator, ///< tell the operator `text` (complete it once shown; the operator's confirm() ends the step)
  };
  std::uint64_t id = 0;
  Kind kind = Kind::SetPhase;
  Phase phase = Phase::SO;  ///< the step's phase (SetPhase: the phase requested)
  std::string tool, holder, module, procedure;
  ParameterValues parameters;
  std::size_t step = kNoStep;  ///< stable step index (see the file comment)
  std::string step_id;
  std::string text;  ///< human-readable: what and why
};
const char* requestKindName(Request::Kind kind);
/// ChangeTool, RunProcedure, Measure: requests that move the robot.
bool isMotion(Request::Kind kind);

enum class StepState
{
  Pending,      ///< not run yet (or to run again after an intervention)
  Waiting,      ///< current, blocked: StepStatus::reason says why
  Running,      ///< current, a request is out or the operator works
  Paused,       ///< current, the operator paused the session
  Interrupted,  ///< an intervention stopped it; it runs again from its beginning after the MF step
  Done,
  Failed,       ///< the session was aborted or stopped during it
  Skipped,      ///< not selected, or left over by an abort
};
const char* stepStateName(StepState state);

enum class SessionState
{
  Loaded,           ///< not started, or (Single) between steps: start() runs the next selected step
  Running,
  Paused,
  Intervention,     ///< an intervention's MF step is being set up (phase, doors)
  AwaitingConfirm,  ///< an operator step (MF, SO) waits for the operator's confirm()
  Finished,
  Aborted,
  Stopped,          ///< an error (e.g. the database): nothing further runs
};
const char* sessionStateName(SessionState state);

enum class Modality
{
  Cascade,  ///< start() runs the selected steps in order
  Single,   ///< start() runs the next selected step, then the session waits for start() again
};
const char* modalityName(Modality modality);

struct StepStatus
{
  std::size_t index = 0;  ///< stable index (== position in SessionStatus::steps)
  std::string id;         ///< the strategy's id; interventions: "intervention_1", ...
  Phase phase = Phase::SO;
  StepState state = StepState::Pending;
  std::string stage;   ///< "", "conditions", "tool change", "doors", "phase", "executing", "operator"
  std::string reason;  ///< why waiting (names the tool / door / persons / refusal), or the safety stop while executing
  double progress = 0.0;  ///< 0..1 of this run of the step (stages, then reportProgress)
  ParameterValues parameters;
  bool intervention = false;        ///< an MF step inserted by intervene()
  std::size_t interrupted = kNoStep;  ///< intervention: the step it interrupted
  bool selected = true;             ///< to be run in this session
  int runs = 0;                     ///< how often it started (an interrupted step runs again)
  double started_s = -1.0, ended_s = -1.0;  ///< of its latest run; -1 = not yet
};

struct SessionStatus
{
  SessionState state = SessionState::Loaded;
  Modality modality = Modality::Cascade;
  std::vector<StepStatus> steps;   ///< by stable index
  std::vector<std::size_t> order;  ///< the order of execution (interventions before the step they interrupted)
  std::optional<std::size_t> current;  ///< stable index of the step being run
  bool homing = false;                 ///< the final homing is out
  double progress = 0.0;               ///< 0..1 over the selected strategy steps
  std::string reason;                  ///< what the session is doing or waiting for
};

struct SessionEvent
{
  enum class Kind
  {
    StepStarted,   ///< parameters: the values it runs with
    StepEnded,     ///< text: done / interrupted / failed ...; severity info, warning, error
    Message,
    StateChanged,  ///< text starts with the new state's name
  };
  double time_s = 0.0;
  Kind kind = Kind::Message;
  std::size_t step = kNoStep;
  std::string step_id;
  std::string severity;  ///< info, warning, error
  std::string text;
  ParameterValues parameters;
};
const char* eventKindName(SessionEvent::Kind kind);

class Session
{
public:
  /// selected: stable indices of the strategy's steps to run, in any order (run in strategy order);
  /// empty = all. Throws std::invalid_argument for an index out of range or a strategy with no steps.
  Session(Strategy strategy, Modality modality, std::vector<std::size_t> selected = {});
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;

  // Operator actions: false (and *why) when not allowed now.
  /// Loaded: Cascade runs the selected steps in order, Single the next selected one. Running with
  /// a held step (a failed request): retries it (as resume()).
  bool start(double now, std::string* why = nullptr);
  /// Running/Intervention: the step is Paused, no further stage requests; PauseMotion when a motion
  /// request is out.
  bool pause(double now, std::string* why = nullptr);
  /// Paused: goes on (ResumeMotion if PauseMotion went out). Running with a held step: retries it.
  bool resume(double now, std::string* why = nullptr);
  /// Running/Paused with a robot step current: StopMotion (when a motion request is out or paused),
  /// the step Interrupted, an MF step inserted before it: SetPhase MF, OpenDoors, AwaitOperator.
  bool intervene(double now, std::string* why = nullptr);
  /// AwaitingConfirm: the operator step is Done (refused while persons_in_cabin > 0 at the latest
  /// update()); after an intervention the interrupted step starts again from its beginning.
  bool confirm(double now, std::string* why = nullptr);
  /// Any state but Finished/Aborted/Stopped: StopMotion (if started), the current step Failed, the
  /// rest Skipped.
  bool abort(double now, const std::string& why);
  /// E.g. the database failed: Stopped, a StopMotion request, the current step Failed, nothing
  /// further runs (pending steps stay Pending for a restored session).
  void stopOnError(double now, const std::string& why);
  /// A step's parameter before it runs (Pending or Interrupted). The operator (may_edit_fixed
  /// false): editable parameters within the strategy's limits; a supervisor: any parameter within
  /// the catalogue's hard limits. Whole numbers for integer parameters.
  bool setParameter(std::size_t step, const std::string& name, double value, bool may_edit_fixed,
                    std::string* why = nullptr);

  /// One tick: the requests to carry out now (control requests first, then at most one stage request).
  std::vector<Request> update(const CellView& view, double now);
  /// The outcome of a request. ok=false holds the step (Waiting, reason = message) until resume()/start().
  void complete(std::uint64_t request_id, bool ok, const std::string& message, double now);
  /// While a RunProcedure/Measure request runs: its fraction done (0..1); other ids are ignored.
  void reportProgress(std::uint64_t request_id, double fraction);
  /// After a crash, before start(): these strategy steps (from the database) are Done; the session
  /// resumes at the next. Throws std::logic_error once started, std::out_of_range for a bad index.
  void restoreDone(const std::vector<std::size_t>& done_steps);

  SessionStatus status() const;
  /// The events since the last call, oldest first.
  std::vector<SessionEvent> takeEvents();
  const Strategy& strategy() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cell_process
