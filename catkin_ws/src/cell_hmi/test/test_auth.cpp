// The HMI's door: argon2id hashes, the failed-login limits, login sessions and their tokens.
#include <gtest/gtest.h>

#include <set>

#include "cell_hmi/auth.h"

using namespace cell_hmi;

TEST(Passwords, AreStoredAsSaltedArgon2idHashesAndVerifyOnlyTheRightOne)
{
  const std::string a = hashPassword("correct horse battery");
  const std::string b = hashPassword("correct horse battery");
  EXPECT_EQ(a.rfind("$argon2id$", 0), 0u) << a;
  EXPECT_NE(a, b) << "a random salt each time";
  EXPECT_EQ(a.find("correct horse"), std::string::npos) << "never in clear";
  EXPECT_TRUE(verifyPassword(a, "correct horse battery"));
  EXPECT_TRUE(verifyPassword(b, "correct horse battery"));
  EXPECT_FALSE(verifyPassword(a, "correct horse batterx"));
  EXPECT_FALSE(verifyPassword(a, ""));
  EXPECT_FALSE(verifyPassword("", "correct horse battery"));
  EXPECT_FALSE(verifyPassword("$argon2id$v=19$m=65536,t=2,p=1$garbage", "correct horse battery"));
  EXPECT_FALSE(verifyPassword("correct horse battery", "correct horse battery")) << "a clear text is no hash";
}

TEST(Passwords, NamesAndPasswordsAreChecked)
{
  EXPECT_EQ(passwordProblem("0123456789"), "");
  EXPECT_NE(passwordProblem("short"), "");
  EXPECT_NE(passwordProblem(std::string(129, 'x')), "");
  EXPECT_EQ(userNameProblem("anna.b-2_x"), "");
  EXPECT_NE(userNameProblem(""), "");
  EXPECT_NE(userNameProblem("a b"), "");
  EXPECT_NE(userNameProblem("<script>"), "");
  EXPECT_NE(userNameProblem(std::string(33, 'a')), "");
  EXPECT_EQ(parseRole("operator"), Role::Operator);
  EXPECT_EQ(parseRole("supervisor"), Role::Supervisor);
  EXPECT_FALSE(parseRole("admin"));
}

TEST(LoginLimiter, AfterFiveFailuresEachAttemptWaitsTwiceAsLongUpToTheCap)
{
  LoginLimiter limiter(5, 300.0);
  double t = 100.0;
  for (int i = 0; i < 5; ++i)
  {
    EXPECT_EQ(limiter.waitS("anna", "10.0.0.1", t), 0.0) << "failure " << i << " is free";
    limiter.failed("anna", "10.0.0.1", t);
  }
  EXPECT_DOUBLE_EQ(limiter.waitS("anna", "10.0.0.1", t), 1.0);       // 2^0 after the 5th
  EXPECT_DOUBLE_EQ(limiter.waitS("anna", "10.0.0.2", t), 1.0) << "the name is limited from any client";
  EXPECT_DOUBLE_EQ(limiter.waitS("bert", "10.0.0.1", t), 1.0) << "the client is limited for any name";
  EXPECT_EQ(limiter.waitS("bert", "10.0.0.2", t), 0.0);
  t += 1.0;
  EXPECT_EQ(limiter.waitS("anna", "10.0.0.1", t), 0.0);
  limiter.failed("anna", "10.0.0.1", t);
  EXPECT_DOUBLE_EQ(limiter.waitS("anna", "10.0.0.1", t), 2.0);
  for (int i = 0; i < 20; ++i)
    limiter.failed("anna", "10.0.0.1", t);
  EXPECT_DOUBLE_EQ(limiter.waitS("anna", "10.0.0.1", t), 300.0) << "capped";
  limiter.succeeded("anna", "10.0.0.1");
  EXPECT_EQ(limiter.waitS("anna", "10.0.0.1", t), 0.0) << "a success clears both";
}

TEST(LoginSessions, TokensAreRandomAndExpireWhenIdleOrOld)
{
  LoginSessions sessions(60.0, 600.0);
  std::set<std::string> tokens;
  for (int i = 0; i < 50; ++i)
    tokens.insert(sessions.open("u" + std::to_string(i), Role::Operator, 0.0));
  EXPECT_EQ(tokens.size(), 50u);
  for (const auto& t : tokens)
    EXPECT_EQ(t.size(), 64u);
  const std::string token = sessions.open("anna", Role::Supervisor, 0.0);
  auto login = sessions.find(token, 30.0);
  ASSERT_TRUE(login);
  EXPECT_EQ(login->user, "anna");
  EXPECT_EQ(login->role, Role::Supervisor);
  EXPECT_EQ(login->csrf.size(), 64u);
  EXPECT_NE(login->csrf, token);
  EXPECT_TRUE(sessions.find(token, 89.0)) << "each request refreshes the idle time";
  EXPECT_FALSE(sessions.find(token, 150.0)) << "61 s idle";
  EXPECT_FALSE(sessions.find(token, 10.0)) << "gone once expired";
  // Kept busy, it still ends at max_s after the login.
  const std::string busy = sessions.open("bert", Role::Operator, 0.0);
  for (double t = 50.0; t < 600.0; t += 50.0)
    EXPECT_TRUE(sessions.find(busy, t)) << t;
  EXPECT_FALSE(sessions.find(busy, 601.0));
  const std::string c = sessions.open("carl", Role::Operator, 0.0);
  sessions.close(c);
  EXPECT_FALSE(sessions.find(c, 1.0));
  const std::string d = sessions.open("dora", Role::Operator, 0.0), e = sessions.open("dora", Role::Operator, 0.0);
  sessions.closeUser("dora");
  EXPECT_FALSE(sessions.find(d, 1.0));
  EXPECT_FALSE(sessions.find(e, 1.0));
  EXPECT_FALSE(sessions.find("", 1.0));
  EXPECT_FALSE(sessions.find(std::string(64, '0'), 1.0));
}

TEST(Secrets, CompareWholly)
{
  EXPECT_TRUE(sameSecret("abc", "abc"));
  EXPECT_FALSE(sameSecret("abc", "abd"));
  EXPECT_FALSE(sameSecret("abc", "ab"));
  EXPECT_FALSE(sameSecret("", "a"));
}
