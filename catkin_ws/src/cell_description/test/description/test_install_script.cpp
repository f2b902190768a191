// The install script: it reports what is missing, and names a package the archives cannot provide.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace
{

struct Result
{
  int exit_code;
  std::string output;
};

Result run(const std::string& command)
{
  Result r{ -1, "" };
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe)
    return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe))
    r.output += buffer.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kScript = std::string(CELL_REPO_ROOT) + "/scripts/install_deps.sh";

}  // namespace

TEST(InstallScript, EverythingIsInstalledAfterTheInstall)
{
  // The test command runs the install first, so nothing may be missing here.
  const Result r = run("bash " + kScript + " --check");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(InstallScript, NamesThePackageThatCannotBeHad)
{
  const Result r = run("CELL_EXTRA_PACKAGES='cell-stack-no-such-package' bash " + kScript + " --dry-run");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cannot be had"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cell-stack-no-such-package"), std::string::npos) << r.output;
  // Only that one is named as unavailable: the real packages resolve.
  const auto line_start = r.output.find("cannot be had");
  const std::string line = r.output.substr(line_start, r.output.find('\n', line_start) - line_start);
  EXPECT_EQ(line.find("libosmesa6-dev"), std::string::npos) << line;
}
