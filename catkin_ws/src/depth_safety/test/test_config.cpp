// config/depth_safety.yaml through the one reader every nodelet of the pipeline uses: the shipped
// file is accepted, a misspelt key anywhere in it refuses to start naming it, couplings between
// the nodelets' parts are checked, and the hash is the file's, whichever nodelet reads it.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "depth_safety/config.h"

using cell_model::ConfigError;
using cell_model::ConfigReader;
using depth_safety::DepthSafetyConfig;
using depth_safety::depthSafetyKeys;
using depth_safety::readDepthSafetyConfig;

namespace
{

YAML::Node shipped() { return YAML::LoadFile(std::string(CONFIG_DIR) + "/depth_safety.yaml"); }

// What a nodelet does at start: the file plus its launch-given keys, every key read, finished.
std::string startError(const YAML::Node& params, const std::function<void(ConfigReader&)>& own = {})
{
  try
  {
    ConfigReader r(params, "/nodelet");
    readDepthSafetyConfig(r);
    if (own)
      own(r);
    r.finish();
  }
  catch (const ConfigError& e)
  {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DepthSafetyConfig, TheShippedFileIsAcceptedWithItsValues)
{
  ConfigReader r(shipped(), "/nodelet");
  const DepthSafetyConfig c = readDepthSafetyConfig(r);
  EXPECT_NO_THROW(r.finish());
  // Values as written in the file (not the structs' defaults).
  EXPECT_DOUBLE_EQ(c.health.max_invalid_fraction, 0.4);
  EXPECT_DOUBLE_EQ(c.distance.rho_m, 0.5);
  EXPECT_DOUBLE_EQ(c.fusion.rho_m, 0.5) << "one rho for the Distance nodelets and the fusion";
  EXPECT_DOUBLE_EQ(c.fusion.discontinuity.occlusion_margin_m, 0.2);
  EXPECT_DOUBLE_EQ(c.fusion.separation.stopping_time_s, 0.339);
  EXPECT_EQ(c.fusion.cameras, (std::vector<std::string>{ "kinect_inner_left", "kinect_inner_right" }));
  EXPECT_FLOAT_EQ(c.obstacles.max_depth_m, 4.49f);
  EXPECT_EQ(c.distance.occlusion, depth_safety::Occlusion::NearestOnRay);
  EXPECT_DOUBLE_EQ(c.calibration.max_translation_mm, 10.0);
  EXPECT_DOUBLE_EQ(c.calibration.period_s, 0.5);
}

TEST(DepthSafetyConfig, AMisspeltKeyAnywhereInTheFileRefusesToStartNamingIt)
{
  for (const auto& [wrong, right] : std::vector<std::pair<std::string, std::string>>{
           { "padding_ofset_m", "padding_offset_m" },
           { "max_invalid_fracton", "max_invalid_fraction" },
           { "rho", "rho_m" },
           { "min_rate_hz_fussed", "min_rate_hz_fused" } })
  {
    YAML::Node params = shipped();
    params[wrong] = params[right];
    params.remove(right);
    EXPECT_EQ(startError(params), "/nodelet: unknown parameter ~" + wrong + " (did you mean ~" + right + "?)");
  }
  YAML::Node params = shipped();
  params["discontinuity"]["holds_s"] = 1.0;
  EXPECT_EQ(startError(params), "/nodelet: unknown parameter ~discontinuity/holds_s (did you mean ~discontinuity/hold_s?)");
  params = shipped();
  params["calibration"]["max_rotaton_deg"] = 0.5;
  EXPECT_EQ(startError(params),
            "/nodelet: unknown parameter ~calibration/max_rotaton_deg (did you mean ~calibration/max_rotation_deg?)");
  params = shipped();
  params["calibration"]["final_association_m"] = 0.3;  // beyond the first pass's gate
  EXPECT_NE(startError(params).find("calibration/final_association_m"), std::string::npos) << startError(params);
  params = shipped();
  params["d_min_m"] = 0.05;
  EXPECT_EQ(startError(params), "/nodelet: unknown parameter ~d_min_m")
      << "d_min and d_max are the safety manager's: this file no longer takes them";
}

TEST(DepthSafetyConfig, RangesAndCouplingsNameTheKeys)
{
  YAML::Node p = shipped();
  p["max_obstacle_depth_m"] = 4.6;
  EXPECT_NE(startError(p).find("~max_obstacle_depth_m (4.6) must be below ~max_depth_m (4.5)"), std::string::npos) << startError(p);
  p = shipped();
  p["max_stamp_step_back_s"] = 0.05;
  EXPECT_NE(startError(p).find("~max_stamp_step_back_s (0.05) must be at least ~max_frame_age_s (0.1)"), std::string::npos)
      << startError(p);
  p = shipped();
  p["max_invalid_fraction"] = 1.5;
  EXPECT_NE(startError(p).find("max_invalid_fraction"), std::string::npos) << startError(p);
  p = shipped();
  p["occlusion"] = "sideways";
  EXPECT_NE(startError(p).find("sideways"), std::string::npos) << startError(p);
  p = shipped();
  p["margin_m"] = "3 cm";
  EXPECT_EQ(startError(p), "/nodelet: parameter ~margin_m wrong type (expected a number, is '3 cm')");
  p = shipped();
  p["lateral_margin_px"] = 30;
  EXPECT_EQ(startError(p), "/nodelet: parameter ~lateral_margin_px must be in [0, 20], is 30");
}

TEST(DepthSafetyConfig, TheHashIsTheFilesWhicheverNodeletReadsIt)
{
  auto hashOf = [](const YAML::Node& params, const std::string& camera) {
    ConfigReader r(params, "/n");
    readDepthSafetyConfig(r);
    std::string c;
    if (!camera.empty())
      r.require("camera", c);
    r.finish();
    return r.hash(depthSafetyKeys());
  };
  YAML::Node left = shipped(), right = shipped();
  left["camera"] = "kinect_inner_left";
  right["camera"] = "kinect_inner_right";
  const std::string h = hashOf(shipped(), "");
  EXPECT_EQ(hashOf(left, "kinect_inner_left"), h) << "a launch-given key is not the file's";
  EXPECT_EQ(hashOf(right, "kinect_inner_right"), h);
  YAML::Node changed = shipped();
  changed["discontinuity"]["occlusion_margin_m"] = 0.25;
  EXPECT_NE(hashOf(changed, ""), h);
  YAML::Node defaults_spelt = shipped();
  defaults_spelt["fixed_frame"] = "cell";  // the default, now written out
  EXPECT_EQ(hashOf(defaults_spelt, ""), h);
}
