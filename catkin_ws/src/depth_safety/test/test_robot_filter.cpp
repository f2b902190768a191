// Robot filtering (eq. 5) and the virtual robot depth, against the simulator's ground truth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cell_model/resource_path.h"
#include "cell_sim/cell_simulator.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"
#include "sim_depth_pipeline.h"

using namespace depth_safety;
namespace fs = std::filesystem;

namespace
{

using depth_safety::testing::simAxes;

const std::string& package() { return depth_safety::testing::cellPackage(); }
const cell_model::CellModel& cell() { return depth_safety::testing::cellModel(); }
const std::vector<std::string>& kTools = depth_safety::testing::toolLinks();

RobotDepthModel makeModel(const PaddingConfig& padding)
{
  return RobotDepthModel(cell(), cell().subtreeLinks("track_carriage"), kTools, "tool_mount", padding, 512, 424);
}

/// One whole loop of the scenario's program at its programmed speeds, plus the start-up ramp (s).
double programLoopS(const cell_sim::SensorsConfig& sensors, const cell_sim::Scenario& scenario)
{
  double loop_s = 0.5;
  cell_sim::CellSimulator probe(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  const auto& program = probe.controller().program();
  for (std::size_t i = 0; i < program.segmentCount(); ++i)
    loop_s += program.segmentLength(i) / (program.segmentSpeed(i) / 1000.0);
  return loop_s;
}

depth_render::PinholeCamera pinhole(const cell_sim::CameraConfig& c)
{
  return { c.intrinsics.width, c.intrinsics.height, c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx, c.intrinsics.cy, 0.2, 8.0 };
}

}  // namespace

TEST(RobotFilter, Equation5OnBothEncodings)
{
  const RobotFilterConfig config;  // margin 3 cm, max depth 4.5 m
  // pixels: no robot (valid), no robot (invalid), robot behind the real surface (obstacle in
  // front: kept), real at the robot (filtered), real behind the robot (filtered), invalid on the robot (filtered)
  const float virt[6] = { 0.0f, 0.0f, 2.0f, 2.0f, 2.0f, 2.0f };
  const std::uint16_t real16[6] = { 1500, 0, 1500, 2000, 3000, 0 };
  std::uint16_t out16[6];
  RobotFilterStats s = filterRobot<std::uint16_t>(real16, sizeof(real16), virt, sizeof(virt), 6, 1, config, out16, sizeof(out16));
  EXPECT_EQ(out16[0], 1500);
  EXPECT_EQ(out16[1], 0);
  EXPECT_EQ(out16[2], 1500);
  EXPECT_EQ(out16[3], 4500);
  EXPECT_EQ(out16[4], 4500);
  EXPECT_EQ(out16[5], 4500);
  EXPECT_EQ(s.robot_pixels, 4u);
  EXPECT_EQ(s.filtered_pixels, 3u);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float real32[6] = { 1.5f, nan, 1.5f, 1.99f, 3.0f, nan };
  const float virt_nan[6] = { nan, nan, 2.0f, 2.0f, 2.0f, 2.0f };
  float out32[6];
  s = filterRobot<float>(real32, sizeof(real32), virt_nan, sizeof(virt_nan), 6, 1, config, out32, sizeof(out32));
  EXPECT_FLOAT_EQ(out32[0], 1.5f);
  EXPECT_TRUE(std::isnan(out32[1]));
  EXPECT_FLOAT_EQ(out32[2], 1.5f);
  EXPECT_FLOAT_EQ(out32[3], 4.5f) << "within the margin in front of the robot: the robot itself";
  EXPECT_FLOAT_EQ(out32[4], 4.5f);
  EXPECT_FLOAT_EQ(out32[5], 4.5f);
}

TEST(RobotDepthModel, PaddingMovesEveryFaceOutwards)
{
  const cell_model::TriangleMesh box = cell_model::makeBox(Eigen::Vector3f(1, 1, 1));
  PaddingConfig padding;
  padding.offset_m = 0.1;
  const auto padded = padMesh(box, padding).bounds();
  EXPECT_GT(padded.max().x(), 0.5f + 0.05f);
  EXPECT_LT(padded.min().x(), -0.5f - 0.05f);
  PaddingConfig scaled;
  scaled.offset_m = 0.0;
  scaled.scale = 1.2;
  EXPECT_NEAR(padMesh(box, scaled).bounds().max().x(), 0.6f, 1e-6f);
  PaddingConfig bad;
  bad.scale = 0.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(RobotDepthModel, AgreesWithTheSimulatorsRobotWithin1mm)
{
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/default.yaml");
  scenario.duration_s = 1.0;
  scenario.people.clear();
  scenario.sensors.cameras = { "kinect_inner_left", "kinect_inner_right" };
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  PaddingConfig exact;
  exact.offset_m = 0.0;
  RobotDepthModel model = makeModel(exact);
  std::size_t both = 0, agree = 0;
  cv::Mat virt;
  while (!sim.finished())
  {
    const auto out = sim.step();
    for (const auto& frame : out.depth_frames)
    {
      const auto& config = frame.camera == "kinect_inner_left" ? sensors.cameras[0] : sensors.cameras[1];
      model.render(pinhole(config), frame.true_pose, simAxes(sim), scenario.robot.tool, virt);
      for (int v = 0; v < virt.rows; ++v)
        for (int u = 0; u < virt.cols; ++u)
        {
          if (frame.labels.at<std::uint16_t>(v, u) != cell_sim::kLabelRobot || !(virt.at<float>(v, u) > 0.0f))
            continue;
          ++both;
          agree += std::abs(virt.at<float>(v, u) - frame.ideal_m.at<float>(v, u)) < 1e-3f ? 1 : 0;
        }
    }
  }
  ASSERT_GT(both, 100000u);
  EXPECT_GT(static_cast<double>(agree) / both, 0.999) << agree << " of " << both;
}

TEST(RobotDepthModel, RendersOnlyWhereTheRobotCanShowAndGivesTheWholeImagesBytes)
{
  // Over the whole program, from every camera of the cell, with and without the tool, and from a
  // camera among the links (the robot crosses its near plane) and one looking away (nothing to
  // draw): the region render gives the whole render's depth and labels, byte for byte.
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/default.yaml");
  scenario.people.clear();
  scenario.sensors.cameras.clear();  // the joints only: nothing rendered by the simulator
  const double loop_s = programLoopS(sensors, scenario);
  scenario.duration_s = loop_s;
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  RobotDepthModel region = makeModel(PaddingConfig()), whole = makeModel(PaddingConfig());
  whole.setWholeImage(true);
  std::vector<std::pair<depth_render::PinholeCamera, Eigen::Isometry3d>> views;
  for (const auto& c : sensors.cameras)
    views.push_back({ pinhole(c), cell().linkPoses({}, true).at(c.name + "_depth_optical_frame") });
  const cell_model::LinkPoses at_zero = cell().linkPoses(simAxes(sim), true);
  const Eigen::Isometry3d among_links = at_zero.at("link_3");  // inside the arm: parts behind and before the near plane
  views.push_back({ pinhole(sensors.cameras[0]), among_links });
  views.push_back({ pinhole(sensors.cameras[0]), views[0].second * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()) });  // away
  const auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
           std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
  };
  std::size_t compared = 0, with_robot = 0, partial = 0, empty = 0;
  double next_s = 0.0;
  cv::Mat d_region, l_region, d_whole, l_whole;
  while (!sim.finished())
  {
    sim.step();
    if (sim.time() < next_s)
      continue;
    next_s += 0.5;
    for (std::size_t k = 0; k < views.size(); ++k)
      for (const std::string tool : { scenario.robot.tool, std::string() })
      {
        const auto& [camera, pose] = views[k];
        region.render(camera, pose, simAxes(sim), tool, d_region, &l_region);
        whole.render(camera, pose, simAxes(sim), tool, d_whole, &l_whole);
        ASSERT_TRUE(same(d_region, d_whole)) << "depth at t " << sim.time() << " s, view " << k << ", tool '" << tool << "'";
        ASSERT_TRUE(same(l_region, l_whole)) << "labels at t " << sim.time() << " s, view " << k;
        region.render(camera, pose, simAxes(sim), tool, d_region);  // the depth alone
        ASSERT_TRUE(same(d_region, d_whole)) << "depth only at t " << sim.time() << " s, view " << k;
        ++compared;
        const int robot_pixels = cv::countNonZero(l_whole);
        with_robot += robot_pixels > 0 ? 1 : 0;
        partial += robot_pixels > 0 && robot_pixels < camera.width * camera.height / 2 ? 1 : 0;
        empty += robot_pixels == 0 ? 1 : 0;
      }
  }
  std::printf("%zu renders compared: %zu with the robot in view (%zu on under half the image), %zu without\n", compared,
              with_robot, partial, empty);
  EXPECT_GT(partial, 100u) << "renders of a robot on part of the image (where the region matters)";
  EXPECT_GT(empty, 0u) << "the view away draws nothing";
}

TEST(RobotFilter, RemovesTheRobotAndKeepsThePerson)
{
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/fig16_approach.yaml");
  scenario.duration_s = 8.0;
  scenario.sensors.cameras = { "kinect_inner_left", "kinect_inner_right" };
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  RobotDepthModel model = makeModel(PaddingConfig());
  const RobotFilterConfig config;
  std::size_t robot = 0, robot_left = 0, person = 0, person_left = 0;
  cv::Mat virt, filtered;
  while (!sim.finished())
  {
    const auto out = sim.step();
    for (const auto& frame : out.depth_frames)
    {
      const auto& c = frame.camera == "kinect_inner_left" ? sensors.cameras[0] : sensors.cameras[1];
      // The pipeline knows only the calibrated pose (TF), not the true one.
      model.render(pinhole(c), sim.calibratedCameraPose(frame.camera), simAxes(sim), scenario.robot.tool, virt);
      filtered.create(frame.image.size(), frame.image.type());
      filterRobot<std::uint16_t>(frame.image.ptr<std::uint16_t>(), frame.image.step, virt.ptr<float>(), virt.step,
                                 frame.image.cols, frame.image.rows, config, filtered.ptr<std::uint16_t>(), filtered.step);
      for (int v = 0; v < frame.image.rows; ++v)
        for (int u = 0; u < frame.image.cols; ++u)
        {
          const std::uint16_t label = frame.labels.at<std::uint16_t>(v, u);
          const std::uint16_t real = frame.image.at<std::uint16_t>(v, u);
          const std::uint16_t kept = filtered.at<std::uint16_t>(v, u);
          if (label == cell_sim::kLabelRobot && real != 0)
          {
            ++robot;
            robot_left += kept != 4500 ? 1 : 0;
          }
          if (label >= cell_sim::kLabelFirstPerson && real != 0)
          {
            ++person;
            person_left += kept == real ? 1 : 0;
          }
        }
    }
  }
  ASSERT_GT(robot, 100000u);
  ASSERT_GT(person, 10000u);
  std::printf("robot pixels surviving: %.4f %% of %zu; person pixels surviving: %.2f %% of %zu\n", 100.0 * robot_left / robot,
              robot, 100.0 * person_left / person, person);
  EXPECT_LE(static_cast<double>(robot_left) / robot, 0.005) << robot_left << " of " << robot << " robot pixels survive";
  EXPECT_GE(static_cast<double>(person_left) / person, 0.98) << person_left << " of " << person << " person pixels survive";
}

TEST(RobotFilter, RemovesTheRobotOverItsWholeProgramInAnEmptyCell)
{
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/default.yaml");
  scenario.people.clear();
  scenario.sensors.cameras = { "kinect_inner_left", "kinect_inner_right" };
  const double loop_s = programLoopS(sensors, scenario);
  scenario.duration_s = loop_s;
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  RobotDepthModel model = makeModel(PaddingConfig());
  std::map<std::string, std::pair<std::size_t, std::size_t>> per_camera;  // robot pixels, left
  cv::Mat virt, filtered;
  std::size_t segments_seen = 0, last_segment = 99;
  while (!sim.finished())
  {
    const auto out = sim.step();
    if (sim.controller().state().path.segment != last_segment)
    {
      last_segment = sim.controller().state().path.segment;
      ++segments_seen;
    }
    for (const auto& frame : out.depth_frames)
    {
      const auto& c = frame.camera == "kinect_inner_left" ? sensors.cameras[0] : sensors.cameras[1];
      model.render(pinhole(c), sim.calibratedCameraPose(frame.camera), simAxes(sim), scenario.robot.tool, virt);
      filtered.create(frame.image.size(), frame.image.type());
      filterRobot<std::uint16_t>(frame.image.ptr<std::uint16_t>(), frame.image.step, virt.ptr<float>(), virt.step,
                                 frame.image.cols, frame.image.rows, RobotFilterConfig(), filtered.ptr<std::uint16_t>(), filtered.step);
      auto& counts = per_camera[frame.camera];
      for (int v = 0; v < frame.image.rows; ++v)
        for (int u = 0; u < frame.image.cols; ++u)
          if (frame.labels.at<std::uint16_t>(v, u) == cell_sim::kLabelRobot && frame.image.at<std::uint16_t>(v, u) != 0)
          {
            ++counts.first;
            counts.second += filtered.at<std::uint16_t>(v, u) != 4500 ? 1 : 0;
          }
    }
  }
  EXPECT_GE(segments_seen, sim.controller().program().segmentCount()) << "the whole program ran";
  ASSERT_EQ(per_camera.size(), 2u);
  for (const auto& [camera, counts] : per_camera)
  {
    ASSERT_GT(counts.first, 100000u) << camera;
    std::printf("%s over the whole program (%.1f s): %.4f %% of %zu robot pixels survive\n", camera.c_str(), loop_s,
                100.0 * counts.second / counts.first, counts.first);
    EXPECT_LE(static_cast<double>(counts.second) / counts.first, 0.005) << camera;
  }
}

TEST(RobotDepthModel, LoadsAnOutsideDescriptionWithDaeVisualsAndStlCollisions)
{
  const fs::path dir = fs::temp_directory_path() / ("outside_robot_" + std::to_string(::getpid()));
  fs::create_directories(dir / "outside_robot" / "meshes");
  std::ofstream(dir / "outside_robot" / "package.xml") << "<package><name>outside_robot</name></package>";
  std::ofstream(dir / "outside_robot" / "meshes" / "arm.dae") << R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.2 0 0 0 0 0.2</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>)";
  // A 0.4 m cube as binary-free ASCII STL.
  {
    std::ofstream stl(dir / "outside_robot" / "meshes" / "arm.stl");
    const cell_model::TriangleMesh cube = cell_model::makeBox(Eigen::Vector3f(0.4f, 0.4f, 0.4f));
    stl << "solid c\n";
    for (const auto& t : cube.triangles)
    {
      stl << "facet normal 0 0 0\nouter loop\n";
      for (auto i : t)
        stl << "vertex " << cube.vertices[i].x() << " " << cube.vertices[i].y() << " " << cube.vertices[i].z() << "\n";
      stl << "endloop\nendfacet\n";
    }
    stl << "endsolid c\n";
  }
  const std::string urdf = R"(<robot name="outside">
  <link name="world"/>
  <link name="arm">
    <visual><geometry><mesh filename="package://outside_robot/meshes/arm.dae"/></geometry></visual>
    <collision><origin xyz="0 0 0.5"/><geometry><mesh filename="package://outside_robot/meshes/arm.stl" scale="1 1 1"/></geometry></collision>
  </link>
  <joint name="swing" type="revolute"><parent link="world"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>)";
  const char* old = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved = old ? old : "";
  setenv("ROS_PACKAGE_PATH", (dir.string() + ":" + saved).c_str(), 1);
  const auto model = cell_model::CellModel::fromString(urdf);
  EXPECT_EQ(model.loadShapes(cell_model::GeometrySet::Visual).size(), 1u) << "the DAE visual loads";
  RobotDepthModel robot(model, { "arm" }, {}, "", PaddingConfig{ 0.0, 1.0 }, 640, 480);
  // A camera 2 m in front of the cube, looking along +x of the world.
  Eigen::Isometry3d cam = Eigen::Isometry3d::Identity();
  cam.translation() = Eigen::Vector3d(-2.0, 0.0, 0.5);
  cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z = world x, x = -world y, y = -world z
  cv::Mat depth;
  robot.render({ 640, 480, 500, 500, 319.5, 239.5, 0.2, 8.0 }, cam, { { "swing", 0.0 } }, "", depth);
  EXPECT_NEAR(depth.at<float>(240, 320), 1.8f, 1e-3f) << "the near face of the cube, 2 m - 0.2 m";
  EXPECT_EQ(depth.at<float>(10, 10), 0.0f);
  EXPECT_THROW(robot.render({ 640, 480, 500, 500, 319.5, 239.5, 0.2, 8.0 }, cam, { { "swing", NAN } }, "", depth),
               cell_model::ModelError);
  EXPECT_THROW(robot.render({ 640, 480, 500, 500, 319.5, 239.5, 0.2, 8.0 }, cam, {}, "", depth), cell_model::ModelError);
  setenv("ROS_PACKAGE_PATH", saved.c_str(), 1);
  fs::remove_all(dir);
}

TEST(RobotDepthModel, TheBackgroundNeedsItsDoorJointsNeverReadsThemAsClosed)
{
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  RobotDepthModel model = makeModel(PaddingConfig());
  ASSERT_FALSE(model.backgroundJoints().empty());
  cell_model::JointPositions q;
  for (const auto& j : model.requiredJoints())
    q[j] = 0.0;  // the robot's joints, as a robot driver alone publishes them
  cv::Mat depth;
  try
  {
    model.renderBackground(pinhole(sensors.cameras[0]), Eigen::Isometry3d::Identity(), q, "", depth);
    FAIL() << "the static cell was drawn without its door joints";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("no position of " + model.backgroundJoints().front()), std::string::npos) << e.what();
  }
  for (const auto& j : model.backgroundJoints())
    q[j] = 0.0;
  EXPECT_NO_THROW(model.renderBackground(pinhole(sensors.cameras[0]), Eigen::Isometry3d::Identity(), q, "", depth));
}

TEST(RobotDepthModel, ADescriptionWhoseRootIsNotTheCellRendersTheSameWithTheCameraInItsRoot)
{
  // The shipped cell under a new root `site` that places it 1.2 m, -0.5 m and 30 degrees away, as
  // a stock support package's root placed by a TF would be. The nodelets look the camera up in
  // the description's root frame: the images must be those of the cell-rooted description.
  std::ifstream in(package() + "/urdf/cell.urdf");
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::size_t at = urdf.find('>', urdf.find("<robot")) + 1;
  urdf.insert(at, R"(<link name="site"/><joint name="site_to_cell" type="fixed"><parent link="site"/><child link="cell"/>)"
                  R"(<origin xyz="1.2 -0.5 0" rpy="0 0 0.5236"/></joint>)");
  const cell_model::CellModel moved = cell_model::CellModel::fromString(urdf);
  ASSERT_EQ(moved.rootLink(), "site");
  const Eigen::Isometry3d site_T_cell = Eigen::Translation3d(1.2, -0.5, 0.0) * Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ());
  RobotDepthModel a = makeModel(PaddingConfig());
  RobotDepthModel b(moved, moved.subtreeLinks("track_carriage"), kTools, "tool_mount", PaddingConfig(), 512, 424);
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/default.yaml");
  scenario.duration_s = 0.2;
  scenario.people.clear();
  scenario.sensors.cameras = { "kinect_inner_left" };
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  cell_model::JointPositions q = simAxes(sim);
  for (const auto& j : a.backgroundJoints())
    q[j] = 0.0;
  const Eigen::Isometry3d cell_T_optical = sim.calibratedCameraPose("kinect_inner_left");
  cv::Mat robot_a, robot_b, background_a, background_b;
  a.render(pinhole(sensors.cameras[0]), cell_T_optical, q, scenario.robot.tool, robot_a);
  b.render(pinhole(sensors.cameras[0]), site_T_cell * cell_T_optical, q, scenario.robot.tool, robot_b);
  a.renderBackground(pinhole(sensors.cameras[0]), cell_T_optical, q, scenario.robot.tool, background_a);
  b.renderBackground(pinhole(sensors.cameras[0]), site_T_cell * cell_T_optical, q, scenario.robot.tool, background_b);
  ASSERT_GT(cv::countNonZero(robot_a > 0.0f), 1000) << "the robot is in view";
  cv::Mat diff;
  cv::absdiff(robot_a, robot_b, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LT(max_diff, 1e-3) << "robot depth, m";
  cv::absdiff(background_a, background_b, diff);
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LT(max_diff, 1e-3) << "background depth, m";
  // Rendered with the camera in the cell frame instead, the moved description is elsewhere.
  b.render(pinhole(sensors.cameras[0]), cell_T_optical, q, scenario.robot.tool, robot_b);
  cv::absdiff(robot_a, robot_b, diff);
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_GT(max_diff, 0.1);
}
