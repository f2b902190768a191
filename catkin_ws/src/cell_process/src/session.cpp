#include "cell_process/session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace cell_process
{

const char* requestKindName(Request::Kind kind)
{
  switch (kind)
  {
    case Request::Kind::SetPhase:
      return "SetPhase";
    case Request::Kind::CloseDoors:
      return "CloseDoors";
    case Request::Kind::OpenDoors:
      return "OpenDoors";
    case Request::Kind::ChangeTool:
      return "ChangeTool";
    case Request::Kind::RunProcedure:
      return "RunProcedure";
    case Request::Kind::Measure:
      return "Measure";
    case Request::Kind::PauseMotion:
      return "PauseMotion";
    case Request::Kind::ResumeMotion:
      return "ResumeMotion";
    case Request::Kind::StopMotion:
      return "StopMotion";
    case Request::Kind::AwaitOperator:
      return "AwaitOperator";
  }
  return "?";
}

bool isMotion(Request::Kind kind)
{
  return kind == Request::Kind::ChangeTool || kind == Request::Kind::RunProcedure || kind == Request::Kind::Measure;
}

const char* stepStateName(StepState state)
{
  switch (state)
  {
    case StepState::Pending:
      return "pending";
    case StepState::Waiting:
      return "waiting";
    case StepState::Running:
      return "running";
    case StepState::Paused:
      return "paused";
    case StepState::Interrupted:
      return "interrupted";
    case StepState::Done:
      return "done";
    case StepState::Failed:
      return "failed";
    case StepState::Skipped:
      return "skipped";
  }
  return "?";
}

const char* sessionStateName(SessionState state)
{
  switch (state)
  {
    case SessionState::Loaded:
      return "loaded";
    case SessionState::Running:
      return "running";
    case SessionState::Paused:
      return "paused";
    case SessionState::Intervention:
      return "intervention";
    case SessionState::AwaitingConfirm:
      return "awaiting confirmation";
    case SessionState::Finished:
      return "finished";
    case SessionState::Aborted:
      return "aborted";
    case SessionState::Stopped:
      return "stopped";
  }
  return "?";
}

const char* modalityName(Modality modality)
{
  return modality == Modality::Cascade ? "cascade" : "single";
}

const char* eventKindName(SessionEvent::Kind kind)
{
  switch (kind)
  {
    case SessionEvent::Kind::StepStarted:
      return "step started";
    case SessionEvent::Kind::StepEnded:
      return "step ended";
    case SessionEvent::Kind::Message:
      return "message";
    case SessionEvent::Kind::StateChanged:
      return "state changed";
  }
  return "?";
}

namespace
{

// Progress of a robot step at the start of each stage; executing fills the rest.
constexpr double kToolChangeProgress = 0.05;
constexpr double kDoorsProgress = 0.10;
constexpr double kPhaseProgress = 0.15;
constexpr double kExecutingProgress = 0.20;
// Operator steps.
constexpr double kOperatorDoorsProgress = 0.25;
constexpr double kOperatorWorkProgress = 0.5;

/// "" when the safety manager lets the robot move; else why not.
std::string safetyBlock(const CellView& view)
{
  const std::string& s = view.safety_state;
  if (s.empty())
    return "the safety manager's state is unknown";
  if (s == "STARTING" || s == "STOPPED" || s == "PROTECTIVE_STOP" || s == "EMERGENCY_STOP")
    return "the safety manager is in " + s;
  return "";
}

/// "" when a motion request may go out now; else why not.
std::string motionBlock(const CellView& view)
{
  const std::string safety = safetyBlock(view);
  if (!safety.empty())
    return safety;
  if (view.robot_busy)
    return "the robot is still running a program";
  return "";
}

std::string persons(int n)
{
  return n == 1 ? "1 person is" : std::to_string(n) + " persons are";
}

bool terminal(SessionState s)
{
  return s == SessionState::Finished || s == SessionState::Aborted || s == SessionState::Stopped;
}

bool isCurrentState(StepState s)
{
  return s == StepState::Waiting || s == StepState::Running || s == StepState::Paused;
}

void refuse(std::string* why, const std::string& text)
{
  if (why)
    *why = text;
}

}  // namespace

struct Session::Impl
{
  struct Run
  {
    StepStatus st;
    StepSpec spec;
    bool held = false;  // a request failed: waits for resume()/start()
    bool awaiting_tool = false, awaiting_closed = false, awaiting_open = false, awaiting_phase = false;
    bool operator_awaited = false;
    std::string reported;  // the Waiting reason last reported as an event
  };
  struct Outstanding
  {
    std::uint64_t id;
    Request::Kind kind;
    std::size_t step;
    std::string tool, holder;
  };

  Strategy strategy;
  Modality modality;
  std::vector<Run> runs;
  std::vector<std::size_t> order;
  SessionState state = SessionState::Loaded;
  SessionState before_pause = SessionState::Running;
  std::optional<std::size_t> current;
  std::optional<Outstanding> outstanding;
  std::vector<Request> queue;                       // control requests for the next update()
  std::map<std::uint64_t, Request::Kind> controls;  // control requests out
  std::map<std::uint64_t, Request::Kind> abandoned;
  std::uint64_t next_id = 1;
  std::vector<SessionEvent> events;
  CellView view;
  std::map<std::string, std::string> holder_on_tool;  // the holder each tool got by our ChangeTools
  bool motion_paused = false;
  bool started = false;
  bool homing = false;       // the homing is due or out
  bool homing_done = false;
  Phase last_phase = Phase::SO;
  std::string end_reason;
  int interventions = 0;
  double last_now = 0.0;  // the latest time given (for setParameter's and restoreDone's events)

  // --- events -----------------------------------------------------------------------------

  void event(double now, SessionEvent::Kind kind, std::size_t step, const std::string& severity,
             const std::string& text, ParameterValues parameters = {})
  {
    SessionEvent e;
    e.time_s = now;
    e.kind = kind;
    e.step = step;
    if (step != kNoStep)
      e.step_id = runs[step].st.id;
    e.severity = severity;
    e.text = text;
    e.parameters = std::move(parameters);
    events.push_back(std::move(e));
  }

  void message(double now, std::size_t step, const std::string& severity, const std::string& text)
  {
    event(now, SessionEvent::Kind::Message, step, severity, text);
  }

  void setState(SessionState s, double now, const std::string& why = "")
  {
    if (s == state)
      return;
    state = s;
    event(now, SessionEvent::Kind::StateChanged, current ? *current : kNoStep, "info",
          std::string(sessionStateName(s)) + (why.empty() ? "" : ": " + why));
  }

  // --- requests ---------------------------------------------------------------------------

  Request make(Request::Kind kind, std::size_t step, const std::string& text)
  {
    Request r;
    r.id = next_id++;
    r.kind = kind;
    r.step = step;
    if (step != kNoStep)
    {
      r.step_id = runs[step].st.id;
      r.phase = runs[step].spec.phase;
    }
    else
      r.phase = last_phase;
    r.text = text;
    return r;
  }

  void control(Request::Kind kind, const std::string& text)
  {
    Request r = make(kind, current ? *current : kNoStep, text);
    controls[r.id] = kind;
    queue.push_back(r);
  }

  void issue(Request r, const std::string& stage, std::vector<Request>& out)
  {
    outstanding = Outstanding{r.id, r.kind, r.step, r.tool, r.holder};
    if (r.step != kNoStep)
    {
      Run& run = runs[r.step];
      run.st.state = StepState::Running;
      run.st.stage = stage;
      run.st.reason.clear();
      run.reported.clear();
    }
    out.push_back(std::move(r));
  }

  void abandonOutstanding()
  {
    if (outstanding)
      abandoned[outstanding->id] = outstanding->kind;
    outstanding.reset();
  }

  // --- steps ------------------------------------------------------------------------------

  void resetRun(Run& r)
  {
    r.held = false;
    r.awaiting_tool = r.awaiting_closed = r.awaiting_open = r.awaiting_phase = false;
    r.operator_awaited = false;
    r.reported.clear();
    r.st.stage.clear();
    r.st.reason.clear();
    r.st.progress = 0.0;
  }

  void activate(std::size_t i, double now)
  {
    Run& r = runs[i];
    resetRun(r);
    current = i;
    r.st.state = StepState::Running;
    r.st.stage = r.spec.robot() ? "conditions" : "phase";
    r.st.started_s = now;
    r.st.ended_s = -1.0;
    ++r.st.runs;
    last_phase = r.spec.phase;
    std::string text = std::string("started: ") + phaseName(r.spec.phase);
    if (r.spec.robot())
      text += ", " + r.spec.tool + (r.spec.holder.empty() ? "" : " with " + r.spec.holder) + ", " + r.spec.module +
              "." + r.spec.procedure;
    else if (!r.spec.description.empty())
      text += ", " + r.spec.description;
    if (r.st.runs > 1)
      text += " (run " + std::to_string(r.st.runs) + ")";
    event(now, SessionEvent::Kind::StepStarted, i, "info", text, r.spec.values());
  }

  void endStep(std::size_t i, StepState s, double now, const std::string& severity, const std::string& text)
  {
    Run& r = runs[i];
    r.st.state = s;
    r.st.ended_s = now;
    if (s == StepState::Done)
    {
      r.st.progress = 1.0;
      r.st.reason.clear();
      r.st.stage.clear();
    }
    event(now, SessionEvent::Kind::StepEnded, i, severity, text, r.spec.values());
    if (current && *current == i)
      current.reset();
  }

  std::optional<std::size_t> nextCandidate() const
  {
    for (std::size_t i : order)
      if (runs[i].st.selected && runs[i].st.state == StepState::Pending)
        return i;
    return std::nullopt;
  }

  /// After a step ended ok: the next step (Cascade), the wait for start (Single), or the end.
  void advance(double now)
  {
    current.reset();
    if (state == SessionState::Paused)
      return;  // resume() goes on
    const auto next = nextCandidate();
    if (!next)
    {
      finish(now);
      return;
    }
    if (modality == Modality::Single)
    {
      setState(SessionState::Loaded, now, "step '" + runs[*next].st.id + "' is next: start runs it");
      return;
    }
    activate(*next, now);
  }

  void finish(double now)
  {
    if (!strategy.home_procedure.empty() && !homing_done)
    {
      homing = true;
      setState(SessionState::Running, now, "homing");
      return;
    }
    homing = false;
    setState(SessionState::Finished, now, "all steps done");
  }

  /// The step is blocked; a new reason is reported once (a warning for a condition the cell must
  /// fix, info for the routine wait until the view confirms a completed request).
  void wait(Run& r, const std::string& stage, const std::string& reason, double now, bool routine = false)
  {
    r.st.state = StepState::Waiting;
    r.st.stage = stage;
    r.st.reason = reason;
    if (r.reported != reason)
    {
      r.reported = reason;
      message(now, r.st.index, routine ? "info" : "warning", "waits: " + reason);
    }
  }

  void waitForMotion(Run& r, const std::string& stage, const CellView& v, double now)
  {
    const std::string safety = safetyBlock(v);
    wait(r, stage, safety.empty() ? motionBlock(v) : safety, now, safety.empty());
  }

  void stageProgress(Run& r, double base) { r.st.progress = std::max(r.st.progress, base); }

  void evaluateRobot(std::size_t i, double now, std::vector<Request>& out)
  {
    Run& r = runs[i];
    const StepSpec& s = r.spec;
    const std::string phase = phaseName(s.phase);
    const bool collaborative = isCollaborative(s.phase);
    if (!view.tool_on_flange.empty() && !view.holder_on_flange.empty())
      holder_on_tool[view.tool_on_flange] = view.holder_on_flange;

    // (1) conditions
    const bool on_flange = view.tool_on_flange == s.tool;
    if (!r.awaiting_tool && !on_flange && !view.depot.count(s.tool))
      return wait(r, "conditions", "tool '" + s.tool + "' is not in the depot", now);
    const auto mounted = holder_on_tool.find(s.tool);
    const bool holder_mounted = s.holder.empty() || (mounted != holder_on_tool.end() && mounted->second == s.holder);
    if (!r.awaiting_tool && !holder_mounted && !view.warehouse.count(s.holder))
      return wait(r, "conditions", "holder '" + s.holder + "' is not in the warehouse", now);
    if (!collaborative && view.persons_in_cabin > 0)
      return wait(r, "conditions", persons(view.persons_in_cabin) + " in the cabin: " + phase + " needs it empty", now);

    // (2) tool change
    if (!on_flange || !holder_mounted)
    {
      stageProgress(r, kToolChangeProgress);
      if (r.awaiting_tool)
        return wait(r, "tool change",
                    "waiting for tool '" + s.tool + "' on the flange (the cell shows " +
                        (view.tool_on_flange.empty() ? std::string("none") : "'" + view.tool_on_flange + "'") + ")",
                    now, true);
      if (!motionBlock(view).empty())
        return waitForMotion(r, "tool change", view, now);
      Request q = make(Request::Kind::ChangeTool, i,
                       "mount " + s.tool + (s.holder.empty() ? "" : " with " + s.holder) + " for step '" + s.id + "'");
      q.tool = s.tool;
      q.holder = s.holder;
      return issue(std::move(q), "tool change", out);
    }
    r.awaiting_tool = false;

    // (3) doors
    if (!collaborative)
    {
      if (!view.all_doors_closed)
      {
        stageProgress(r, kDoorsProgress);
        if (r.awaiting_closed)
          return wait(r, "doors", "waiting for all doors to close (" + phase + " needs them closed)", now, true);
        return issue(make(Request::Kind::CloseDoors, i, phase + " needs all doors closed"), "doors", out);
      }
      r.awaiting_closed = false;
    }

    // (4) phase
    if (view.safety_phase != phase)
    {
      stageProgress(r, kPhaseProgress);
      if (r.awaiting_phase)
        return wait(r, "phase",
                    "waiting for the safety manager to confirm phase " + phase + " (it reports " +
                        (view.safety_phase.empty() ? std::string("none") : view.safety_phase) + ")",
                    now, true);
      Request q = make(Request::Kind::SetPhase, i, "phase " + phase + " for step '" + s.id + "'");
      return issue(std::move(q), "phase", out);
    }
    r.awaiting_phase = false;

    // (5) executing
    stageProgress(r, kExecutingProgress);
    if (!motionBlock(view).empty())
      return waitForMotion(r, "executing", view, now);
    const bool qa = s.phase == Phase::QA;
    Request q = make(qa ? Request::Kind::Measure : Request::Kind::RunProcedure, i,
                     s.module + "." + s.procedure + (qa ? ": scan and record the measurement" : ""));
    q.tool = s.tool;
    q.holder = s.holder;
    q.module = s.module;
    q.procedure = s.procedure;
    q.parameters = s.values();
    issue(std::move(q), "executing", out);
  }

  void evaluateOperator(std::size_t i, double now, std::vector<Request>& out)
  {
    Run& r = runs[i];
    const std::string phase = phaseName(r.spec.phase);
    if (view.safety_phase != phase)
    {
      if (r.awaiting_phase)
        return wait(r, "phase",
                    "waiting for the safety manager to confirm phase " + phase + " (it reports " +
                        (view.safety_phase.empty() ? std::string("none") : view.safety_phase) + ")",
                    now, true);
      return issue(make(Request::Kind::SetPhase, i, "phase " + phase + " for step '" + r.spec.id + "'"), "phase", out);
    }
    r.awaiting_phase = false;
    if (!view.entry_doors_open)
    {
      stageProgress(r, kOperatorDoorsProgress);
      if (r.awaiting_open)
        return wait(r, "doors", "waiting for the entry doors to open", now, true);
      return issue(make(Request::Kind::OpenDoors, i, "open the entry doors for the operator (" + phase + ")"), "doors",
                   out);
    }
    r.awaiting_open = false;
    if (r.operator_awaited)
      return;
    stageProgress(r, kOperatorWorkProgress);
    r.operator_awaited = true;
    std::string text = r.spec.description.empty() ? std::string(r.spec.phase == Phase::SO ? "set-up" : "manual finishing")
                                                  : r.spec.description;
    text += ": confirm when done and the cabin is empty";
    issue(make(Request::Kind::AwaitOperator, i, text), "operator", out);
    setState(SessionState::AwaitingConfirm, now, "step '" + r.spec.id + "': the operator works");
  }

  void clearForRetry(Run& r)
  {
    r.held = false;
    r.awaiting_tool = r.awaiting_closed = r.awaiting_open = r.awaiting_phase = false;
    r.reported.clear();
    if (!outstanding)
      r.st.reason.clear();
  }

  bool retryHeld(double now)
  {
    if (!current || !runs[*current].held)
      return false;
    Run& r = runs[*current];
    message(now, *current, "info", "retried by the operator (was: " + r.st.reason + ")");
    clearForRetry(r);
    r.st.state = StepState::Running;
    return true;
  }
};

// -----------------------------------------------------------------------------------------------

Session::Session(Strategy strategy, Modality modality, std::vector<std::size_t> selected) : impl_(new Impl)
{
  Impl& m = *impl_;
  if (strategy.steps.empty())
    throw std::invalid_argument("strategy '" + strategy.name + "' has no steps");
  m.strategy = std::move(strategy);
  m.modality = modality;
  const std::size_t n = m.strategy.steps.size();
  for (std::size_t i : selected)
    if (i >= n)
      throw std::invalid_argument("step " + std::to_string(i) + " is not in strategy '" + m.strategy.name + "' (" +
                                  std::to_string(n) + " steps)");
  for (std::size_t i = 0; i < n; ++i)
  {
    Impl::Run r;
    r.spec = m.strategy.steps[i];
    r.st.index = i;
    r.st.id = r.spec.id;
    r.st.phase = r.spec.phase;
    r.st.selected = selected.empty() || std::find(selected.begin(), selected.end(), i) != selected.end();
    r.st.state = r.st.selected ? StepState::Pending : StepState::Skipped;
    m.runs.push_back(std::move(r));
    m.order.push_back(i);
  }
}

Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

const Strategy& Session::strategy() const { return impl_->strategy; }

bool Session::start(double now, std::string* why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (m.state == SessionState::Loaded)
  {
    m.started = true;
    const auto next = m.nextCandidate();
    if (!next)
    {
      m.finish(now);
      return true;
    }
    m.setState(SessionState::Running, now, "step '" + m.runs[*next].st.id + "'");
    m.activate(*next, now);
    return true;
  }
  if ((m.state == SessionState::Running || m.state == SessionState::Intervention) && m.retryHeld(now))
    return true;
  if (m.state == SessionState::Paused)
    refuse(why, "the session is paused: resume it");
  else if (terminal(m.state))
    refuse(why, std::string("the session is ") + sessionStateName(m.state));
  else if (m.state == SessionState::AwaitingConfirm)
    refuse(why, "the operator works: confirm once the cabin is empty");
  else
    refuse(why, "the session is already running");
  return false;
}

bool Session::pause(double now, std::string* why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (m.state != SessionState::Running && m.state != SessionState::Intervention)
  {
    if (m.state == SessionState::Paused)
      refuse(why, "the session is already paused");
    else if (m.state == SessionState::Loaded)
      refuse(why, "nothing is running (start runs the next step)");
    else if (m.state == SessionState::AwaitingConfirm)
      refuse(why, "the operator works: confirm once the cabin is empty");
    else
      refuse(why, std::string("the session is ") + sessionStateName(m.state));
    return false;
  }
  if (m.outstanding && isMotion(m.outstanding->kind))
  {
    m.control(Request::Kind::PauseMotion, "paused by the operator");
    m.motion_paused = true;
  }
  m.before_pause = m.state;
  m.setState(SessionState::Paused, now, "by the operator");
  if (m.current)
  {
    Impl::Run& r = m.runs[*m.current];
    r.st.state = StepState::Paused;
    if (!r.held)
      r.st.reason = "paused by the operator";
  }
  return true;
}

bool Session::resume(double now, std::string* why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (m.state == SessionState::Paused)
  {
    if (m.motion_paused)
    {
      m.control(Request::Kind::ResumeMotion, "resumed by the operator");
      m.motion_paused = false;
    }
    m.setState(m.before_pause, now, "resumed by the operator");
    if (m.current)
    {
      Impl::Run& r = m.runs[*m.current];
      m.clearForRetry(r);
      r.st.state = StepState::Running;
    }
    else if (!m.homing)
      m.advance(now);  // the step ended during the pause
    return true;
  }
  if ((m.state == SessionState::Running || m.state == SessionState::Intervention) && m.retryHeld(now))
    return true;
  refuse(why, std::string("the session is not paused (it is ") + sessionStateName(m.state) + ") and no step is held");
  return false;
}

bool Session::intervene(double now, std::string* why)
{
  Impl& m = *impl_;
  m.last_now = now;
  const bool paused_robot = m.state == SessionState::Paused && m.before_pause == SessionState::Running;
  if (m.state != SessionState::Running && !paused_robot)
  {
    if (m.state == SessionState::Intervention || m.state == SessionState::AwaitingConfirm ||
        m.state == SessionState::Paused)
      refuse(why, "an operator step is in progress");
    else
      refuse(why, std::string("no step is running (the session is ") + sessionStateName(m.state) + ")");
    return false;
  }
  if (!m.current)
  {
    refuse(why, m.homing ? "the session is homing: no step to interrupt" : "no step is running");
    return false;
  }
  const std::size_t cur = *m.current;
  if (!m.runs[cur].spec.robot())
  {
    refuse(why, "step '" + m.runs[cur].st.id + "' is the operator's already");
    return false;
  }
  if ((m.outstanding && isMotion(m.outstanding->kind)) || m.motion_paused)
    m.control(Request::Kind::StopMotion, "intervention: the operator enters for manual finishing");
  m.motion_paused = false;
  m.abandonOutstanding();

  Impl::Run& r = m.runs[cur];
  m.endStep(cur, StepState::Interrupted, now, "warning", "interrupted for a manual intervention");
  m.resetRun(r);

  Impl::Run mf;
  mf.spec.id = "intervention_" + std::to_string(++m.interventions);
  mf.spec.phase = Phase::MF;
  mf.spec.description = "manual intervention during step '" + r.st.id + "'";
  mf.st.index = m.runs.size();
  mf.st.id = mf.spec.id;
  mf.st.phase = Phase::MF;
  mf.st.intervention = true;
  mf.st.interrupted = cur;
  mf.st.selected = true;
  mf.st.state = StepState::Pending;
  const std::size_t index = mf.st.index;
  m.runs.push_back(std::move(mf));
  m.order.insert(std::find(m.order.begin(), m.order.end(), cur), index);
  m.current = index;
  m.setState(SessionState::Intervention, now, "during step '" + m.runs[cur].st.id + "'");
  m.activate(index, now);
  return true;
}

bool Session::confirm(double now, std::string* why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (m.state != SessionState::AwaitingConfirm || !m.current)
  {
    refuse(why, "no operator step awaits confirmation");
    return false;
  }
  if (m.view.persons_in_cabin > 0)
  {
    refuse(why, persons(m.view.persons_in_cabin) + " still in the cabin: confirm once everybody has left");
    return false;
  }
  if (m.outstanding)  // the AwaitOperator the executor has not completed: not needed any more
    m.abandonOutstanding();
  const std::size_t cur = *m.current;
  const bool intervention = m.runs[cur].st.intervention;
  const std::size_t interrupted = m.runs[cur].st.interrupted;
  m.endStep(cur, StepState::Done, now, "info", "done: confirmed by the operator");
  if (intervention)
  {
    m.runs[interrupted].st.state = StepState::Pending;
    m.current = interrupted;
    m.setState(SessionState::Running, now, "step '" + m.runs[interrupted].st.id + "' again from its beginning");
    m.activate(interrupted, now);
  }
  else
  {
    m.setState(SessionState::Running, now);
    m.advance(now);
  }
  return true;
}

bool Session::abort(double now, const std::string& why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (terminal(m.state))
    return false;
  if (m.started)
    m.control(Request::Kind::StopMotion, "aborted: " + why);
  m.motion_paused = false;
  m.abandonOutstanding();
  if (m.current)
  {
    m.runs[*m.current].st.reason = "aborted: " + why;
    m.endStep(*m.current, StepState::Failed, now, "error", "aborted: " + why);
  }
  for (auto& r : m.runs)
    if (r.st.state == StepState::Pending)
      r.st.state = StepState::Skipped;
  m.homing = false;
  m.end_reason = "aborted: " + why;
  m.setState(SessionState::Aborted, now, why);
  return true;
}

void Session::stopOnError(double now, const std::string& why)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (m.state == SessionState::Stopped)
  {
    m.message(now, kNoStep, "error", "stopped already; also: " + why);
    return;
  }
  m.control(Request::Kind::StopMotion, "stopped on an error: " + why);
  m.motion_paused = false;
  m.abandonOutstanding();
  if (m.current)
  {
    m.runs[*m.current].st.reason = "stopped: " + why;
    m.endStep(*m.current, StepState::Failed, now, "error", "stopped on an error: " + why);
  }
  m.homing = false;
  m.end_reason = "stopped: " + why;
  m.setState(SessionState::Stopped, now, why);
}

bool Session::setParameter(std::size_t step, const std::string& name, double value, bool may_edit_fixed,
                           std::string* why)
{
  Impl& m = *impl_;
  if (step >= m.runs.size())
  {
    refuse(why, "no step " + std::to_string(step));
    return false;
  }
  Impl::Run& r = m.runs[step];
  const std::string sid = "step '" + r.st.id + "'";
  if (terminal(m.state))
  {
    refuse(why, std::string("the session is ") + sessionStateName(m.state));
    return false;
  }
  if ((m.current && *m.current == step) || isCurrentState(r.st.state))
  {
    refuse(why, sid + " is running: change it before it starts");
    return false;
  }
  if (r.st.state != StepState::Pending && r.st.state != StepState::Interrupted)
  {
    refuse(why, sid + " is " + stepStateName(r.st.state) + ": it will not run again");
    return false;
  }
  ParameterSpec* p = r.spec.parameter(name);
  if (!p)
  {
    refuse(why, sid + " has no parameter '" + name + "'");
    return false;
  }
  const std::string pid = "parameter '" + name + "' of " + sid;
  if (!p->editable && !may_edit_fixed)
  {
    refuse(why, pid + " is fixed by the strategy (a supervisor may change it)");
    return false;
  }
  if (!std::isfinite(value) || (p->integer && std::floor(value) != value))
  {
    refuse(why, pid + ": " + formatValue(value) + " is not a whole number");
    return false;
  }
  const double lo = may_edit_fixed ? p->hard_min : p->min;
  const double hi = may_edit_fixed ? p->hard_max : p->max;
  if (value < lo || value > hi)
  {
    refuse(why, pid + ": " + formatValue(value) + " is outside " +
                    (may_edit_fixed ? "the catalogue's hard limits " : "the strategy's limits ") + formatValue(lo) +
                    ".." + formatValue(hi) + (p->unit.empty() ? "" : " " + p->unit) +
                    (may_edit_fixed ? "" : " (a supervisor may go up to " + formatValue(p->hard_min) + ".." +
                                               formatValue(p->hard_max) + ")"));
    return false;
  }
  const double old = p->value;
  p->value = value;
  m.event(m.last_now, SessionEvent::Kind::Message, step, "info",
          "parameter '" + name + "': " + formatValue(old) + " -> " + formatValue(value) +
              (may_edit_fixed ? " (supervisor)" : " (operator)"),
          r.spec.values());
  return true;
}

std::vector<Request> Session::update(const CellView& view, double now)
{
  Impl& m = *impl_;
  m.view = view;
  m.last_now = now;
  std::vector<Request> out;
  out.swap(m.queue);
  if (m.state != SessionState::Running && m.state != SessionState::Intervention)
    return out;
  if (m.outstanding)
  {
    // Informative: a safety stop while the robot is on its way.
    if (m.current && isMotion(m.outstanding->kind))
      m.runs[*m.current].st.reason = safetyBlock(view);
    return out;
  }
  if (m.homing)
  {
    if (!motionBlock(view).empty())
      return out;
    Request q = m.make(Request::Kind::RunProcedure, kNoStep, "homing at the end of the session");
    q.module = m.strategy.home_module;
    q.procedure = m.strategy.home_procedure;
    m.issue(std::move(q), "homing", out);
    m.message(now, kNoStep, "info", "homing: " + m.strategy.home_module + "." + m.strategy.home_procedure);
    return out;
  }
  if (!m.current)
    return out;
  Impl::Run& r = m.runs[*m.current];
  if (r.held)
    return out;
  if (r.spec.robot())
    m.evaluateRobot(*m.current, now, out);
  else
    m.evaluateOperator(*m.current, now, out);
  return out;
}

void Session::complete(std::uint64_t request_id, bool ok, const std::string& message, double now)
{
  Impl& m = *impl_;
  m.last_now = now;
  if (!m.outstanding || m.outstanding->id != request_id)
  {
    const auto control = m.controls.find(request_id);
    if (control != m.controls.end())
    {
      if (!ok)
        m.message(now, m.current ? *m.current : kNoStep, control->second == Request::Kind::StopMotion ? "error" : "warning",
                  std::string(requestKindName(control->second)) + " failed: " + message);
      m.controls.erase(control);
      return;
    }
    const auto gone = m.abandoned.find(request_id);
    if (gone != m.abandoned.end())
    {
      m.message(now, kNoStep, "info",
                "request " + std::to_string(request_id) + " (" + requestKindName(gone->second) +
                    ") completed after it was abandoned: ignored");
      m.abandoned.erase(gone);
      return;
    }
    m.message(now, kNoStep, "warning",
              "a completion for unknown request " + std::to_string(request_id) + " ignored" +
                  (message.empty() ? "" : " (" + message + ")"));
    return;
  }
  const Impl::Outstanding o = *m.outstanding;
  m.outstanding.reset();

  if (o.step == kNoStep)  // the homing
  {
    m.homing = false;
    m.homing_done = true;
    if (!ok)
      m.message(now, kNoStep, "warning", "homing failed: " + message);
    if (!terminal(m.state))
      m.setState(SessionState::Finished, now, ok ? "all steps done" : "all steps done (homing failed)");
    return;
  }

  Impl::Run& r = m.runs[o.step];
  if (!ok)
  {
    r.held = true;
    if (r.st.state != StepState::Paused)
      r.st.state = StepState::Waiting;
    r.st.reason = message.empty() ? std::string(requestKindName(o.kind)) + " failed" : message;
    m.message(now, o.step, "warning",
              std::string(requestKindName(o.kind)) + " failed: " + r.st.reason + " (resume or start retries)");
    if (o.kind == Request::Kind::AwaitOperator)
    {
      r.operator_awaited = false;
      if (m.state == SessionState::AwaitingConfirm)
        m.setState(r.st.intervention ? SessionState::Intervention : SessionState::Running, now, r.st.reason);
    }
    return;
  }
  switch (o.kind)
  {
    case Request::Kind::ChangeTool:
      m.holder_on_tool[o.tool] = o.holder;
      r.awaiting_tool = true;
      break;
    case Request::Kind::CloseDoors:
      r.awaiting_closed = true;
      break;
    case Request::Kind::OpenDoors:
      r.awaiting_open = true;
      break;
    case Request::Kind::SetPhase:
      r.awaiting_phase = true;
      break;
    case Request::Kind::RunProcedure:
    case Request::Kind::Measure:
      m.endStep(o.step, StepState::Done, now, "info", message.empty() ? "done" : "done: " + message);
      if (m.state == SessionState::Paused)
        m.current.reset();
      else
        m.advance(now);
      break;
    case Request::Kind::AwaitOperator:  // shown; the operator's confirm() ends the step
    default:
      break;
  }
}

void Session::reportProgress(std::uint64_t request_id, double fraction)
{
  Impl& m = *impl_;
  if (!m.outstanding || m.outstanding->id != request_id || m.outstanding->step == kNoStep ||
      (m.outstanding->kind != Request::Kind::RunProcedure && m.outstanding->kind != Request::Kind::Measure) ||
      !std::isfinite(fraction))
    return;
  fraction = std::min(1.0, std::max(0.0, fraction));
  Impl::Run& r = m.runs[m.outstanding->step];
  r.st.progress = std::max(r.st.progress, kExecutingProgress + (1.0 - kExecutingProgress) * fraction);
}

void Session::restoreDone(const std::vector<std::size_t>& done_steps)
{
  Impl& m = *impl_;
  if (m.started || m.state != SessionState::Loaded)
    throw std::logic_error("restoreDone: the session has started already");
  for (std::size_t i : done_steps)
    if (i >= m.strategy.steps.size())
      throw std::out_of_range("restoreDone: no step " + std::to_string(i) + " in strategy '" + m.strategy.name + "'");
  for (std::size_t i : done_steps)
  {
    Impl::Run& r = m.runs[i];
    r.st.state = StepState::Done;
    r.st.progress = 1.0;
    m.message(m.last_now, i, "info", "done before a restart (restored)");
  }
}

SessionStatus Session::status() const
{
  const Impl& m = *impl_;
  SessionStatus s;
  s.state = m.state;
  s.modality = m.modality;
  s.order = m.order;
  s.current = m.current;
  s.homing = m.homing;
  double sum = 0.0;
  int count = 0;
  for (const auto& r : m.runs)
  {
    StepStatus st = r.st;
    st.parameters = r.spec.values();
    if (!st.intervention && st.selected)
    {
      sum += st.state == StepState::Done ? 1.0 : st.progress;
      ++count;
    }
    s.steps.push_back(std::move(st));
  }
  s.progress = count ? sum / count : 0.0;

  const auto next = m.nextCandidate();
  switch (m.state)
  {
    case SessionState::Loaded:
      s.reason = next ? "start runs step '" + m.runs[*next].st.id + "'" : "nothing left to run: start finishes";
      break;
    case SessionState::Running:
    case SessionState::Intervention:
      if (m.homing)
        s.reason = "homing: " + m.strategy.home_module + "." + m.strategy.home_procedure;
      else if (m.current)
      {
        const auto& r = m.runs[*m.current];
        s.reason = "step '" + r.st.id + "': " + (r.st.reason.empty() ? r.st.stage : r.st.reason);
      }
      break;
    case SessionState::Paused:
      s.reason = "paused by the operator";
      break;
    case SessionState::AwaitingConfirm:
      s.reason = "the operator works: confirm once the cabin is empty";
      if (m.view.persons_in_cabin > 0)
        s.reason += " (" + persons(m.view.persons_in_cabin) + " inside)";
      break;
    case SessionState::Finished:
      s.reason = "all steps done";
      break;
    case SessionState::Aborted:
    case SessionState::Stopped:
      s.reason = m.end_reason;
      break;
  }
  return s;
}

std::vector<SessionEvent> Session::takeEvents()
{
  std::vector<SessionEvent> out;
  out.swap(impl_->events);
  return out;
}

CellView freshView(const CellView& latest, const InputArrivals& arrivals, double now_s, double max_age_s,
                   std::vector<std::string>* stale)
{
  CellView v = latest;
  auto silent = [&](double arrival_s, const char* name) {
    const bool is = arrival_s < 0.0 || !(now_s - arrival_s <= max_age_s);
    if (is && stale)
    {
      char age[48];
      if (arrival_s < 0.0)
        std::snprintf(age, sizeof(age), "never heard");
      else
        std::snprintf(age, sizeof(age), "%.1f s old", now_s - arrival_s);
      stale->push_back(std::string(name) + " " + age);
    }
    return is;
  };
  if (silent(arrivals.scanners_s, "scanner_zones/state"))
    v.persons_in_cabin = std::max(1, v.persons_in_cabin);
  if (silent(arrivals.cell_io_s, "cell/io"))
  {
    v.all_doors_closed = false;
    v.entry_doors_open = false;
    v.depot.clear();
  }
  if (silent(arrivals.safety_state_s, "safety/state"))
    v.safety_state.clear();
  return v;
}

}  // namespace cell_process
