// The catkin packages stay clean by catkin_lint's rules (warnings count as errors).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

TEST(Packaging, CatkinLintFindsNoProblems)
{
  const std::string command =
      "catkin_lint -W1 --strict -q " + std::string(CELL_REPO_ROOT) + "/catkin_ws/src";
  EXPECT_EQ(std::system(command.c_str()), 0) << command << " (run it to see the problems)";
}
