// Camera health (section 6.3): every check can fail the camera, and good frames bring it back.
#include <gtest/gtest.h>

#include <vector>

#include "depth_safety/sensor_health.h"

using namespace depth_safety;

namespace
{

bool has(const HealthReport& r, const std::string& text)
{
  for (const auto& reason : r.reasons)
    if (reason.find(text) != std::string::npos)
      return true;
  return false;
}

// Feeds `n` frames at `rate` Hz from `t0`, each a different image with `invalid` of 1000 pixels invalid.
double feed(SensorHealthMonitor& m, double t0, int n, double rate, std::size_t invalid = 10, std::uint64_t hash_base = 1)
{
  double t = t0;
  for (int i = 0; i < n; ++i, t += 1.0 / rate)
    m.onFrame(t, t, invalid, 1000, hash_base + static_cast<std::uint64_t>(i));
  return t - 1.0 / rate;
}

}  // namespace

TEST(SensorHealth, NothingYetIsAFault)
{
  SensorHealthMonitor m{ HealthConfig() };
  const HealthReport r = m.evaluate(0.0);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r, "no frame yet"));
}

TEST(SensorHealth, GoodFramesAtThirtyHertzAreHealthy)
{
  SensorHealthMonitor m{ HealthConfig() };
  const double last = feed(m, 10.0, 60, 30.0);
  const HealthReport r = m.evaluate(last + 0.01);
  EXPECT_TRUE(r.ok) << (r.reasons.empty() ? "" : r.reasons[0]);
  EXPECT_NEAR(r.rate_hz, 30.0, 0.5);
}

TEST(SensorHealth, EachCheckFailsTheCamera)
{
  {
    SensorHealthMonitor m{ HealthConfig() };
    const double last = feed(m, 0.0, 20, 10.0);  // F = 10 Hz < F_th = 20 Hz
    EXPECT_TRUE(has(m.evaluate(last), "below F_th"));
  }
  {
    SensorHealthMonitor m{ HealthConfig() };
    const double last = feed(m, 0.0, 40, 30.0, 400);  // 40 % invalid > 30 %
    EXPECT_TRUE(has(m.evaluate(last), "invalid pixels"));
  }
  {
    SensorHealthMonitor m{ HealthConfig() };
    const double last = feed(m, 0.0, 40, 30.0);
    EXPECT_TRUE(has(m.evaluate(last + 0.5), "stale"));  // steady time went on, no frame
  }
  {
    SensorHealthMonitor m{ HealthConfig() };
    const double last = feed(m, 5.0, 40, 30.0);
    m.onFrame(1.0, last + 0.03, 10, 1000, 999);  // a looping bag
    EXPECT_TRUE(has(m.evaluate(last + 0.03), "backwards"));
  }
  {
    SensorHealthMonitor m{ HealthConfig() };
    double t = 0.0;
    for (int i = 0; i < 40; ++i, t += 1.0 / 30)
      m.onFrame(t, t, 10, 1000, 42);  // the same image over and over, fresh stamps
    EXPECT_TRUE(has(m.evaluate(t), "repeated"));
  }
  {
    SensorHealthMonitor m{ HealthConfig() };
    const double last = feed(m, 0.0, 40, 30.0);
    m.onMalformed(last + 0.01, "image is 640x480, camera_info says 512x424");
    EXPECT_TRUE(has(m.evaluate(last + 0.02), "malformed input: image is 640x480"));
  }
}

TEST(SensorHealth, RecoversWithGoodFrames)
{
  SensorHealthMonitor m{ HealthConfig() };
  double last = feed(m, 0.0, 40, 30.0, 500);
  EXPECT_FALSE(m.evaluate(last).ok);
  last = feed(m, last + 1.0 / 30, 40, 30.0, 10, 1000);
  EXPECT_TRUE(m.evaluate(last).ok);
}

TEST(SensorHealth, ContentHashSeesOneChangedPixel)
{
  std::vector<std::uint8_t> a(512 * 424 * 2, 7), b = a;
  b[12345] = 8;
  EXPECT_EQ(contentHash(a.data(), a.size()), contentHash(a.data(), a.size()));
  EXPECT_NE(contentHash(a.data(), a.size()), contentHash(b.data(), b.size()));
}

TEST(SensorHealth, RejectsBadConfiguration)
{
  HealthConfig c;
  c.min_rate_hz = 0;
  EXPECT_THROW(SensorHealthMonitor{ c }, std::invalid_argument);
  HealthConfig d;
  d.max_invalid_fraction = 1.5;
  EXPECT_THROW(d.validate(), std::invalid_argument);
}
