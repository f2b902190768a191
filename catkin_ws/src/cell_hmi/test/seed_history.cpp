// hmi_seed_history URL THRESHOLDS_FILE: writes one finished session of the shipped part into the
// cell's database, as the session executor records one (QA 6 x 8 as machined, AF, QA after), so
// that the browser suite finds a session with two QA measurements (the zones, the comparison, the
// zoom) and a past AF run (the suggestion) without waiting minutes of simulated polishing. The
// values are fixed: Sa 0.30 + 0.01 * col um as machined; after AF a tenth of that, but 0.10 um on
// the cavity's patch (row 2, col 3). Its user is "history". Prints the session's id.
#include <cstdio>
#include <iostream>

#include "cell_process/database.h"
#include "cell_process/qa_model.h"

using namespace cell_process;

int main(int argc, char** argv)
{
  if (argc != 3)
  {
    std::cerr << "usage: hmi_seed_history DATABASE_URL THRESHOLDS_FILE\n";
    return 2;
  }
  try
  {
    const Thresholds thresholds = loadThresholds(argv[2]);
    const PartThresholds& part = thresholds.part("mould_insert_A");
    auto db = Database::open(argv[1]);
    PartRecord p;
    p.name = part.geometry.name;
    p.material = "steel_1.2343";
    p.size_x_m = part.geometry.size_x_m;
    p.size_y_m = part.geometry.size_y_m;
    const auto existing = db->part(p.name);
    SessionRecord s;
    s.part_id = existing ? existing->id : db->addPart(p);
    s.started_s = 1.7e9;
    s.user = "history";
    s.cell_id = "seeded";
    s.modality = "cascade";
    const std::int64_t sid = db->beginSession(s);
    const int rows = part.geometry.grid_rows, cols = part.geometry.grid_cols;
    auto qa = [&](const char* step, double t, double factor) {
      StepRunRecord run;
      run.session_id = sid;
      run.step_id = step;
      run.phase = Phase::QA;
      run.tool = "qa_head";
      run.started_s = t;
      const auto id = db->beginStepRun(run);
      QaMeasurement m;
      m.rows = rows;
      m.cols = cols;
      m.patch_size_m = part.geometry.size_x_m / cols;
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
        {
          const Eigen::Vector2d at = part.geometry.patchCentre(rows, cols, r, c);
          const double sa = factor < 1.0 && r == 2 && c == 3 ? 0.10 : (0.30 + 0.01 * c) * factor;
          m.patches.push_back({ r, c, at.x(), at.y(), sa, part.geometry.zoneAt(at.x(), at.y()) });
        }
      db->addQaResults(sid, id, m, judgePatches(m, part));
      db->endStepRun(id, step_state::kCompleted, t + 60, "measured");
    };
    qa("qa_initial", 1.7e9 + 10, 1.0);
    StepRunRecord af;
    af.session_id = sid;
    af.step_id = "af_1";
    af.phase = Phase::AF;
    af.tool = "spindle";
    af.procedure = "af_pass";
    af.started_s = 1.7e9 + 100;
    af.parameters = { { "spindle_speed_rpm", 8000 }, { "feed_mm_s", 45 }, { "contact_force_n", 30 }, { "passes", 2 } };
    const auto af_id = db->beginStepRun(af);
    db->endStepRun(af_id, step_state::kCompleted, 1.7e9 + 400, "done");
    qa("qa_after_af", 1.7e9 + 420, 0.1);
    db->setSessionState(sid, session_state::kCompleted, 1.7e9 + 500);
    std::cout << sid << "\n";
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "hmi_seed_history: " << e.what() << "\n";
    return 1;
  }
}
