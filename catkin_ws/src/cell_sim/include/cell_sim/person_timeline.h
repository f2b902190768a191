// Where a scripted person is and what they do at any instant of a scenario.
#pragma once

#include <string>
#include <vector>

#include "cell_sim/scenario.h"
#include "human_model/person.h"

namespace cell_sim
{

struct PersonInstant
{
  bool present = true;
  human_model::BodyState body;
  std::string activity;  ///< standing, walking, sitting, reaching, hands_raised, gone
};

/// The scripted actions of one person turned into a pure function of time: the same time always
/// gives the same pose (this is what makes lockstep runs repeatable).
class PersonTimeline
{
public:
  PersonTimeline(const PersonSpec& spec, const human_model::Person& person);
  PersonInstant at(double t_s) const;

private:
  struct Phase
  {
    PersonAction action;
    double start_s = 0.0;
    bool present = true;
    Eigen::Vector2d start_xy = Eigen::Vector2d::Zero();
    double start_heading = 0.0;
    double start_gait_phase = 0.0;
    /// Raising hands or reaching while seated keeps the person seated (at this height), until
    /// their next action of another kind.
    bool seated = false;
    double seat_height_m = 0.45;
  };
  PersonInstant evaluate(const Phase& phase, double t_s) const;

  const human_model::Person& person_;
  std::vector<Phase> phases_;  ///< the first one is the initial standing phase
};

/// Inside the cabin's interior (cell frame): |x| < 2.5 m and |y| < 1.8 m.
bool insideCabin(const Eigen::Vector2d& xy);

}  // namespace cell_sim
