// What RobotRender sends the filter and the distance about a frame (cell_msgs/RenderInfo): the
// frame's RenderInputs survive the message, and a render info that cannot be used is refused
// with its reason; and the diagnostics' summary of rejected inputs.
#include <gtest/gtest.h>

#include <cell_msgs/RenderInfo.h>

#include <cmath>
#include <limits>

#include "cell_model/input_checks.h"
#include "depth_safety/render_info.h"

using namespace depth_safety;

namespace
{

RenderInputs someInputs()
{
  RenderInputs in;
  in.stamp_s = 1234.5;
  in.camera = { 512, 424, 365.456, 365.5, 254.878, 205.395 };
  in.pose.root_T_optical = Eigen::Translation3d(0.4, -1.2, 2.1) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, -0.5).normalized());
  in.pose.fixed_T_optical = Eigen::Translation3d(0.4, -1.2, 2.6) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, -0.5).normalized());
  in.q = { { "joint_1", 0.25 }, { "joint_2", -1.5 }, { "track_joint", 1.75 }, { "hinged_door_left_joint", 0.0 } };
  in.tool = "spindle";
  return in;
}

cell_msgs::RenderInfo messageOf(const RenderInputs& in)
{
  cell_msgs::RenderInfo m;
  toRenderInfo(in, m);
  return m;
}

}  // namespace

TEST(RenderInfo, AFramesInputsSurviveTheMessage)
{
  const RenderInputs in = someInputs();
  const cell_msgs::RenderInfo m = messageOf(in);
  ASSERT_EQ(checkRenderInfo(m, cell_model::kMaxImageSide), "");
  const RenderInputs out = fromRenderInfo(m, in.stamp_s);
  EXPECT_EQ(out.stamp_s, in.stamp_s);
  EXPECT_EQ(out.camera.width, 512);
  EXPECT_EQ(out.camera.height, 424);
  EXPECT_EQ(out.camera.fx, in.camera.fx);
  EXPECT_EQ(out.camera.fy, in.camera.fy);
  EXPECT_EQ(out.camera.cx, in.camera.cx);
  EXPECT_EQ(out.camera.cy, in.camera.cy);
  EXPECT_TRUE(out.q == in.q);
  EXPECT_EQ(out.tool, "spindle");
  EXPECT_LT((out.pose.root_T_optical.matrix() - in.pose.root_T_optical.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((out.pose.fixed_T_optical.matrix() - in.pose.fixed_T_optical.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((out.pose.fixed_T_optical.translation() - out.pose.root_T_optical.translation()).norm(), 0.4) << "the two poses kept apart";
}

TEST(RenderInfo, ARenderInfoThatCannotBeUsedIsRefusedSayingWhy)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case
  {
    const char* what;
    std::function<void(cell_msgs::RenderInfo&)> spoil;
    const char* reason;
  };
  const Case cases[] = {
    { "no pixels", [](cell_msgs::RenderInfo& m) { m.width = 0; }, "a camera of 0x424 pixels" },
    { "too large", [](cell_msgs::RenderInfo& m) { m.height = cell_model::kMaxImageSide + 1; }, "a camera of 512x8193 pixels" },
    { "NaN focal length", [&](cell_msgs::RenderInfo& m) { m.fx = nan; }, "the camera model is not finite" },
    { "negative focal length", [](cell_msgs::RenderInfo& m) { m.fy = -365.0; }, "the focal lengths are not > 0" },
    { "NaN translation", [&](cell_msgs::RenderInfo& m) { m.root_T_optical.translation.y = nan; }, "a camera pose is not finite" },
    { "not a unit quaternion", [](cell_msgs::RenderInfo& m) { m.fixed_T_optical.rotation.w += 0.1; }, "not a unit quaternion" },
    { "all-zero quaternion", [](cell_msgs::RenderInfo& m) { m.root_T_optical.rotation = geometry_msgs::Quaternion(); m.root_T_optical.rotation.w = 0.0; }, "not a unit quaternion" },
    { "fewer positions", [](cell_msgs::RenderInfo& m) { m.joint_positions.pop_back(); }, "joint positions: 4 names but 3 positions" },
    { "a name twice", [](cell_msgs::RenderInfo& m) { m.joint_names[1] = m.joint_names[0]; }, "' twice" },
    { "an empty name", [](cell_msgs::RenderInfo& m) { m.joint_names[2].clear(); }, "an empty joint name" },
    { "NaN position", [&](cell_msgs::RenderInfo& m) { m.joint_positions[3] = nan; }, "position not finite" },
  };
  for (const Case& c : cases)
  {
    cell_msgs::RenderInfo m = messageOf(someInputs());
    c.spoil(m);
    const std::string why = checkRenderInfo(m, cell_model::kMaxImageSide);
    EXPECT_NE(why.find(c.reason), std::string::npos) << c.what << ": " << why;
    EXPECT_EQ(why.rfind("render info: ", 0), 0u) << c.what << ": " << why;
  }
}
