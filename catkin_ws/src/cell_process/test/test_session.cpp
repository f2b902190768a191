// The session state machine, driven as the executor would: a fake cell applies each request to
// the CellView and completes it; time and views are fed by the test (no sleeping, no threads).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "cell_process/session.h"

using namespace cell_process;
using Kind = Request::Kind;

namespace
{

const std::string kPackage = CELL_PROCESS_SOURCE_DIR;

const Catalogue& catalogue()
{
  static const Catalogue c = Catalogue::load(kPackage + "/../cell_description/config/process/parameters.yaml");
  return c;
}

const Strategy& shipped()
{
  static const Strategy s = loadStrategy(kPackage + "/strategies/mould_insert_A.yaml", catalogue());
  return s;
}

// Stable indices of the shipped strategy's steps.
constexpr std::size_t kQaInitial = 0, kAf1 = 1, kQaAfterAf = 2, kFp1 = 3, kQaFinal = 4;

std::string describe(const Request& r)
{
  std::string d = requestKindName(r.kind);
  switch (r.kind)
  {
    case Kind::SetPhase:
      d += std::string(" ") + phaseName(r.phase);
      break;
    case Kind::ChangeTool:
      d += " " + r.tool + (r.holder.empty() ? "" : "+" + r.holder);
      break;
    case Kind::RunProcedure:
    case Kind::Measure:
      d += " " + r.module + "." + r.procedure;
      break;
    default:
      break;
  }
  return d;
}

/// A well-behaved cell and executor: each request is carried out at once (the view follows) and
/// completed ok, unless its kind is in `hold` (then it stays out, in `open`, for the test to finish).
struct Cell
{
  Session session;
  CellView view;
  double t = 0.0;
  std::vector<Request> log;   // every request, in order
  std::vector<Request> open;  // held back, not completed
  std::set<Kind> hold;
  bool follow = true;  // the view follows the requests

  explicit Cell(Session s) : session(std::move(s))
  {
    view.depot = {"spindle", "fluidjet_lance", "qa_head"};
    view.warehouse = {"af_holder_p120", "af_holder_p400", "af_holder_p800"};
    view.all_doors_closed = false;
    view.entry_doors_open = true;
    view.safety_phase = "MF";  // the safety manager's initial phase
    view.safety_state = "FULL_SPEED";
  }

  void apply(const Request& r)
  {
    if (!follow)
      return;
    switch (r.kind)
    {
      case Kind::ChangeTool:
        if (!view.tool_on_flange.empty())
          view.depot.insert(view.tool_on_flange);
        view.depot.erase(r.tool);
        view.tool_on_flange = r.tool;
        break;
      case Kind::CloseDoors:
        view.all_doors_closed = true;
        view.entry_doors_open = false;
        break;
      case Kind::OpenDoors:
        view.all_doors_closed = false;
        view.entry_doors_open = true;
        break;
      case Kind::SetPhase:
        view.safety_phase = phaseName(r.phase);
        break;
      default:
        break;
    }
  }

  /// One update: the requests it gave.
  std::vector<Request> tick()
  {
    t += 0.1;
    std::vector<Request> out = session.update(view, t);
    for (const Request& r : out)
    {
      log.push_back(r);
      if (hold.count(r.kind))
      {
        open.push_back(r);
        continue;
      }
      apply(r);
      session.complete(r.id, true, "", t);
    }
    return out;
  }

  /// Ticks until pred() holds (true) or max ticks passed (false).
  bool runUntil(const std::function<bool()>& pred, int max = 400)
  {
    for (int i = 0; i < max; ++i)
    {
      if (pred())
        return true;
      tick();
    }
    return pred();
  }

  SessionState state() const { return session.status().state; }
  StepStatus step(std::size_t i) const { return session.status().steps.at(i); }

  /// The held request of this kind (the latest); fails the test if none.
  Request take(Kind kind)
  {
    for (auto it = open.rbegin(); it != open.rend(); ++it)
      if (it->kind == kind)
      {
        Request r = *it;
        open.erase(std::next(it).base());
        return r;
      }
    ADD_FAILURE() << "no open " << requestKindName(kind) << " request";
    return Request{};
  }

  std::vector<std::string> described(std::size_t from = 0) const
  {
    std::vector<std::string> out;
    for (std::size_t i = from; i < log.size(); ++i)
      out.push_back(describe(log[i]));
    return out;
  }

  bool finished() const { return state() == SessionState::Finished; }
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(contains((text), (part))) << "text: " << (text)

std::size_t countKind(const std::vector<Request>& requests, Kind kind)
{
  return static_cast<std::size_t>(
      std::count_if(requests.begin(), requests.end(), [&](const Request& r) { return r.kind == kind; }));
}

}  // namespace

TEST(Session, CascadeRunsTheShippedStrategyInOrder)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  EXPECT_EQ(cell.state(), SessionState::Loaded);
  EXPECT_TRUE(cell.tick().empty());  // nothing before start
  ASSERT_TRUE(cell.session.start(cell.t));
  // The doors must be closed when the safety manager is asked for AF or FP.
  bool doors_closed_at_phase = true;
  ASSERT_TRUE(cell.runUntil([&] {
    if (!cell.log.empty() && cell.log.back().kind == Kind::SetPhase &&
        (cell.log.back().phase == Phase::AF || cell.log.back().phase == Phase::FP) && !cell.view.all_doors_closed)
      doors_closed_at_phase = false;
    return cell.finished();
  }));
  const std::vector<std::string> expected = {
      // qa_initial: the QA head, phase QA (doors may stay open), the scan with its measurement
      "ChangeTool qa_head", "SetPhase QA", "Measure qa_scan.qa_grid",
      // af_1: spindle with its P400 holder, doors closed, then phase AF
      "ChangeTool spindle+af_holder_p400", "CloseDoors", "SetPhase AF", "RunProcedure af_pass.af_pass",
      "ChangeTool qa_head", "SetPhase QA", "Measure qa_scan.qa_grid",
      // fp_1: the doors are still closed: no CloseDoors
      "ChangeTool fluidjet_lance", "SetPhase FP", "RunProcedure fp_pass.fp_pass",
      "ChangeTool qa_head", "SetPhase QA", "Measure qa_scan.qa_grid",
      // the end of the session
      "RunProcedure home.home"};
  EXPECT_EQ(cell.described(), expected);
  EXPECT_TRUE(doors_closed_at_phase);

  // Request contents: parameters, steps, ids.
  const Request& measure = cell.log[2];
  EXPECT_EQ(measure.step, kQaInitial);
  EXPECT_EQ(measure.step_id, "qa_initial");
  EXPECT_EQ(measure.parameters, (ParameterValues{{"grid_rows", 6}, {"grid_cols", 8}}));
  const Request& af = cell.log[6];
  EXPECT_EQ(af.step, kAf1);
  EXPECT_EQ(af.phase, Phase::AF);
  EXPECT_EQ(af.parameters.at("feed_mm_s"), 80);
  EXPECT_EQ(af.parameters.at("abrasive_grade"), 400);
  EXPECT_EQ(cell.log.back().step, kNoStep);
  for (std::size_t i = 1; i < cell.log.size(); ++i)
    EXPECT_GT(cell.log[i].id, cell.log[i - 1].id);

  const SessionStatus st = cell.session.status();
  EXPECT_DOUBLE_EQ(st.progress, 1.0);
  EXPECT_FALSE(st.current);
  for (const auto& s : st.steps)
  {
    EXPECT_EQ(s.state, StepState::Done) << s.id;
    EXPECT_EQ(s.runs, 1) << s.id;
    EXPECT_GE(s.ended_s, s.started_s) << s.id;
  }
  // Events: each step started and ended once, in order.
  std::vector<std::string> started, ended;
  for (const auto& e : cell.session.takeEvents())
  {
    if (e.kind == SessionEvent::Kind::StepStarted)
      started.push_back(e.step_id);
    if (e.kind == SessionEvent::Kind::StepEnded)
      ended.push_back(e.step_id);
  }
  const std::vector<std::string> ids = {"qa_initial", "af_1", "qa_after_af", "fp_1", "qa_final"};
  EXPECT_EQ(started, ids);
  EXPECT_EQ(ended, ids);
  EXPECT_TRUE(cell.session.takeEvents().empty());  // drained
  // Nothing more happens.
  EXPECT_TRUE(cell.tick().empty());
  std::string why;
  EXPECT_FALSE(cell.session.start(cell.t, &why));
  EXPECT_CONTAINS(why, "finished");
}

TEST(Session, SingleRunsOnlyTheChosenSteps)
{
  Cell cell(Session(shipped(), Modality::Single, {kFp1, kAf1}));
  EXPECT_EQ(cell.step(kQaInitial).state, StepState::Skipped);
  ASSERT_TRUE(cell.session.start(cell.t));
  std::string why;
  EXPECT_FALSE(cell.session.start(cell.t, &why));
  EXPECT_CONTAINS(why, "already running");
  ASSERT_TRUE(cell.runUntil([&] { return cell.step(kAf1).state == StepState::Done; }));
  // Single: after af_1 the session waits for start, whatever the ticks.
  for (int i = 0; i < 20; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.state(), SessionState::Loaded);
  EXPECT_EQ(cell.step(kFp1).state, StepState::Pending);
  EXPECT_CONTAINS(cell.session.status().reason, "fp_1");
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  EXPECT_EQ(cell.described(),
            (std::vector<std::string>{"ChangeTool spindle+af_holder_p400", "CloseDoors", "SetPhase AF",
                                      "RunProcedure af_pass.af_pass", "ChangeTool fluidjet_lance", "SetPhase FP",
                                      "RunProcedure fp_pass.fp_pass", "RunProcedure home.home"}));
  for (std::size_t i : {kQaInitial, kQaAfterAf, kQaFinal})
    EXPECT_EQ(cell.step(i).state, StepState::Skipped);
  EXPECT_DOUBLE_EQ(cell.session.status().progress, 1.0);
  EXPECT_THROW(Session(shipped(), Modality::Single, {7}), std::invalid_argument);
}

TEST(Session, MissingToolBlocksTheStepNamingIt)
{
  Cell cell(Session(shipped(), Modality::Single, {kFp1}));
  cell.view.depot.erase("fluidjet_lance");  // out for service
  ASSERT_TRUE(cell.session.start(cell.t));
  for (int i = 0; i < 10; ++i)
    EXPECT_TRUE(cell.tick().empty());
  const StepStatus fp = cell.step(kFp1);
  EXPECT_EQ(fp.state, StepState::Waiting);
  EXPECT_EQ(fp.stage, "conditions");
  EXPECT_EQ(fp.reason, "tool 'fluidjet_lance' is not in the depot");
  EXPECT_CONTAINS(cell.session.status().reason, "tool 'fluidjet_lance' is not in the depot");
  // Reported once, not every tick.
  int warnings = 0;
  for (const auto& e : cell.session.takeEvents())
    if (e.kind == SessionEvent::Kind::Message && contains(e.text, "fluidjet_lance"))
    {
      ++warnings;
      EXPECT_EQ(e.severity, "warning");
      EXPECT_EQ(e.step_id, "fp_1");
    }
  EXPECT_EQ(warnings, 1);
  // The lance is back: the step goes on by itself.
  cell.view.depot.insert("fluidjet_lance");
  const auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(describe(out[0]), "ChangeTool fluidjet_lance");
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
}

TEST(Session, MissingHolderBlocksTheStepNamingIt)
{
  Cell cell(Session(shipped(), Modality::Single, {kAf1}));
  cell.view.warehouse.erase("af_holder_p400");
  ASSERT_TRUE(cell.session.start(cell.t));
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kAf1).reason, "holder 'af_holder_p400' is not in the warehouse");
  cell.view.warehouse.insert("af_holder_p400");
  ASSERT_EQ(cell.tick().size(), 1u);
  EXPECT_EQ(describe(cell.log.back()), "ChangeTool spindle+af_holder_p400");
}

TEST(Session, ToolAlreadyOnTheFlangeIsNotChanged)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  cell.view.depot.erase("qa_head");
  cell.view.tool_on_flange = "qa_head";
  cell.view.safety_phase = "QA";
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  EXPECT_EQ(cell.described(), (std::vector<std::string>{"Measure qa_scan.qa_grid", "RunProcedure home.home"}));
}

TEST(Session, AnOpenDoorBlocksAf)
{
  Cell cell(Session(shipped(), Modality::Single, {kAf1}));
  cell.hold = {Kind::CloseDoors};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  // The executor reports the doors closed, but the cell still shows one open.
  cell.session.complete(cell.take(Kind::CloseDoors).id, true, "", cell.t);
  for (int i = 0; i < 10; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kAf1).state, StepState::Waiting);
  EXPECT_EQ(cell.step(kAf1).stage, "doors");
  EXPECT_CONTAINS(cell.step(kAf1).reason, "waiting for all doors to close");
  EXPECT_EQ(countKind(cell.log, Kind::SetPhase), 0u);  // no phase AF with a door open
  cell.view.all_doors_closed = true;
  cell.view.entry_doors_open = false;
  cell.hold.clear();
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "SetPhase AF");
  // A door opened again before the procedure: blocked again, a new CloseDoors.
  cell.hold = {Kind::RunProcedure};
  cell.view.all_doors_closed = false;
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "CloseDoors");
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  EXPECT_EQ(describe(cell.open.back()), "RunProcedure af_pass.af_pass");
  EXPECT_TRUE(cell.view.all_doors_closed);
}

TEST(Session, SomebodyInTheCabinBlocksAf)
{
  Cell cell(Session(shipped(), Modality::Single, {kAf1}));
  cell.view.persons_in_cabin = 1;
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.step(kAf1).state == StepState::Waiting; }));
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kAf1).reason, "1 person is in the cabin: AF needs it empty");
  EXPECT_TRUE(cell.log.empty());
  cell.view.persons_in_cabin = 0;
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
}

TEST(Session, QaRunsWithSomebodyInTheCabin)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  cell.view.persons_in_cabin = 2;  // QA is collaborative
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  EXPECT_EQ(countKind(cell.log, Kind::CloseDoors), 0u);
}

TEST(Session, TheSafetyManagersRefusalIsTheReason)
{
  Cell cell(Session(shipped(), Modality::Single, {kAf1}));
  cell.hold = {Kind::SetPhase};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  const Request set = cell.take(Kind::SetPhase);
  EXPECT_EQ(set.phase, Phase::AF);
  cell.session.complete(set.id, false, "the safety manager refused phase AF: a door is open", cell.t);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Waiting);
  EXPECT_EQ(cell.step(kAf1).reason, "the safety manager refused phase AF: a door is open");
  EXPECT_CONTAINS(cell.session.status().reason, "refused phase AF");
  // Held: no retry by itself.
  const std::size_t before = cell.log.size();
  for (int i = 0; i < 10; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.log.size(), before);
  // The operator retries.
  cell.hold.clear();
  ASSERT_TRUE(cell.session.resume(cell.t));
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "SetPhase AF");
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  // start() retries as well.
  Cell again(Session(shipped(), Modality::Single, {kAf1}));
  again.hold = {Kind::SetPhase};
  ASSERT_TRUE(again.session.start(again.t));
  ASSERT_TRUE(again.runUntil([&] { return !again.open.empty(); }));
  again.session.complete(again.take(Kind::SetPhase).id, false, "refused", again.t);
  ASSERT_TRUE(again.session.start(again.t));
  again.tick();
  EXPECT_EQ(describe(again.log.back()), "SetPhase AF");
}

TEST(Session, PhaseNotYetConfirmedWaits)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  ASSERT_TRUE(cell.session.start(cell.t));
  cell.tick();  // ChangeTool
  cell.follow = false;  // the safety manager is slow
  cell.tick();          // SetPhase, completed ok
  EXPECT_EQ(describe(cell.log.back()), "SetPhase QA");
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_CONTAINS(cell.step(kQaInitial).reason, "waiting for the safety manager to confirm phase QA (it reports MF)");
  cell.view.safety_phase = "QA";
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "Measure qa_scan.qa_grid");
}

TEST(Session, ASafetyStopHoldsBackMotion)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  cell.view.safety_state = "PROTECTIVE_STOP";
  ASSERT_TRUE(cell.session.start(cell.t));
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kQaInitial).reason, "the safety manager is in PROTECTIVE_STOP");
  cell.view.safety_state = "REDUCED_SPEED";
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "ChangeTool qa_head");
  // A program still running (e.g. winding down after a stop) holds back the next motion too.
  cell.view.robot_busy = true;
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "SetPhase QA");  // not a motion
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kQaInitial).reason, "the robot is still running a program");
  cell.view.robot_busy = false;
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "Measure qa_scan.qa_grid");
}

TEST(Session, ASafetyStopWhileExecutingShowsAsTheReason)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  cell.hold = {Kind::Measure};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  cell.view.robot_busy = true;
  cell.tick();
  EXPECT_EQ(cell.step(kQaInitial).reason, "");
  cell.view.safety_state = "PROTECTIVE_STOP";  // somebody came close
  cell.tick();
  EXPECT_EQ(cell.step(kQaInitial).state, StepState::Running);
  EXPECT_EQ(cell.step(kQaInitial).reason, "the safety manager is in PROTECTIVE_STOP");
  cell.view.safety_state = "REDUCED_SPEED";
  cell.tick();
  EXPECT_EQ(cell.step(kQaInitial).reason, "");
}

TEST(Session, PauseAndResume)
{
  Cell cell(Session(shipped(), Modality::Cascade, {kAf1, kQaAfterAf}));
  cell.hold = {Kind::RunProcedure};
  std::string why;
  EXPECT_FALSE(cell.session.pause(cell.t, &why));
  EXPECT_CONTAINS(why, "nothing is running");
  ASSERT_TRUE(cell.session.start(cell.t));
  EXPECT_FALSE(cell.session.resume(cell.t, &why));
  EXPECT_CONTAINS(why, "not paused");
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  const Request run = cell.open.back();
  cell.session.reportProgress(run.id, 0.5);
  EXPECT_NEAR(cell.step(kAf1).progress, 0.6, 1e-9);
  cell.session.reportProgress(run.id + 100, 0.9);  // another id: ignored
  EXPECT_NEAR(cell.step(kAf1).progress, 0.6, 1e-9);

  ASSERT_TRUE(cell.session.pause(cell.t));
  EXPECT_EQ(cell.state(), SessionState::Paused);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Paused);
  EXPECT_FALSE(cell.session.pause(cell.t, &why));
  EXPECT_CONTAINS(why, "already paused");
  auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, Kind::PauseMotion);
  EXPECT_EQ(out[0].step, kAf1);
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  ASSERT_TRUE(cell.session.resume(cell.t));
  out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, Kind::ResumeMotion);
  EXPECT_EQ(cell.state(), SessionState::Running);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Running);
  // The procedure ends; the session goes on with the next step.
  cell.hold.clear();
  cell.session.complete(cell.take(Kind::RunProcedure).id, true, "", cell.t);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Done);
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  EXPECT_EQ(countKind(cell.log, Kind::RunProcedure), 2u);  // af_pass and the homing: not run twice
}

TEST(Session, PauseWithoutMotionSendsNoPauseMotion)
{
  Cell cell(Session(shipped(), Modality::Single, {kFp1}));
  cell.view.depot.erase("fluidjet_lance");
  ASSERT_TRUE(cell.session.start(cell.t));
  cell.tick();
  ASSERT_TRUE(cell.session.pause(cell.t));
  cell.view.depot.insert("fluidjet_lance");  // while paused: nothing goes out
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  ASSERT_TRUE(cell.session.resume(cell.t));
  auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(describe(out[0]), "ChangeTool fluidjet_lance");
}

TEST(Session, InterventionInsertsAnMfStepAndTheStepRunsAgain)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  cell.hold = {Kind::RunProcedure};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  const Request af_run = cell.open.back();
  ASSERT_EQ(af_run.step, kAf1);
  const std::size_t mark = cell.log.size();
  cell.hold.clear();

  ASSERT_TRUE(cell.session.intervene(cell.t));
  EXPECT_EQ(cell.step(kAf1).state, StepState::Interrupted);
  EXPECT_EQ(cell.state(), SessionState::Intervention);
  std::string why;
  EXPECT_FALSE(cell.session.intervene(cell.t, &why));  // one at a time
  EXPECT_FALSE(cell.session.confirm(cell.t, &why));     // not yet awaiting
  ASSERT_TRUE(cell.runUntil([&] { return cell.state() == SessionState::AwaitingConfirm; }));
  EXPECT_EQ(cell.described(mark),
            (std::vector<std::string>{"StopMotion", "SetPhase MF", "OpenDoors", "AwaitOperator"}));
  EXPECT_EQ(cell.log[mark].step, kAf1);

  SessionStatus st = cell.session.status();
  ASSERT_EQ(st.steps.size(), 6u);
  const StepStatus mf = st.steps[5];
  EXPECT_TRUE(mf.intervention);
  EXPECT_EQ(mf.phase, Phase::MF);
  EXPECT_EQ(mf.interrupted, kAf1);
  EXPECT_EQ(mf.state, StepState::Running);
  EXPECT_EQ(mf.stage, "operator");
  EXPECT_EQ(st.current, std::optional<std::size_t>(5));
  EXPECT_EQ(st.order, (std::vector<std::size_t>{0, 5, 1, 2, 3, 4}));
  EXPECT_EQ(cell.log.back().step, 5u);

  // The operator works inside; the abandoned procedure's completion arrives: ignored.
  cell.session.takeEvents();
  cell.session.complete(af_run.id, false, "stopped", cell.t);
  bool ignored = false;
  for (const auto& e : cell.session.takeEvents())
    ignored = ignored || (e.kind == SessionEvent::Kind::Message && contains(e.text, "abandoned"));
  EXPECT_TRUE(ignored);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Interrupted);

  cell.view.persons_in_cabin = 1;
  cell.tick();
  EXPECT_FALSE(cell.session.confirm(cell.t, &why));
  EXPECT_EQ(why, "1 person is still in the cabin: confirm once everybody has left");
  EXPECT_EQ(cell.state(), SessionState::AwaitingConfirm);
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  cell.view.persons_in_cabin = 0;
  cell.tick();
  ASSERT_TRUE(cell.session.confirm(cell.t));
  EXPECT_EQ(cell.step(5).state, StepState::Done);
  EXPECT_EQ(cell.state(), SessionState::Running);
  EXPECT_EQ(cell.session.status().current, std::optional<std::size_t>(kAf1));

  const std::size_t rerun = cell.log.size();
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  const std::vector<std::string> tail = cell.described(rerun);
  // af_1 again from its beginning: the doors were opened for the operator, so closed again first.
  ASSERT_GE(tail.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(tail.begin(), tail.begin() + 3),
            (std::vector<std::string>{"CloseDoors", "SetPhase AF", "RunProcedure af_pass.af_pass"}));
  st = cell.session.status();
  EXPECT_EQ(st.steps[kAf1].state, StepState::Done);
  EXPECT_EQ(st.steps[kAf1].runs, 2);
  for (const auto& s : st.steps)
    EXPECT_EQ(s.state, StepState::Done) << s.id;
}

TEST(Session, InterventionRefusedWithoutARobotStep)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  std::string why;
  EXPECT_FALSE(cell.session.intervene(cell.t, &why));
  EXPECT_CONTAINS(why, "no step is running");
  // While a step only waits (no motion out): no StopMotion, still an intervention.
  cell.view.depot.clear();
  cell.view.safety_phase = "QA";
  ASSERT_TRUE(cell.session.start(cell.t));
  cell.tick();
  EXPECT_EQ(cell.step(kQaInitial).state, StepState::Waiting);
  ASSERT_TRUE(cell.session.intervene(cell.t));
  const auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(describe(out[0]), "SetPhase MF");
}

TEST(Session, StrategyOperatorStepsAwaitConfirmation)
{
  const Strategy s = loadStrategy(kPackage + "/test/strategies/all_phases.yaml", catalogue());
  Cell cell(Session(s, Modality::Cascade, {0, 1}));
  cell.view.entry_doors_open = false;
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.state() == SessionState::AwaitingConfirm; }));
  EXPECT_EQ(cell.described(), (std::vector<std::string>{"SetPhase SO", "OpenDoors", "AwaitOperator"}));
  EXPECT_CONTAINS(cell.log.back().text, "clamp the plate");
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  ASSERT_TRUE(cell.session.confirm(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  EXPECT_EQ(describe(cell.log.back()), "Measure qa_scan.qa_grid");  // no home in this strategy
}

TEST(Session, SetParameterLimitsEditabilityAndRoles)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  Session& s = cell.session;
  std::string why;
  // The operator: editable parameters within the strategy's limits.
  EXPECT_TRUE(s.setParameter(kAf1, "feed_mm_s", 60, false, &why)) << why;
  EXPECT_FALSE(s.setParameter(kAf1, "feed_mm_s", 90, false, &why));
  EXPECT_CONTAINS(why, "90 is outside the strategy's limits 20..80 mm/s");
  EXPECT_FALSE(s.setParameter(kAf1, "abrasive_grade", 800, false, &why));
  EXPECT_CONTAINS(why, "parameter 'abrasive_grade' of step 'af_1' is fixed");
  EXPECT_FALSE(s.setParameter(kAf1, "passes", 2.5, false, &why));
  EXPECT_CONTAINS(why, "not a whole number");
  EXPECT_FALSE(s.setParameter(kAf1, "pressure_bar", 5, true, &why));
  EXPECT_CONTAINS(why, "has no parameter 'pressure_bar'");
  EXPECT_FALSE(s.setParameter(99, "feed_mm_s", 50, true, &why));
  // A supervisor: any parameter, past the strategy's limits, never past the catalogue's.
  EXPECT_TRUE(s.setParameter(kAf1, "feed_mm_s", 120, true, &why)) << why;
  EXPECT_FALSE(s.setParameter(kAf1, "feed_mm_s", 250, true, &why));
  EXPECT_CONTAINS(why, "250 is outside the catalogue's hard limits 1..200");
  EXPECT_TRUE(s.setParameter(kAf1, "passes", 4, true, &why)) << why;
  EXPECT_TRUE(s.setParameter(kQaFinal, "grid_rows", 10, true, &why)) << why;
  EXPECT_EQ(cell.step(kAf1).parameters.at("feed_mm_s"), 120);

  // The value goes into the request; not for a running or done step.
  cell.hold = {Kind::RunProcedure};
  ASSERT_TRUE(s.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  EXPECT_EQ(cell.open.back().parameters.at("feed_mm_s"), 120);
  EXPECT_EQ(cell.open.back().parameters.at("passes"), 4);
  EXPECT_FALSE(s.setParameter(kAf1, "feed_mm_s", 60, true, &why));
  EXPECT_CONTAINS(why, "step 'af_1' is running");
  EXPECT_FALSE(s.setParameter(kQaInitial, "grid_rows", 4, true, &why));
  EXPECT_CONTAINS(why, "step 'qa_initial' is done");
  // A pending step still may change.
  EXPECT_TRUE(s.setParameter(kFp1, "pressure_bar", 10, false, &why)) << why;
  bool logged = false;
  for (const auto& e : s.takeEvents())
    logged = logged || (e.kind == SessionEvent::Kind::Message && e.step == kFp1 && contains(e.text, "8 -> 10"));
  EXPECT_TRUE(logged);
  cell.hold.clear();
  s.complete(cell.take(Kind::RunProcedure).id, true, "", cell.t);
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  int checked = 0;
  for (const auto& r : cell.log)
  {
    if (r.step == kFp1 && r.kind == Kind::RunProcedure)
    {
      EXPECT_EQ(r.parameters.at("pressure_bar"), 10);
      ++checked;
    }
    else if (r.step == kQaFinal && r.kind == Kind::Measure)
    {
      EXPECT_EQ(r.parameters.at("grid_rows"), 10);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2);
}

TEST(Session, RestoreDoneResumesAtTheNextStep)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  EXPECT_THROW(cell.session.restoreDone({9}), std::out_of_range);
  cell.session.restoreDone({kQaInitial, kAf1});
  EXPECT_EQ(cell.step(kAf1).state, StepState::Done);
  EXPECT_CONTAINS(cell.session.status().reason, "qa_after_af");
  ASSERT_TRUE(cell.session.start(cell.t));
  EXPECT_EQ(cell.session.status().current, std::optional<std::size_t>(kQaAfterAf));
  EXPECT_THROW(cell.session.restoreDone({kQaAfterAf}), std::logic_error);
  ASSERT_TRUE(cell.runUntil([&] { return cell.finished(); }));
  for (const auto& r : cell.log)
    EXPECT_TRUE(r.step != kQaInitial && r.step != kAf1) << describe(r);
  EXPECT_EQ(describe(cell.log.front()), "ChangeTool qa_head");
  EXPECT_EQ(cell.log.front().step, kQaAfterAf);
  // All done before the crash: start finishes (with the homing).
  Cell all(Session(shipped(), Modality::Cascade, {}));
  all.session.restoreDone({0, 1, 2, 3, 4});
  ASSERT_TRUE(all.session.start(all.t));
  ASSERT_TRUE(all.runUntil([&] { return all.finished(); }));
  EXPECT_EQ(all.described(), (std::vector<std::string>{"RunProcedure home.home"}));
}

TEST(Session, StopOnErrorStops)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  cell.hold = {Kind::RunProcedure};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  const Request run = cell.take(Kind::RunProcedure);
  cell.session.stopOnError(cell.t, "the database failed: disk full");
  EXPECT_EQ(cell.state(), SessionState::Stopped);
  EXPECT_EQ(cell.step(kAf1).state, StepState::Failed);
  EXPECT_CONTAINS(cell.session.status().reason, "disk full");
  auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, Kind::StopMotion);
  cell.session.complete(run.id, true, "", cell.t);  // too late: ignored
  EXPECT_EQ(cell.step(kAf1).state, StepState::Failed);
  cell.hold.clear();
  for (int i = 0; i < 10; ++i)
    EXPECT_TRUE(cell.tick().empty());
  std::string why;
  EXPECT_FALSE(cell.session.start(cell.t, &why));
  EXPECT_FALSE(cell.session.resume(cell.t, &why));
  EXPECT_FALSE(cell.session.setParameter(kFp1, "passes", 2, true, &why));
  EXPECT_EQ(cell.step(kFp1).state, StepState::Pending);  // for a restored session
}

TEST(Session, AbortStopsAndSkipsTheRest)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  cell.hold = {Kind::Measure};
  ASSERT_TRUE(cell.session.start(cell.t));
  ASSERT_TRUE(cell.runUntil([&] { return !cell.open.empty(); }));
  ASSERT_TRUE(cell.session.abort(cell.t, "wrong part"));
  EXPECT_EQ(cell.state(), SessionState::Aborted);
  const auto out = cell.tick();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, Kind::StopMotion);
  EXPECT_EQ(cell.step(kQaInitial).state, StepState::Failed);
  for (std::size_t i : {kAf1, kQaAfterAf, kFp1, kQaFinal})
    EXPECT_EQ(cell.step(i).state, StepState::Skipped);
  EXPECT_FALSE(cell.session.abort(cell.t, "again"));
  EXPECT_TRUE(cell.tick().empty());
}

TEST(Session, UnknownCompletionsAreIgnoredWithAWarning)
{
  Cell cell(Session(shipped(), Modality::Cascade, {}));
  cell.hold = {Kind::ChangeTool};
  ASSERT_TRUE(cell.session.start(cell.t));
  cell.tick();
  const Request change = cell.take(Kind::ChangeTool);
  cell.session.takeEvents();
  cell.session.complete(change.id + 1000, true, "", cell.t);
  const auto events = cell.session.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].severity, "warning");
  EXPECT_CONTAINS(events[0].text, "unknown request");
  EXPECT_EQ(cell.step(kQaInitial).stage, "tool change");  // still waiting for the real one
  EXPECT_TRUE(cell.tick().empty());                       // one request out at a time
  // The real one, then the same again (a duplicate: unknown now).
  cell.apply(change);
  cell.session.complete(change.id, true, "", cell.t);
  cell.session.complete(change.id, true, "", cell.t);
  bool warned = false;
  for (const auto& e : cell.session.takeEvents())
    warned = warned || (e.severity == "warning" && contains(e.text, "unknown request " + std::to_string(change.id)));
  EXPECT_TRUE(warned);
  cell.hold.clear();
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "SetPhase QA");
}

TEST(Session, ChangeToolWaitsForTheViewAndProgressGrows)
{
  Cell cell(Session(shipped(), Modality::Single, {kFp1}));
  ASSERT_TRUE(cell.session.start(cell.t));
  cell.follow = false;
  cell.tick();  // ChangeTool completed ok, but the flange shows nothing yet
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_CONTAINS(cell.step(kFp1).reason, "waiting for tool 'fluidjet_lance' on the flange (the cell shows none)");
  int routine = 0;
  for (const auto& e : cell.session.takeEvents())
    if (e.kind == SessionEvent::Kind::Message && contains(e.text, "waiting for tool"))
    {
      ++routine;
      EXPECT_EQ(e.severity, "info");  // a routine wait, not a warning
    }
  EXPECT_EQ(routine, 1);
  const double p0 = cell.step(kFp1).progress;
  EXPECT_GT(p0, 0.0);
  cell.follow = true;
  cell.view.depot.erase("fluidjet_lance");
  cell.view.tool_on_flange = "fluidjet_lance";
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "CloseDoors");
  EXPECT_GT(cell.step(kFp1).progress, p0);
}

TEST(FreshView, SilentInputsReadAsTheSafeAssumptionNeverAllClear)
{
  CellView latest;
  latest.depot = {"spindle"};
  latest.all_doors_closed = true;
  latest.entry_doors_open = false;
  latest.safety_state = "FULL_SPEED";
  latest.persons_in_cabin = 0;
  InputArrivals heard{ 9.5, 9.8, 9.9 };  // cell/io, safety/state, scanners
  std::vector<std::string> stale;
  CellView v = freshView(latest, heard, 10.0, 1.0, &stale);
  EXPECT_TRUE(stale.empty());
  EXPECT_EQ(v.persons_in_cabin, 0);
  EXPECT_TRUE(v.all_doors_closed);
  EXPECT_EQ(v.safety_state, "FULL_SPEED");
  EXPECT_EQ(v.depot.count("spindle"), 1u);
  // 1.2 s later: cell/io (1.7 s) and safety/state (1.4 s) are silent, the scanners (1.3 s) too.
  v = freshView(latest, heard, 11.2, 1.0, &stale);
  ASSERT_EQ(stale.size(), 3u);
  EXPECT_EQ(stale[0], "scanner_zones/state 1.3 s old");
  EXPECT_EQ(v.persons_in_cabin, 1) << "silent scanners: the cabin is not known to be empty";
  EXPECT_FALSE(v.all_doors_closed);
  EXPECT_FALSE(v.entry_doors_open);
  EXPECT_TRUE(v.depot.empty());
  EXPECT_EQ(v.safety_state, "");
  // Never heard.
  stale.clear();
  v = freshView(latest, InputArrivals{}, 0.0, 1.0, &stale);
  EXPECT_EQ(stale.size(), 3u);
  EXPECT_EQ(stale[1], "cell/io never heard");
  latest.persons_in_cabin = 2;
  EXPECT_EQ(freshView(latest, InputArrivals{}, 0.0, 1.0).persons_in_cabin, 2) << "a count the scanners gave is kept when higher";
}

TEST(Session, AnUnknownSafetyStateHoldsBackMotion)
{
  Cell cell(Session(shipped(), Modality::Single, {kQaInitial}));
  cell.view.safety_state = "";  // e.g. safety/state silent (freshView)
  ASSERT_TRUE(cell.session.start(cell.t));
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(cell.tick().empty());
  EXPECT_EQ(cell.step(kQaInitial).reason, "the safety manager's state is unknown");
  cell.view.safety_state = "FULL_SPEED";
  cell.tick();
  EXPECT_EQ(describe(cell.log.back()), "ChangeTool qa_head");
}
