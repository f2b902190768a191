#include "depth_safety/joint_history.h"

#include <stdexcept>

namespace depth_safety
{

void JointHistory::add(JointSample sample)
{
  if (sample.names.size() != sample.positions.size())
    throw std::invalid_argument("a joint state has " + std::to_string(sample.names.size()) + " names and " +
                                std::to_string(sample.positions.size()) + " positions");
  if (!samples_.empty() && sample.stamp_s < samples_.back().stamp_s)
    samples_.clear();  // time went backwards: start afresh
  interval_s_ = samples_.empty() ? 0.0 : sample.stamp_s - samples_.back().stamp_s;
  samples_.push_back(std::move(sample));
  while (samples_.size() > 2 && samples_.back().stamp_s - samples_.front().stamp_s > keep_s_)
    samples_.pop_front();
}

cell_model::JointPositions JointHistory::positions(const JointSample& sample)
{
  cell_model::JointPositions q;
  for (std::size_t i = 0; i < sample.names.size(); ++i)
    q[sample.names[i]] = sample.positions[i];
  return q;
}

cell_model::JointPositions JointHistory::at(double stamp_s, double max_extrapolation_s) const
{
  if (samples_.empty())
    throw std::runtime_error("no joint states yet");
  const JointSample& newest = samples_.back();
  if (stamp_s >= newest.stamp_s)
  {
    if (stamp_s - newest.stamp_s > max_extrapolation_s)
      throw std::runtime_error("the newest joint state is " + std::to_string(stamp_s - newest.stamp_s) +
                               " s older than the requested instant");
    return positions(newest);
  }
  if (stamp_s < samples_.front().stamp_s)
    throw std::runtime_error("the requested instant is older than every buffered joint state");
  for (std::size_t i = 1; i < samples_.size(); ++i)
    if (samples_[i].stamp_s >= stamp_s)
    {
      const JointSample& a = samples_[i - 1];
      const JointSample& b = samples_[i];
      const double span = b.stamp_s - a.stamp_s;
      const double w = span > 0.0 ? (stamp_s - a.stamp_s) / span : 0.0;
      cell_model::JointPositions q = positions(a);
      for (std::size_t j = 0; j < b.names.size(); ++j)
      {
        auto it = q.find(b.names[j]);
        q[b.names[j]] = it == q.end() ? b.positions[j] : it->second + w * (b.positions[j] - it->second);
      }
      return q;
    }
  return positions(newest);
}

cell_model::JointPositions JointHistory::heldAt(double stamp_s, double max_hold_s) const
{
  if (samples_.empty())
    throw std::runtime_error("no joint states yet");
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
    if (it->stamp_s <= stamp_s)
    {
      if (stamp_s - it->stamp_s > max_hold_s)
        throw std::runtime_error("the newest joint state before the requested instant is " +
                                 std::to_string(stamp_s - it->stamp_s) + " s older");
      return positions(*it);
    }
  throw std::runtime_error("the requested instant is older than every buffered joint state");
}

bool JointHistory::settledAt(double stamp_s) const
{
  if (samples_.empty())
    return false;
  const double newest = samples_.back().stamp_s;
  return newest >= stamp_s || (interval_s_ > 0.0 && newest + interval_s_ > stamp_s);
}

}  // namespace depth_safety
