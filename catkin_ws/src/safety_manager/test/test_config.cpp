// config/safety_manager.yaml through the reader the nodelet uses: the shipped file is accepted
// with its values, a misspelt key refuses to start naming it, and the rules' couplings are checked.
#include <gtest/gtest.h>

#include <functional>

#include "safety_manager/config.h"

using cell_model::ConfigError;
using cell_model::ConfigReader;
using safety_manager::readSafetyManagerConfig;

namespace
{

YAML::Node shipped() { return YAML::LoadFile(std::string(CONFIG_DIR) + "/safety_manager.yaml"); }

std::string startError(const YAML::Node& params)
{
  try
  {
    ConfigReader r(params, "/safety_manager");
    readSafetyManagerConfig(r);
    r.finish();
  }
  catch (const ConfigError& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SafetyManagerConfig, TheShippedFileIsAcceptedWithItsValues)
{
  YAML::Node p = shipped();
  p["key_file"] = "/k";  // what the launch file adds
  p["event_log_file"] = "/e";
  p["state_file"] = "/s";
  ConfigReader r(p, "/safety_manager");
  const auto m = readSafetyManagerConfig(r);
  EXPECT_NO_THROW(r.finish());
  EXPECT_DOUBLE_EQ(m.rules.d_min_m, 0.05);
  EXPECT_DOUBLE_EQ(m.rules.d_max_m, 0.25);
  EXPECT_DOUBLE_EQ(m.rules.distance.max_age_s, 0.15);
  EXPECT_EQ(m.request_senders, (std::vector<std::string>{ "/safety_request", "/session_executor", "/cell_hmi" }));
  EXPECT_EQ(m.initial_phase, "MF");
  EXPECT_EQ(r.effective().count("key_file"), 0u) << "where the key is kept is not hashed";
}

TEST(SafetyManagerConfig, AMisspeltKeyRefusesToStartNamingIt)
{
  YAML::Node p = shipped();
  p["hysterisis_m"] = 0.03;
  EXPECT_EQ(startError(p), "/safety_manager: unknown parameter ~hysterisis_m (did you mean ~hysteresis_m?)");
  p = shipped();
  p["inputs"]["distanse"] = p["inputs"]["distance"];
  EXPECT_EQ(startError(p), "/safety_manager: unknown parameter ~inputs/distanse (did you mean ~inputs/distance?)");
  p = shipped();
  p["inputs"]["distance"]["max_age"] = 0.1;
  EXPECT_EQ(startError(p), "/safety_manager: unknown parameter ~inputs/distance/max_age (did you mean ~inputs/distance/max_age_s?)");
}

TEST(SafetyManagerConfig, RulesAndListsAreChecked)
{
  YAML::Node p = shipped();
  p["d_min_m"] = 0.3;
  EXPECT_NE(startError(p).find("d_min_m"), std::string::npos) << startError(p);
  p = shipped();
  p["initial_phase"] = "XX";
  EXPECT_NE(startError(p).find("'XX' is not one of"), std::string::npos) << startError(p);
  p = shipped();
  p["request_senders"] = YAML::Load("[]");
  EXPECT_EQ(startError(p), "/safety_manager: parameter ~request_senders must name at least one sender");
  p = shipped();
  p["rate_hz"] = 5;
  EXPECT_EQ(startError(p), "/safety_manager: parameter ~rate_hz must be in [10, 1000], is 5");
}
