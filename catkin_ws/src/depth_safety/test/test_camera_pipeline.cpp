// depth_safety::CameraPipeline against the stages as the nodelets chained them before it existed
// (model render, nearestWithin, background render, filterRobot, obstaclesFromFiltered,
// robotPointsFromImage, FastDepthDistance, and for the joint states motionInCamera and
// moveRobotPoints): the same images byte for byte and the same distances, on the simulator's
// frames of a person approaching the moving robot; rendering ahead gives the same outputs; and the
// distance stage's answers without a usable frame.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "depth_safety/camera_pipeline.h"
#include "sim_depth_pipeline.h"

using namespace depth_safety;
namespace dt = depth_safety::testing;

namespace
{

DepthSafetyConfig shippedConfig()
{
  cell_model::ConfigReader r(YAML::LoadFile(std::string(CONFIG_DIR) + "/depth_safety.yaml"), "depth_safety.yaml");
  DepthSafetyConfig config = readDepthSafetyConfig(r);
  config.tools = dt::toolLinks();
  return config;
}

std::size_t differing(const cv::Mat& a, const cv::Mat& b)
{
  if (a.size() != b.size() || a.type() != b.type())
    return a.total() + b.total();
  std::size_t n = 0;
  for (int v = 0; v < a.rows; ++v)
    n += std::memcmp(a.ptr(v), b.ptr(v), a.cols * a.elemSize()) != 0 ? 1 : 0;  // rows
  return n;
}

JointSample sampleOf(const cell_sim::JointStateSample& js) { return { js.stamp_s, js.names, js.positions }; }

// The chain of stage functions the nodelets ran before CameraPipeline: the reference.
struct StageChain
{
  StageChain(const DepthSafetyConfig& c, const cell_sim::CameraConfig& camera)
    : config(c), k(dt::intrinsicsOf(camera)),
      model(dt::cellModel(), dt::cellModel().subtreeLinks(c.robot_root_link), c.tools, c.tool_mount_link, c.padding,
            camera.intrinsics.width, camera.intrinsics.height),
      fast(k, c.distance)
  {
    pinhole = cell_model::withIntrinsics<depth_render::PinholeCamera>(k);
    joints.setMaxHold(c.joint_max_hold_s);
  }

  void frame(const cv::Mat& real, double stamp, const Eigen::Isometry3d& pose, const std::string& tool)
  {
    frame_q = joints.heldAt(stamp, config.max_joint_extrapolation_s);
    model.render(pinhole, pose, frame_q, tool, robot, &labels);
    nearestWithin(robot, config.filter.lateral_margin_px, nearest);
    cv::Mat exact;
    model.renderBackground(pinhole, pose, frame_q, tool, exact);
    nearestWithin(exact, config.filter.lateral_margin_px, background);
    filtered.create(real.size(), real.type());
    filterRobot<std::uint16_t>(real.ptr<std::uint16_t>(), real.step, nearest.ptr<float>(), nearest.step, real.cols, real.rows,
                               config.filter, filtered.ptr<std::uint16_t>(), filtered.step, background.ptr<float>(), background.step);
    obstacles = obstaclesFromFiltered<std::uint16_t>(filtered.ptr<std::uint16_t>(), filtered.step, real.cols, real.rows, config.obstacles);
    fast.setObstacles(obstacles);
    points = robotPointsFromImage(robot, labels);
    frame_poses = model.parts().poses(frame_q, tool);
    frame_stamp = stamp;
    camera_pose = pose;
    frame_tool = tool;
    result = fast.compute(points);
  }

  // The distance at the newest joint state, the frame's points moved there.
  DistanceResult atNewest()
  {
    const auto motion = cell_model::RobotParts::motionInCamera(frame_poses, model.parts().poses(joints.newest(), frame_tool), camera_pose);
    std::vector<RobotPoint> moved;
    moveRobotPoints(k, points, motion, moved);
    return fast.compute(moved);
  }

  DepthSafetyConfig config;
  PinholeIntrinsics k;
  depth_render::PinholeCamera pinhole;
  RobotDepthModel model;
  FastDepthDistance fast;
  JointHistory joints;
  cell_model::JointPositions frame_q;
  cv::Mat robot, labels, nearest, background, filtered;
  ObstacleImage obstacles;
  std::vector<RobotPoint> points;
  std::vector<Eigen::Isometry3d> frame_poses;
  Eigen::Isometry3d camera_pose;
  std::string frame_tool;
  double frame_stamp = 0.0;
  DistanceResult result;
};

void expectSameResult(const DistanceResult& a, const DistanceResult& b, const std::string& where)
{
  ASSERT_EQ(a.found, b.found) << where;
  if (!a.found)
    return;
  EXPECT_NEAR(a.distance_m, b.distance_m, 1e-6) << where;
  EXPECT_LT((a.robot_point - b.robot_point).norm(), 1e-6) << where;
  EXPECT_LT((a.obstacle_point - b.obstacle_point).norm(), 1e-6) << where;
  EXPECT_EQ(a.robot_link, b.robot_link) << where;
  EXPECT_EQ(a.robot_points, b.robot_points) << where;
  EXPECT_EQ(a.obstacle_pixels, b.obstacle_pixels) << where;
}

}  // namespace

TEST(CameraPipeline, GivesTheStagesResultsByteForByteAndRenderingAheadChangesNothing)
{
  const auto sensors = cell_sim::loadSensorsConfig(dt::cellPackage() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(dt::cellPackage() + "/config/scenarios/fig16_approach.yaml");
  scenario.duration_s = 5.5;  // the operator at the table, reaching towards the tool from 4 s
  scenario.sensors.cameras = { "kinect_inner_left" };
  cell_sim::CellSimulator sim(dt::cellModel(), sensors, scenario, dt::withoutSafetyManager());
  const cell_sim::CameraConfig& camera = sensors.cameras[0];
  ASSERT_EQ(camera.name, "kinect_inner_left");
  const Eigen::Isometry3d pose = sim.calibratedCameraPose(camera.name);
  CameraPose camera_pose;
  camera_pose.root_T_optical = camera_pose.fixed_T_optical = pose;

  DepthSafetyConfig config = shippedConfig();
  config.render_ahead = false;
  StageChain chain(config, camera);
  CameraPipeline on_arrival(dt::cellModel(), config, camera.intrinsics.width, camera.intrinsics.height);
  config.render_ahead = true;
  CameraPipeline ahead(dt::cellModel(), config, camera.intrinsics.width, camera.intrinsics.height);
  for (CameraPipeline* p : { &on_arrival, &ahead })
    p->render().setTool(scenario.robot.tool);

  std::size_t frames = 0, frames_found = 0, joint_outcomes = 0, joint_found = 0, moved = 0;
  while (!sim.finished())
  {
    const auto out = sim.step();
    for (const auto& js : out.joint_states)
    {
      chain.joints.add(sampleOf(js));
      const auto a = on_arrival.onJointState(sampleOf(js));
      const auto b = ahead.onJointState(sampleOf(js));
      ahead.render().renderAhead([&] { return camera_pose; });
      ASSERT_EQ(a.has_value(), b.has_value());
      if (frames == 0)
      {
        ASSERT_TRUE(a && !a->valid);
        EXPECT_EQ(a->reason, "no depth frame yet");
        continue;
      }
      if (js.stamp_s <= chain.frame_stamp)
      {
        EXPECT_FALSE(a.has_value()) << "a joint state at or before the frame: the frame's own result stands";
        continue;
      }
      ASSERT_TRUE(a.has_value());
      ASSERT_TRUE(a->valid) << a->reason;
      ASSERT_TRUE(b->valid) << b->reason;
      EXPECT_EQ(a->frame_stamp_s, chain.frame_stamp);
      const DistanceResult expected = chain.atNewest();
      const std::string where = "joint state " + std::to_string(js.stamp_s);
      expectSameResult(a->result, expected, where);
      expectSameResult(b->result, expected, where);
      ++joint_outcomes;
      joint_found += expected.found ? 1 : 0;
      moved += std::abs(expected.distance_m - chain.result.distance_m) > 1e-4 ? 1 : 0;
    }
    for (const auto& frame : out.depth_frames)
    {
      chain.frame(frame.image, frame.stamp_s, pose, scenario.robot.tool);
      const DepthView real = depthViewOf(frame.image);
      const auto a = on_arrival.onFrame(real, frame.stamp_s, dt::intrinsicsOf(camera), camera_pose);
      const auto b = ahead.onFrame(real, frame.stamp_s, dt::intrinsicsOf(camera), camera_pose);
      const std::string where = "frame " + std::to_string(frame.stamp_s);
      for (const auto* o : { &a, &b })
      {
        EXPECT_EQ(differing(o->rendered.robot, chain.robot), 0u) << where << " robot";
        EXPECT_EQ(differing(o->rendered.labels, chain.labels), 0u) << where << " labels";
        EXPECT_EQ(differing(o->rendered.nearest, chain.nearest), 0u) << where << " nearest";
        EXPECT_EQ(differing(o->rendered.background, chain.background), 0u) << where << " background";
        EXPECT_EQ(differing(o->filtered, chain.filtered), 0u) << where << " filtered";
        EXPECT_TRUE(o->rendered.inputs.q == chain.frame_q) << where;
        ASSERT_TRUE(o->distance.valid) << where << ": " << o->distance.reason;
        expectSameResult(o->distance.result, chain.result, where);
      }
      if (frames % 15 == 0)  // the slow reference implementation, on the same obstacles and points (ties
                             // between pairs at the same distance may pick other points)
      {
        const DistanceResult ref = referenceDistance(chain.k, config.distance, chain.obstacles, chain.points);
        ASSERT_EQ(a.distance.result.found, ref.found) << where;
        if (ref.found)
        {
          EXPECT_NEAR(a.distance.result.distance_m, ref.distance_m, 1e-6) << where << " (reference)";
        }
      }
      ++frames;
      frames_found += chain.result.found ? 1 : 0;
    }
  }
  // Not a vacuous comparison: the operator was seen, the robot moved between frames, and the
  // frames were rendered ahead (all but the first two: the frame period is known after two).
  EXPECT_GE(frames, 160u);
  EXPECT_GE(frames_found, frames / 3) << "frames with an obstacle in the region";
  EXPECT_GE(joint_outcomes, 4 * frames);
  EXPECT_GE(joint_found, joint_outcomes / 3);
  EXPECT_GE(moved, joint_outcomes / 3) << "joint states whose distance differs from their frame's";
  EXPECT_EQ(on_arrival.render().framesRenderedAhead(), 0u);
  EXPECT_GE(ahead.render().framesRenderedAhead(), frames - 3);
  EXPECT_EQ(ahead.render().framesRenderedAhead() + ahead.render().framesRenderedOnArrival(), frames);
  EXPECT_LE(ahead.render().backgroundRenders(), 2u) << "the static cell is rendered again only when it changes";
}

TEST(CameraPipeline, AFrameRenderedAheadIsNotUsedWhenTheFramesInputsDiffer)
{
  const auto sensors = cell_sim::loadSensorsConfig(dt::cellPackage() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(dt::cellPackage() + "/config/scenarios/fig16_approach.yaml");
  scenario.sensors.cameras = { "kinect_inner_left" };
  cell_sim::CellSimulator sim(dt::cellModel(), sensors, scenario, dt::withoutSafetyManager());
  cell_sim::JointStateSample first;
  while (first.names.empty())
  {
    const auto out = sim.step();
    if (!out.joint_states.empty())
      first = out.joint_states.front();
  }
  const cell_sim::CameraConfig& camera = sensors.cameras[0];
  DepthSafetyConfig config = shippedConfig();
  CameraPipeline p(dt::cellModel(), config, camera.intrinsics.width, camera.intrinsics.height);
  p.render().setTool("spindle");
  auto joints = [&](double stamp) { p.onJointState({ stamp, first.names, first.positions }); };
  CameraPose pose;
  pose.root_T_optical = pose.fixed_T_optical = sim.calibratedCameraPose(camera.name);
  const PinholeIntrinsics k = dt::intrinsicsOf(camera);
  cv::Mat real(k.height, k.width, CV_16UC1, cv::Scalar(3000));
  for (double t : { 1.0, 1.125 })  // stamps exact in binary: the predicted one is exact
  {
    joints(t);
    p.onFrame(depthViewOf(const_cast<const cv::Mat&>(real)), t, k, pose);
  }
  // The next frame is expected at 1.25: its joint state comes, and the images are made ahead.
  joints(1.25);
  EXPECT_TRUE(p.render().renderAhead([&] { return pose; }));
  EXPECT_FALSE(p.render().renderAhead([&] { return pose; })) << "made once";
  // The camera moved before the frame: what was made ahead is not what this frame shows.
  CameraPose moved = pose;
  moved.root_T_optical.translation().x() += 0.05;
  moved.fixed_T_optical = moved.root_T_optical;
  const auto f = p.onFrame(depthViewOf(const_cast<const cv::Mat&>(real)), 1.25, k, moved);
  EXPECT_FALSE(f.rendered.ahead);
  EXPECT_EQ(p.render().framesRenderedAhead(), 0u);
  // Rendered anew for its own pose: the same images as a pipeline that never rendered ahead.
  config.render_ahead = false;
  CameraPipeline q(dt::cellModel(), config, camera.intrinsics.width, camera.intrinsics.height);
  q.render().setTool("spindle");
  q.onJointState({ 1.25, first.names, first.positions });
  const auto g = q.onFrame(depthViewOf(const_cast<const cv::Mat&>(real)), 1.25, k, moved);
  EXPECT_EQ(differing(f.rendered.robot, g.rendered.robot), 0u);
  EXPECT_EQ(differing(f.rendered.background, g.rendered.background), 0u);
  EXPECT_GT(cv::countNonZero(g.rendered.robot > 0.0f), 1000) << "the robot is in view";
  // The same pose: the next frame takes the images made ahead.
  joints(1.375);
  EXPECT_TRUE(p.render().renderAhead([&] { return moved; }));
  EXPECT_TRUE(p.onFrame(depthViewOf(const_cast<const cv::Mat&>(real)), 1.375, k, moved).rendered.ahead);
}

TEST(DistanceStage, WithoutAUsableFrameEveryJointStateSaysWhy)
{
  const DepthSafetyConfig config = shippedConfig();
  const cell_model::CellModel& model = dt::cellModel();
  DistanceStage stage(cell_model::RobotParts(model, model.subtreeLinks(config.robot_root_link), config.tools, config.tool_mount_link), config);
  cell_model::JointPositions q{ { "track_joint", 0.0 }, { "joint_1", 0.0 }, { "joint_2", 1.5708 }, { "joint_3", 0.42 },
                                { "joint_4", -0.3 },    { "joint_5", 0.0 }, { "joint_6", 1.45 } };
  auto at = stage.onJointState(1.0, q);
  ASSERT_TRUE(at && !at->valid);
  EXPECT_EQ(at->reason, "no depth frame yet");

  RenderInputs info;
  info.stamp_s = 2.0;
  info.camera = { 8, 6, 5.0, 5.0, 4.0, 3.0 };
  info.q = q;
  info.tool = "spindle";
  cv::Mat filtered(6, 8, CV_32FC1, cv::Scalar(1.0f)), robot(6, 8, CV_32FC1, cv::Scalar(2.0f)), labels(6, 8, CV_16UC1, cv::Scalar(1));
  const cv::Mat& f = filtered;
  CameraDistanceOutcome o = stage.onFrame(depthViewOf(f), robot, labels, info);
  ASSERT_TRUE(o.valid) << o.reason;
  EXPECT_TRUE(o.result.found);
  EXPECT_FALSE(stage.onJointState(2.0, q).has_value()) << "the frame's own result is newer";
  // Newer joint states are answered until the frame is max_frame_age_s old.
  at = stage.onJointState(2.0 + 0.5 * config.max_frame_age_s, q);
  ASSERT_TRUE(at && at->valid);
  EXPECT_EQ(at->result.distance_m, o.result.distance_m);
  at = stage.onJointState(2.0 + 1.5 * config.max_frame_age_s, q);
  ASSERT_TRUE(at && !at->valid);
  EXPECT_NE(at->reason.find("s older than the joint state"), std::string::npos) << at->reason;

  // Labels that name no robot part: the frame is not used, and later joint states say why.
  labels.setTo(cv::Scalar(500));
  info.stamp_s = 3.0;
  o = stage.onFrame(depthViewOf(f), robot, labels, info);
  EXPECT_FALSE(o.valid);
  EXPECT_NE(o.reason.find("names no robot part"), std::string::npos) << o.reason;
  at = stage.onJointState(3.01, q);
  ASSERT_TRUE(at && !at->valid);
  EXPECT_EQ(at->reason.rfind("last frame not usable: robot label 500 names no robot part", 0), 0u) << at->reason;

  // A render info whose size is not the image's.
  labels.setTo(cv::Scalar(1));
  info.camera.width = 10;
  o = stage.onFrame(depthViewOf(f), robot, labels, info);
  EXPECT_FALSE(o.valid);
  EXPECT_NE(o.reason.find("rendered 10x6"), std::string::npos) << o.reason;
}
