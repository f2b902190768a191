// Camera health (section 6.3): every check can fail the camera, and good frames bring it back.
// And the input checks (input_checks.h) that decide which frames are malformed: each rule fails
// its input, and the inputs the simulator sends pass.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include "cell_model/input_checks.h"
#include "cell_model/sensor_health.h"

using namespace cell_model;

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

// ---------------------------------------------------------------------------------------------
// Input checks

namespace
{

sensor_msgs::Image goodImage(const std::string& encoding = "16UC1")
{
  sensor_msgs::Image m;
  m.header.frame_id = "kinect_inner_left_depth_optical_frame";
  m.encoding = encoding;
  m.width = 512;
  m.height = 424;
  m.step = m.width * (encoding == "16UC1" ? 2 : 4);
  m.data.assign(static_cast<std::size_t>(m.step) * m.height, 0);
  return m;
}

// As the simulator sends it.
sensor_msgs::JointState goodJoints()
{
  sensor_msgs::JointState m;
  m.name = { "track_joint", "joint_1", "joint_2" };
  m.position = { 0.0, 1.5, -0.3 };
  return m;
}

}  // namespace

TEST(InputChecks, ImagesWhoseDataDoesNotHoldWhatTheHeaderSaysAreRejected)
{
  EXPECT_EQ(checkImage(imageLayout(goodImage())), "");
  EXPECT_EQ(checkImage(imageLayout(goodImage("32FC1")), "32FC1"), "");
  sensor_msgs::Image m = goodImage();
  m.encoding = "rgb8";
  EXPECT_NE(checkImage(imageLayout(m)).find("encoding"), std::string::npos);
  EXPECT_NE(checkImage(imageLayout(goodImage()), "32FC1"), "") << "another encoding than asked for";
  m = goodImage();
  m.is_bigendian = 1;
  EXPECT_NE(checkImage(imageLayout(m)), "");
  m = goodImage();
  m.height = 425;  // one row more than the data holds: reading it would overrun
  EXPECT_NE(checkImage(imageLayout(m)).find("data of"), std::string::npos);
  m = goodImage();
  m.data.push_back(0);  // more data than the header says: not this image
  EXPECT_NE(checkImage(imageLayout(m)), "");
  m = goodImage();
  m.step = 1023;  // less than a row of 512 16-bit pixels
  EXPECT_NE(checkImage(imageLayout(m)).find("step"), std::string::npos);
  m = goodImage("32FC1");
  m.step = 2050;  // rows of floats at odd offsets
  m.data.assign(static_cast<std::size_t>(m.step) * m.height, 0);
  EXPECT_NE(checkImage(imageLayout(m)).find("step"), std::string::npos);
  m = goodImage();
  m.width = 0;
  EXPECT_NE(checkImage(imageLayout(m)), "");
  m = goodImage();
  m.width = 100000;  // a corrupted header
  m.step = 200000;
  EXPECT_NE(checkImage(imageLayout(m)), "");
  // step * height must not wrap around: 2^31 * 2 rows in 32 bits would be 0.
  m = goodImage();
  m.width = 4096;
  m.step = 0x80000000u;
  m.height = 2;
  m.data.clear();
  EXPECT_NE(checkImage(imageLayout(m)), "");
}

TEST(InputChecks, JointStatesNeedOneFiniteValuePerUniqueName)
{
  EXPECT_EQ(checkJointState(goodJoints()), "");
  sensor_msgs::JointState m = goodJoints();
  m.position.pop_back();
  EXPECT_NE(checkJointState(m).find("3 names and 2 positions"), std::string::npos);
  m = goodJoints();
  m.velocity = { 0.0 };
  EXPECT_NE(checkJointState(m).find("velocities"), std::string::npos);
  m = goodJoints();
  m.effort = { 0.0, 0.0 };
  EXPECT_NE(checkJointState(m).find("efforts"), std::string::npos);
  m = goodJoints();
  m.position[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(checkJointState(m).find("joint_1"), std::string::npos);
  m = goodJoints();
  m.velocity = { 0.0, std::numeric_limits<double>::infinity(), 0.0 };
  EXPECT_NE(checkJointState(m), "");
  m = goodJoints();
  m.name[2] = "joint_1";
  EXPECT_NE(checkJointState(m).find("twice"), std::string::npos);
  m = goodJoints();
  m.name[0] = "";
  EXPECT_NE(checkJointState(m), "");
}

TEST(InputChecks, CellIOListsMatchAndTheToolIsKnown)
{
  struct CellIO
  {
    std::vector<std::string> door_names{ "sliding_door_left" };
    std::vector<double> door_positions{ 0.0 };
    std::vector<std::uint8_t> door_closed{ 1 };
    std::vector<std::string> tool_names{ "spindle" };
    std::vector<std::uint8_t> tool_parked{ 0 };
    std::string mounted_tool = "spindle";
  };
  const std::vector<std::string> tools{ "spindle", "qa_head" };
  EXPECT_EQ(checkCellIO(CellIO(), tools), "");
  CellIO io;
  io.mounted_tool = "";
  EXPECT_EQ(checkCellIO(io, tools), "") << "no tool mounted";
  io.mounted_tool = "chainsaw";
  EXPECT_NE(checkCellIO(io, tools).find("chainsaw"), std::string::npos);
  io = CellIO();
  io.door_closed.clear();
  EXPECT_NE(checkCellIO(io, tools).find("switches"), std::string::npos);
  io = CellIO();
  io.tool_parked.push_back(1);
  EXPECT_NE(checkCellIO(io, tools), "");
  io = CellIO();
  io.door_positions[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(checkCellIO(io, tools).find("finite"), std::string::npos);
}

TEST(InputChecks, StampsInTheFutureOrGoingBackAreFaults)
{
  StampCheck c(0.1, 0.0);
  EXPECT_EQ(c.check(100.0, 100.0), "");
  EXPECT_EQ(c.check(100.05, 100.0), "") << "within the tolerance ahead of the clock";
  EXPECT_NE(c.check(100.5, 100.0).find("future"), std::string::npos);
  EXPECT_EQ(c.check(100.06, 100.1), "") << "the future stamp was not taken as the newest";
  EXPECT_EQ(c.check(100.06, 100.1), "") << "the same stamp again is not going back";
  EXPECT_NE(c.check(99.0, 100.1).find("went back"), std::string::npos);
  EXPECT_EQ(c.check(99.03, 100.1), "") << "after the fault the input starts afresh (a looping bag)";
  EXPECT_NE(c.check(0.0, 100.0).find("no stamp"), std::string::npos);
  EXPECT_NE(c.check(std::numeric_limits<double>::quiet_NaN(), 100.0), "");
  EXPECT_EQ(c.check(5000.0, 0.0), "") << "the clock does not run yet: the future is not judged";

  StampCheck reordered(0.1, 0.2);  // a frame's result after newer joint states' is no fault
  EXPECT_EQ(reordered.check(10.0, 10.0), "");
  EXPECT_EQ(reordered.check(9.9, 10.0), "");
  EXPECT_NE(reordered.check(9.7, 10.0), "");
  StampCheck unchecked(0.1);  // going back is the health monitor's to judge
  EXPECT_EQ(unchecked.check(10.0, 10.0), "");
  EXPECT_EQ(unchecked.check(1.0, 10.0), "");
  StampCheck state(0.1, 0.0, true);  // a state without a stamp (latched cell I/O)
  EXPECT_EQ(state.check(0.0, 10.0), "");
  EXPECT_EQ(state.check(5.0, 10.0), "");
  EXPECT_EQ(state.check(0.0, 10.0), "") << "unset is not going back";
  EXPECT_NE(state.check(11.0, 10.0), "") << "a set stamp is still judged";
}

TEST(InputChecks, RejectionsAreCountedPerInputWithTheLastReason)
{
  InputFaults f({ "a", "b" });
  EXPECT_EQ(f.entries().size(), 2u) << "listed from the start";
  EXPECT_EQ(f.rejected(), 0u);
  f.accept("a");
  f.reject("a", "first", 1.0);
  f.reject("a", "second", 2.0);
  f.reject("b", "other", 5.0);
  EXPECT_EQ(f.rejected(), 3u);
  EXPECT_EQ(f.entries().at("a").rejected, 2u);
  EXPECT_EQ(f.entries().at("a").accepted, 1u);
  EXPECT_EQ(f.entries().at("a").last_reason, "second");
  ASSERT_EQ(f.recent(5.5, 1.0).size(), 1u);
  EXPECT_EQ(f.recent(5.5, 1.0)[0], "b: other");
  EXPECT_EQ(f.recent(5.5, 4.0).size(), 2u);
  struct Status
  {
    std::map<std::string, std::string> values;
    void add(const std::string& k, const std::string& v) { values[k] = v; }
  } status;
  addInputFaults(status, f);
  EXPECT_EQ(status.values.at("a rejected"), "2");
  EXPECT_EQ(status.values.at("a last rejection"), "second");
}

TEST(InputChecks, TheSummaryNamesTheRecentlyRejectedInputsWithTheirLastReason)
{
  InputFaults faults({ "a", "b", "c" });
  EXPECT_EQ(faults.recentSummary(10.0, 1.0), "");
  faults.reject("a", "first", 9.0);
  faults.reject("b", "old", 5.0);
  faults.reject("a", "second", 9.5);
  faults.reject("c", "third", 9.8);
  EXPECT_EQ(faults.recentSummary(10.0, 1.0), "inputs rejected: a: second; c: third");
  EXPECT_EQ(faults.recentSummary(20.0, 1.0), "");
}
