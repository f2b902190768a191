// Suggestions on a database filled by simulated sessions (issue "The polishing process", the
// suggestion acceptance): each past session is QA, AF, QA on the shipped part, its AF the shipped
// af_pass procedure traced over the simulated part (SimulatedPart: the process model of
// qa_model.yaml, the QA head's noise) with its own parameters, recorded as the executor records
// a session. For a new part, the suggestion must be the past run that matches best by the
// documented distance (a plain reference computation here), a run that reached the target; and
// its parameters, applied to the new part, must reach the target too.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "cell_process/database.h"
#include "cell_process/qa_model.h"
#include "cell_process/rapid.h"
#include "cell_process/simulated_part.h"
#include "cell_process/toolpath.h"

using namespace cell_process;

namespace
{

const std::string kConfigDir = std::string(CELL_PROCESS_SOURCE_DIR) + "/../cell_description/config/process/";
const std::string kModulesDir = std::string(CELL_PROCESS_SOURCE_DIR) + "/modules/shipped/";

double meanSa(const QaMeasurement& m)
{
  double sum = 0.0;
  for (const auto& p : m.patches)
    sum += p.sa_um;
  return sum / static_cast<double>(m.patches.size());
}

struct SimulatedCell
{
  QaModelConfig model = loadQaModelConfig(kConfigDir + "qa_model.yaml");
  Thresholds thresholds = loadThresholds(kConfigDir + "thresholds.yaml");
  const PartThresholds& part = thresholds.part("mould_insert_A");
  std::vector<ProgramPoint> af_program;
  PartPlacement placement;

  SimulatedCell()
  {
    const rapid::Module module = rapid::loadModule(kModulesDir + "af_pass.mod");
    af_program = programFromMoves(rapid::toCellMoves(module, "af_pass"), 0.0).points;
    placement.origin_in_cell = Eigen::Vector3d(-0.2, 0.35, 0.86);  // wobj_table, as in the scenario
  }

  /// The robot's TCP along the AF program: straight lines sampled every millimetre (joint moves
  /// only at their ends: they are the approach, above the part).
  void runAf(SimulatedPart& sim, const ParameterValues& parameters) const
  {
    sim.beginProgram("AF", parameters);
    Eigen::Vector3d last = af_program.front().tcp_in_cell.translation();
    for (const ProgramPoint& p : af_program)
    {
      const Eigen::Vector3d next = p.tcp_in_cell.translation();
      if (p.linear)
      {
        const int n = std::max(1, static_cast<int>(std::ceil((next - last).norm() / 0.001)));
        for (int i = 1; i <= n; ++i)
          sim.sample(last + (next - last) * (static_cast<double>(i) / n));
      }
      else
        sim.sample(next);
      last = next;
    }
    ASSERT_TRUE(sim.endProgram());
  }
};

ParameterValues af(double grade, double force_n)
{
  return { { "spindle_speed_rpm", 8000 }, { "feed_mm_s", 80 }, { "contact_force_n", force_n }, { "abrasive_grade", grade },
           { "passes", 1 } };
}

struct PastRun
{
  std::int64_t id;
  std::string material;
  double before, after;
  ParameterValues parameters;
  double started;
};

/// QA, AF, QA of one simulated part recorded as a session; the AF run's id and the two means.
PastRun recordSession(Database& db, const SimulatedCell& cell, const std::string& material, std::uint64_t seed,
                      const ParameterValues& parameters, double started)
{
  const std::string part_name = "mould_insert_A#" + std::to_string(seed);
  PartRecord p;
  p.name = part_name;
  p.material = material;
  p.size_x_m = cell.part.geometry.size_x_m;
  p.size_y_m = cell.part.geometry.size_y_m;
  SessionRecord s;
  s.part_id = db.addPart(p);
  s.started_s = started;
  s.cell_id = "cell_1";
  s.user = "operator";
  const std::int64_t session = db.beginSession(s);
  SimulatedPart sim(cell.part, cell.model, cell.placement, seed);
  const int rows = cell.part.geometry.grid_rows, cols = cell.part.geometry.grid_cols;
  auto step = [&](Phase phase, const std::string& id, const ParameterValues& values, double t) {
    StepRunRecord r;
    r.session_id = session;
    r.phase = phase;
    r.step_id = id;
    r.tool = phase == Phase::QA ? "qa_head" : "spindle";
    r.procedure = phase == Phase::QA ? "qa_scan.qa_grid" : "af_pass.af_pass";
    r.parameters = values;
    r.started_s = t;
    return db.beginStepRun(r);
  };
  const std::int64_t qa1 = step(Phase::QA, "qa_initial", {}, started);
  const QaMeasurement before = sim.measure(rows, cols);
  db.addQaResults(session, qa1, before);
  db.endStepRun(qa1, step_state::kCompleted, started + 50, "");
  const std::int64_t work = step(Phase::AF, "af_1", parameters, started + 60);
  cell.runAf(sim, parameters);
  db.endStepRun(work, step_state::kCompleted, started + 160, "");
  const std::int64_t qa2 = step(Phase::QA, "qa_after_af", {}, started + 170);
  const QaMeasurement after = sim.measure(rows, cols);
  db.addQaResults(session, qa2, after);
  db.endStepRun(qa2, step_state::kCompleted, started + 220, "");
  db.setSessionState(session, session_state::kCompleted, started + 230);
  return { work, material, meanSa(before), meanSa(after), parameters, started };
}

bool sameMaterial(std::string a, std::string b)
{
  auto norm = [](std::string s) {
    for (auto& c : s)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  return norm(a) == norm(b);
}

}  // namespace

TEST(Suggestions, OnSimulatedSessionsTheSuggestionIsTheBestMatchAndReachesTheTarget)
{
  const auto dir = std::filesystem::temp_directory_path() / ("cell_suggestions_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto db = Database::open("sqlite://" + (dir / "process.db").string());
  const SimulatedCell cell;

  // Past sessions: the abrasive grades and forces an operator might have tried, on steel parts,
  // and the best-performing setting once more on a part recorded as another material.
  std::vector<PastRun> past;
  double t = 1000.0;
  std::uint64_t seed = 100;
  for (double grade : { 120.0, 400.0, 800.0 })
    for (double force : { 15.0, 30.0, 45.0 })
      past.push_back(recordSession(*db, cell, "steel", seed++, af(grade, force), t += 1000.0));
  past.push_back(recordSession(*db, cell, "AlMg3", seed++, af(400, 45), t += 1000.0));
  for (const auto& r : past)
    std::printf("[ past     ] run %lld %-6s grade %4.0f force %2.0f N: Sa %.4f -> %.4f um\n", static_cast<long long>(r.id),
                r.material.c_str(), r.parameters.at("abrasive_grade"), r.parameters.at("contact_force_n"), r.before, r.after);

  // The new part: its first QA; the target halfway between the best and the worst AF outcome,
  // so that some past runs reached it and some did not.
  SimulatedPart fresh(cell.part, cell.model, cell.placement, 999);
  const int rows = cell.part.geometry.grid_rows, cols = cell.part.geometry.grid_cols;
  const double current = meanSa(fresh.measure(rows, cols));
  double best = std::numeric_limits<double>::infinity(), worst = 0.0;
  for (const auto& r : past)
  {
    best = std::min(best, r.after);
    worst = std::max(worst, r.after);
  }
  ASSERT_LT(best, 0.9 * worst) << "the settings must make a difference for the test to mean anything";
  const double target = 0.5 * (best + worst);

  SuggestionQuery q;
  q.material = "steel";
  q.size_x_m = cell.part.geometry.size_x_m;
  q.size_y_m = cell.part.geometry.size_y_m;
  q.current_sa_um = current;
  q.target_sa_um = target;
  q.phases = { Phase::AF };
  q.evidence = 20;
  const auto suggestions = db->suggest(q);
  ASSERT_EQ(suggestions.size(), 1u);
  const Suggestion& s = suggestions.front();

  // The reference: the documented distance over the runs that reached the target, by hand.
  const SuggestionWeights w;
  std::int64_t expected = 0;
  double expected_d = std::numeric_limits<double>::infinity(), expected_started = 0.0;
  std::size_t reached = 0;
  for (const auto& r : past)
  {
    if (!(r.after <= target))
      continue;
    ++reached;
    const double d = (sameMaterial(r.material, q.material) ? 0.0 : w.material) + w.sa_before * std::abs(std::log(r.before / current)) +
                     w.sa_after * std::log(target / r.after);
    if (d < expected_d - 1e-12 || (std::abs(d - expected_d) <= 1e-12 && r.started > expected_started))  // ties: the newer
    {
      expected_d = d;
      expected = r.id;
      expected_started = r.started;
    }
  }
  std::printf("[ suggest  ] new part Sa %.4f um, target %.4f um: %zu of %zu past runs reached it; suggested run %lld "
              "(grade %.0f, force %.0f N, distance %.4f), reference %lld\n",
              current, target, reached, past.size(), static_cast<long long>(s.step_run_id), s.parameters.at("abrasive_grade"),
              s.parameters.at("contact_force_n"), s.distance, static_cast<long long>(expected));
  ASSERT_GT(reached, 1u);
  ASSERT_LT(reached, past.size());
  EXPECT_EQ(s.step_run_id, expected);
  EXPECT_NEAR(s.distance, expected_d, 1e-9);
  EXPECT_LE(s.sa_after_um, target);
  EXPECT_EQ(s.evidence.size(), reached) << "every run that reached the target is evidence, none that did not";
  for (const auto& e : s.evidence)
    for (const auto& r : past)
      if (r.id == e.step_run_id)
        EXPECT_LE(r.after, target) << "run " << r.id;
  // Never the other material's run while a steel one reached the target.
  EXPECT_NE(s.step_run_id, past.back().id);

  // The suggested parameters on the new part: the target is reached.
  cell.runAf(fresh, s.parameters);
  const double after = meanSa(fresh.measure(rows, cols));
  std::printf("[ applied  ] the suggested parameters on the new part: Sa %.4f -> %.4f um (target %.4f)\n", current, after,
              target);
  EXPECT_LE(after, target);
  std::filesystem::remove_all(dir);
}
