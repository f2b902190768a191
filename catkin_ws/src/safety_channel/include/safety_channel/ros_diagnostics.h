// Diagnostics every nodelet shares: an output watched with diagnostic_updater's own
// TopicDiagnostic (frequency within its band over a window, stamps within their age of the ROS
// clock: data time under /use_sim_time), in the nodelet's updater, so that it appears under the
// nodelet's name. Informational: no safety decision reads /diagnostics.
#pragma once

#include <ros/ros.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>

#include <memory>
#include <string>

namespace safety_channel
{

class OutputDiagnostic
{
public:
  /// `topic` at `min_hz`..`max_hz` (per second of the ROS clock, over 5 s), each stamp at most
  /// `max_age_s` behind the clock and `max_future_s` ahead of it.
  OutputDiagnostic(diagnostic_updater::Updater& updater, const std::string& topic, double min_hz, double max_hz,
                   double max_age_s, double max_future_s = 0.1)
    : min_hz_(min_hz), max_hz_(max_hz)
  {
    diag_ = std::make_unique<diagnostic_updater::TopicDiagnostic>(
        topic, updater, diagnostic_updater::FrequencyStatusParam(&min_hz_, &max_hz_, 0.1, 5),
        diagnostic_updater::TimeStampStatusParam(-max_future_s, max_age_s));
  }
  /// At every publication, with the message's stamp.
  void tick(const ros::Time& stamp) { diag_->tick(stamp); }

private:
  double min_hz_, max_hz_;  // FrequencyStatusParam keeps pointers to these
  std::unique_ptr<diagnostic_updater::TopicDiagnostic> diag_;
};

}  // namespace safety_channel
