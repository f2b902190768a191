// The gesture tracker's acceptance figures on the simulator (not run by the tests):
//   ./cell env rosrun gesture_tracking gesture_eval [accuracy] [commands] [commands-aside M] [passers-by HOURS [SEED]] [frozen HOURS SEED T] [bench]
// accuracy: per joint, mean error and fraction within 10 cm over the stature x distance x
//   standing/seated grid; raised hands and elbows; hand-state confusion by distance.
// commands: precision and recall per command, wrong commands, latency on the scripted sequences.
// commands-aside M: the same with the bystander M m beside the operator (1.3 m in `commands`).
// passers-by: false activations per hour with only passers-by, for HOURS simulated hours.
// bench: time per frame per camera (the figures of every mode include it).
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../../test/sim_gesture_run.h"

using namespace gesture_tracking;
using namespace gesture_tracking::testing;

namespace
{

void printTiming(const char* what, std::vector<double> frame_s)
{
  std::printf("%s: %zu frames, tracker time per frame: mean %.2f ms, median %.2f ms, p95 %.2f ms, p99 %.2f ms, max %.2f ms\n",
              what, frame_s.size(), 1e3 * mean(frame_s), 1e3 * percentile(frame_s, 0.5), 1e3 * percentile(frame_s, 0.95),
              1e3 * percentile(frame_s, 0.99), 1e3 * percentile(frame_s, 1.0));
}

void accuracy()
{
  struct Body
  {
    human_model::Sex sex;
    double percentile;
    const char* name;
  };
  const Body bodies[] = { { human_model::Sex::Female, 5, "woman P5" },
                          { human_model::Sex::Female, 50, "woman P50" },
                          { human_model::Sex::Male, 50, "man P50" },
                          { human_model::Sex::Male, 95, "man P95" } };
  const double distances[] = { 1.5, 2.0, 2.5, 3.0, 3.5 };
  RunReport all;
  std::uint32_t seed = 100;
  for (const Body& b : bodies)
    for (double d : distances)
      for (bool sitting : { false, true })
      {
        const RunReport r = runScenario(accuracyScenario(b.sex, b.percentile, d, sitting, ++seed));
        std::printf("  %-9s %.1f m %-8s: %zu person frames, %zu matched, raised hands within 10 cm %.3f, elbows %.3f\n",
                    b.name, d, sitting ? "seated" : "standing", r.person_frames, r.matched_person_frames,
                    fractionBelow(r.raised_hand_error_m, 0.1), fractionBelow(r.raised_elbow_error_m, 0.1));
        all.person_frames += r.person_frames;
        all.matched_person_frames += r.matched_person_frames;
        for (std::size_t j = 0; j < kJoints; ++j)
          all.joint_error_m[j].insert(all.joint_error_m[j].end(), r.joint_error_m[j].begin(), r.joint_error_m[j].end());
        all.raised_hand_error_m.insert(all.raised_hand_error_m.end(), r.raised_hand_error_m.begin(), r.raised_hand_error_m.end());
        all.raised_elbow_error_m.insert(all.raised_elbow_error_m.end(), r.raised_elbow_error_m.begin(), r.raised_elbow_error_m.end());
        for (std::size_t k = 0; k < kBands; ++k)
          for (int t = 0; t < 2; ++t)
            for (int e = 0; e < 3; ++e)
              all.hand_confusion[k][t][e] += r.hand_confusion[k][t][e];
        all.frame_s.insert(all.frame_s.end(), r.frame_s.begin(), r.frame_s.end());
      }
  std::printf("accuracy: %zu person frames, %zu matched (%.3f)\n", all.person_frames, all.matched_person_frames,
              static_cast<double>(all.matched_person_frames) / std::max<std::size_t>(1, all.person_frames));
  std::printf("| joint | frames | mean error (m) | within 10 cm |\n| --- | --- | --- | --- |\n");
  for (std::size_t j = 0; j < kJoints; ++j)
    if (!all.joint_error_m[j].empty())
      std::printf("| %s | %zu | %.3f | %.3f |\n", human_model::jointName(static_cast<human_model::Joint>(j)),
                  all.joint_error_m[j].size(), mean(all.joint_error_m[j]), fractionBelow(all.joint_error_m[j], 0.1));
  std::printf("| raised hands (gesture poses) | %zu | %.3f | %.3f |\n", all.raised_hand_error_m.size(),
              mean(all.raised_hand_error_m), fractionBelow(all.raised_hand_error_m, 0.1));
  std::printf("| raised elbows (gesture poses) | %zu | %.3f | %.3f |\n", all.raised_elbow_error_m.size(),
              mean(all.raised_elbow_error_m), fractionBelow(all.raised_elbow_error_m, 0.1));
  std::printf("hand states of raised hands (true -> estimated open / closed / unknown):\n");
  std::printf("| distance | open: o / c / u | closed: o / c / u | correct |\n| --- | --- | --- | --- |\n");
  for (std::size_t k = 0; k < kBands; ++k)
  {
    const auto& c = all.hand_confusion[k];
    const std::size_t n = c[0][0] + c[0][1] + c[0][2] + c[1][0] + c[1][1] + c[1][2];
    if (n == 0)
      continue;
    std::printf("| %.1f-%.1f m | %zu / %zu / %zu | %zu / %zu / %zu | %.3f |\n", kBandStart + k * kBandWidth,
                kBandStart + (k + 1) * kBandWidth, c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2],
                static_cast<double>(c[0][0] + c[1][1]) / static_cast<double>(n));
  }
  printTiming("accuracy", all.frame_s);
}

void commands(double bystander_aside_m)
{
  CommandScore total;
  std::vector<double> frame_s;
  std::uint32_t seed = 500;
  struct Case
  {
    human_model::Sex sex;
    double percentile, distance;
    bool right_door;
  };
  const Case cases[] = { { human_model::Sex::Male, 50, 1.5, false },  { human_model::Sex::Female, 5, 2.0, false },
                         { human_model::Sex::Male, 95, 2.5, true },   { human_model::Sex::Female, 50, 3.0, false },
                         { human_model::Sex::Male, 5, 3.5, true },    { human_model::Sex::Female, 95, 2.5, false } };
  for (const Case& c : cases)
  {
    const RunReport r =
        runScenario(commandScenario(c.sex, c.percentile, c.distance, c.right_door, ++seed, bystander_aside_m));
    const CommandScore s = scoreCommands(r);
    std::size_t ref = 0, tr = 0, m = 0;
    for (std::size_t i = 0; i < kCommands; ++i)
    {
      ref += s.reference[i];
      tr += s.tracked[i];
      m += s.matched[i];
      total.reference[i] += s.reference[i];
      total.tracked[i] += s.tracked[i];
      total.matched[i] += s.matched[i];
    }
    std::printf("  P%.0f %s at %.1f m, %s door: %zu expected, %zu sent, %zu matched\n", c.percentile,
                c.sex == human_model::Sex::Male ? "man" : "woman", c.distance, c.right_door ? "right" : "left", ref, tr, m);
    for (const std::string& w : s.wrong)
      std::printf("    wrong: %s\n", w.c_str());
    total.wrong.insert(total.wrong.end(), s.wrong.begin(), s.wrong.end());
    total.latency_s.insert(total.latency_s.end(), s.latency_s.begin(), s.latency_s.end());
    frame_s.insert(frame_s.end(), r.frame_s.begin(), r.frame_s.end());
  }
  std::printf("| command | expected | sent | matched | precision | recall |\n| --- | --- | --- | --- | --- | --- |\n");
  for (std::size_t i = 0; i < kCommands; ++i)
    std::printf("| %s | %zu | %zu | %zu | %.3f | %.3f |\n", commandName(static_cast<Command>(i)), total.reference[i],
                total.tracked[i], total.matched[i],
                total.tracked[i] ? static_cast<double>(total.matched[i]) / total.tracked[i] : std::nan(""),
                total.reference[i] ? static_cast<double>(total.matched[i]) / total.reference[i] : std::nan(""));
  std::printf("wrong commands: %zu; latency after the end of the hold: median %.0f ms, p95 %.0f ms, max %.0f ms\n",
              total.wrong.size(), 1e3 * percentile(total.latency_s, 0.5), 1e3 * percentile(total.latency_s, 0.95),
              1e3 * percentile(total.latency_s, 1.0));
  printTiming("commands", frame_s);
}

void passersBy(double hours, std::uint32_t seed)
{
  const double duration = hours * 3600.0;
  const RunReport r = runScenario(passersByScenario(duration, 4, seed));
  std::size_t activations = 0;
  for (std::size_t i = 0; i < r.tracked.size(); ++i)
  {
    const CommandEvent& e = r.tracked[i];
    if (e.command == Command::ActivateCommunication)
      ++activations;
    std::printf("  %s at %.2f s (%s/%d, %s): %s\n", commandName(e.command), e.stamp_s, e.camera.c_str(), e.person,
                e.reason.c_str(), r.tracked_context[i].c_str());
  }
  std::printf("passers-by (seed %u): %.2f simulated hours, %zu person frames, %zu commands (%zu activations): %.2f false "
              "activations per hour\n",
              seed, r.simulated_s / 3600.0, r.person_frames, r.tracked.size(), activations, activations / (r.simulated_s / 3600.0));
  printTiming("passers-by", r.frame_s);
}

}  // namespace

int main(int argc, char** argv)
{
  bool any = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string mode = argv[i];
    any = true;
    if (mode == "accuracy")
      accuracy();
    else if (mode == "commands")
      commands(kBystanderAsideM);
    else if (mode == "commands-aside" && i + 1 < argc)
      commands(std::atof(argv[++i]));  // the bystander that far to the side (m)
    else if (mode == "passers-by" && i + 1 < argc)
    {
      // passers-by HOURS [SEED]
      const double hours = std::atof(argv[++i]);
      std::uint32_t seed = 900;
      if (i + 1 < argc && std::isdigit(static_cast<unsigned char>(argv[i + 1][0])))
        seed = static_cast<std::uint32_t>(std::atol(argv[++i]));
      passersBy(hours, seed);
    }
    else if (mode == "one" && i + 3 < argc)
    {
      // one DISTANCE SITTING(0/1) PERCENTILE: a single accuracy scenario (a man), for debugging
      const double d = std::atof(argv[i + 1]);
      const bool sitting = std::atoi(argv[i + 2]) != 0;
      const double pct = std::atof(argv[i + 3]);
      i += 3;
      const RunReport r = runScenario(accuracyScenario(human_model::Sex::Male, pct, d, sitting, 7));
      std::printf("raised hands within 10 cm %.3f, elbows %.3f\n", fractionBelow(r.raised_hand_error_m, 0.1),
                  fractionBelow(r.raised_elbow_error_m, 0.1));
    }
    else if (mode == "frozen" && i + 3 < argc)
    {
      // frozen HOURS SEED T: the passers-by of `passers-by HOURS SEED` frozen at T (s) for 3 s;
      // with GESTURE_DEBUG_PEOPLE=1 the tracked people are printed
      const double hours = std::atof(argv[i + 1]);
      const auto seed = static_cast<std::uint32_t>(std::atol(argv[i + 2]));
      const double at_s = std::atof(argv[i + 3]);
      i += 3;
      const RunReport r = runScenario(frozenScenario(passersByScenario(hours * 3600.0, 4, seed), at_s, 3.0));
      std::printf("frozen at %.2f s: %zu commands\n", at_s, r.tracked.size());
    }
    else if (mode == "bench")
    {
      const RunReport r = runScenario(commandScenario(human_model::Sex::Male, 50, 2.5, false, 1), 20.0);
      printTiming("bench (three people, both cameras)", r.frame_s);
    }
    else
    {
      std::fprintf(stderr, "usage: gesture_eval [accuracy] [commands] [commands-aside M] [passers-by HOURS [SEED]] [frozen HOURS SEED T] [bench]\n");
      return 2;
    }
  }
  if (!any)
  {
    accuracy();
    commands(kBystanderAsideM);
  }
  return 0;
}
