// The RWS 1.0 client against the protocol-level fake controller: Digest authentication once,
// then the session cookies; the speed ratio set and read back; the controller's refusals
// (wrong password, not in auto mode, a value outside 0..100) and no controller at all reported,
// never thrown.
#include <gtest/gtest.h>

#include <httplib.h>

#include "robot_interface/fake_rws_controller.h"
#include "robot_interface/rws_client.h"

using namespace robot_interface;

namespace
{

RwsConfig configFor(int port, const std::string& password = "robotics")
{
  RwsConfig c;
  c.host = "127.0.0.1";
  c.port = port;
  c.password = password;
  return c;
}

}  // namespace

TEST(RwsClient, SetsAndReadsTheSpeedRatioAuthenticatingOnceThenBySessionCookie)
{
  FakeRwsController fake;
  const int port = fake.start();
  ASSERT_GT(port, 0);
  RwsClient client(configFor(port));
  int ratio = -1;
  RwsResult r = client.getSpeedRatio(ratio);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(ratio, 100);
  EXPECT_EQ(fake.challenges(), 1u) << "the first request is challenged";
  EXPECT_EQ(fake.sessions(), 1u);
  EXPECT_EQ(client.cookies().count("-http-session-"), 1u);
  EXPECT_EQ(client.cookies().count("ABBCX"), 1u);
  for (int v : { 60, 25, 0, 100 })
  {
    r = client.setSpeedRatio(v);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.status, 204);
    ASSERT_TRUE(client.getSpeedRatio(ratio).ok);
    EXPECT_EQ(ratio, v);
  }
  EXPECT_EQ(fake.history(), (std::vector<int>{ 60, 25, 0, 100 }));
  EXPECT_EQ(fake.challenges(), 1u) << "later requests ride on the session cookie";
  EXPECT_EQ(fake.sessions(), 1u);
  std::string mode;
  ASSERT_TRUE(client.getOperationMode(mode).ok);
  EXPECT_EQ(mode, "AUTO");
}

TEST(RwsClient, TheControllersRefusalsAreReportedNotThrown)
{
  FakeRwsController fake;
  const int port = fake.start();
  ASSERT_GT(port, 0);
  {
    RwsClient wrong(configFor(port, "not-the-password"));
    const RwsResult r = wrong.setSpeedRatio(50);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.status, 401);
    EXPECT_NE(r.error.find("refused"), std::string::npos) << r.error;
    EXPECT_TRUE(fake.history().empty());
  }
  RwsClient client(configFor(port));
  RwsResult r = client.setSpeedRatio(101);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, 0) << "not sent";
  EXPECT_EQ(client.setSpeedRatio(-1).status, 0);
  fake.setOperationMode("MANR");
  r = client.setSpeedRatio(50);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(r.error.find("auto mode"), std::string::npos) << r.error;
  std::string mode;
  ASSERT_TRUE(client.getOperationMode(mode).ok);
  EXPECT_EQ(mode, "MANR");
  EXPECT_TRUE(fake.history().empty());
  // The fake itself refuses what the manual says it must (raw requests, bypassing the client).
  fake.setOperationMode("AUTO");
  httplib::Client raw("127.0.0.1", port);
  raw.set_digest_auth("Default User", "robotics");
  auto res = raw.Post("/rw/panel/speedratio?action=setspeedratio", "speed-ratio=abc", "application/x-www-form-urlencoded");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  res = raw.Post("/rw/panel/speedratio?action=setspeedratio", "speed-ratio=140", "application/x-www-form-urlencoded");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  res = raw.Get("/rw/panel/nothing");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
}

TEST(RwsClient, NoControllerOrASlowOneIsATimeoutReported)
{
  int free_port = 0;
  {
    FakeRwsController probe;
    free_port = probe.start();
    ASSERT_GT(free_port, 0);
  }  // closed again: nobody listens there now
  RwsConfig c = configFor(free_port);
  c.connect_timeout_s = 0.2;
  c.read_timeout_s = 0.2;
  RwsClient client(c);
  RwsResult r = client.setSpeedRatio(50);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.error.find("no answer"), std::string::npos) << r.error;

  FakeRwsController slow;
  const int port = slow.start();
  slow.setDelayMs(600);
  c = configFor(port);
  c.read_timeout_s = 0.2;
  RwsClient impatient(c);
  r = impatient.setSpeedRatio(50);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no answer"), std::string::npos) << r.error;
}

TEST(RwsSpan, ReadsTheNamedSpan)
{
  EXPECT_EQ(rwsSpan("<li><span class=\"speedratio\">25</span></li>", "speedratio"), "25");
  EXPECT_EQ(rwsSpan("<span class=\"opmode\">AUTO</span>", "speedratio"), "");
  EXPECT_EQ(rwsSpan("<span class=\"speedratio\">25", "speedratio"), "");
}
