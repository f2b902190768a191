#include "cell_model/sensor_health.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace cell_model
{

void HealthConfig::validate() const
{
  if (!(min_rate_hz > 0.0))
    throw std::invalid_argument("health 'min_rate_hz' must be > 0");
  if (!(max_invalid_fraction > 0.0 && max_invalid_fraction <= 1.0))
    throw std::invalid_argument("health 'max_invalid_fraction' must be in (0, 1]");
  if (!(max_age_s > 0.0))
    throw std::invalid_argument("health 'max_age_s' must be > 0");
  if (max_repeats < 1)
    throw std::invalid_argument("health 'max_repeats' must be >= 1");
  if (!(rate_window_s > 0.0))
    throw std::invalid_argument("health 'rate_window_s' must be > 0");
}

SensorHealthMonitor::SensorHealthMonitor(const HealthConfig& config) : config_(config) { config_.validate(); }

void SensorHealthMonitor::onFrame(double stamp_s, double arrival_s, std::size_t invalid_pixels, std::size_t pixels,
                                  std::uint64_t content_hash)
{
  backwards_ = any_ && stamp_s <= last_stamp_;
  if (backwards_)
    stamps_.clear();  // a looping bag or a reset clock: measure the rate afresh
  repeats_ = any_ && content_hash == last_hash_ ? repeats_ + 1 : 0;
  any_ = true;
  last_stamp_ = stamp_s;
  last_arrival_ = arrival_s;
  last_hash_ = content_hash;
  invalid_fraction_ = pixels > 0 ? static_cast<double>(invalid_pixels) / static_cast<double>(pixels) : 1.0;
  malformed_.clear();
  stamps_.push_back(stamp_s);
  while (!stamps_.empty() && stamps_.front() < stamp_s - config_.rate_window_s)
    stamps_.pop_front();
}

void SensorHealthMonitor::onMalformed(double arrival_s, const std::string& why)
{
  malformed_ = why;
  last_arrival_ = arrival_s;
}

HealthReport SensorHealthMonitor::evaluate(double now_s) const
{
  HealthReport r;
  r.invalid_fraction = invalid_fraction_;
  r.repeats = repeats_;
  r.age_s = any_ || !malformed_.empty() ? now_s - last_arrival_ : INFINITY;
  // F over the window: frames per second from the stamps (the first window counts from the
  // first frame, so that a starting camera is not judged on an empty window).
  if (stamps_.size() >= 2)
    r.rate_hz = static_cast<double>(stamps_.size() - 1) / std::max(stamps_.back() - stamps_.front(), 1e-9);
  auto fail = [&](const std::string& why) { r.reasons.push_back(why); };
  std::ostringstream s;
  if (!any_)
    fail("no " + config_.frame_name + " yet");
  if (!malformed_.empty())
    fail("malformed input: " + malformed_);
  if (any_ && r.age_s > config_.max_age_s)
  {
    s.str("");
    s << "stale: last " << config_.frame_name << " " << r.age_s << " s ago (max " << config_.max_age_s << " s)";
    fail(s.str());
  }
  if (any_ && stamps_.size() >= 2 && r.rate_hz < config_.min_rate_hz)
  {
    s.str("");
    s << config_.frame_name << " rate " << r.rate_hz << " Hz below F_th " << config_.min_rate_hz << " Hz";
    fail(s.str());
  }
  if (any_ && stamps_.size() < 2)
    fail(config_.frame_name + " rate not known yet");
  if (any_ && invalid_fraction_ > config_.max_invalid_fraction)
  {
    s.str("");
    s << "invalid " << config_.element_name << " " << 100.0 * invalid_fraction_ << " % above n_th " << 100.0 * config_.max_invalid_fraction << " %";
    fail(s.str());
  }
  if (backwards_)
    fail("stamp went backwards");
  if (repeats_ >= config_.max_repeats)
    fail(config_.frame_name + " repeated unchanged " + std::to_string(repeats_) + " times");
  r.ok = r.reasons.empty();
  return r;
}

std::uint64_t contentHash(const std::uint8_t* data, std::size_t bytes)
{
  std::uint64_t h = 1469598103934665603ull;
  std::size_t i = 0;
  for (; i + 8 <= bytes; i += 8)
  {
    std::uint64_t word;
    std::memcpy(&word, data + i, 8);
    h = (h ^ word) * 1099511628211ull;
  }
  for (; i < bytes; ++i)
    h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

}  // namespace cell_model
