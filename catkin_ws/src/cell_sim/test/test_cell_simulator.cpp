// The simulator core against the description and against itself: scans of known walls, sensor
// view of the robot equal to the URDF's kinematics, true distances, rates, faults, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <limits>
#include <memory>

#include "cell_model/resource_path.h"
#include "cell_sim/cell_simulator.h"

using namespace cell_sim;

namespace
{

const std::string& package()
{
  static const std::string dir = cell_model::findPackagePath("cell_description");
  return dir;
}

const cell_model::CellModel& cell()
{
  static const cell_model::CellModel model = cell_model::CellModel::fromFile(package() + "/urdf/cell.urdf");
  return model;
}

const SensorsConfig& sensors()
{
  static const SensorsConfig config = loadSensorsConfig(package() + "/config/sensors.yaml");
  return config;
}

Scenario scenario(const std::string& extra, double duration = 1.0)
{
  return parseScenario("name: test\nduration_s: " + std::to_string(duration) + R"(
robot:
  tool: spindle
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 100}
)" + extra,
                       "test");
}

std::vector<StepOutputs> runAll(CellSimulator& sim) { return sim.stepsUntilEnd(); }

}  // namespace

TEST(CellWorld, ScanOfAKnownWall)
{
  CellWorld world(cell(), cell().subtreeLinks("track_carriage"));
  const cell_model::LinkPoses poses = cell().linkPoses({}, true);
  world.setLinkPoses(poses);
  // scanner_1 sits in the front left corner at (-2.4, 1.7, 0.5); the beam along +x of the cell
  // runs 0.1 m in front of the front wall and ends on the inner face of the right wall, x = 2.5.
  const Eigen::Isometry3d scanner = poses.at("scanner_1_link");
  const double yaw = std::atan2(scanner.linear()(1, 0), scanner.linear()(0, 0));
  const auto ranges = world.castScan(scanner, -yaw, 0.0, 1, 8.0, "scanner_1_link");
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_NEAR(ranges[0], 2.5 - scanner.translation().x(), 1e-3);
  // A full scan: 751 beams, every one hits the closed cabin within the range.
  const ScannerConfig& config = sensors().scanners.at(0);
  const auto scan = world.castScan(scanner, config.angle_min, config.angle_increment, config.beams(), 8.0, "scanner_1_link");
  EXPECT_EQ(scan.size(), 751u);
  for (std::size_t i = 0; i < scan.size(); ++i)
    EXPECT_TRUE(std::isfinite(scan[i]) && scan[i] > 0.05f && scan[i] < 6.5f) << scan[i] << " at beam " << i;
}

TEST(CellWorld, TrueDistanceAgreesWithABruteForceOverMeshVertices)
{
  CellWorld world(cell(), cell().subtreeLinks("track_carriage"));
  const cell_model::JointPositions q{ { "track_joint", 0.0 }, { "joint_1", 1.5708 }, { "joint_2", 0.42 }, { "joint_3", -0.3 },
                                      { "joint_4", 0.0 },    { "joint_5", 1.45 },   { "joint_6", 0.0 } };
  const cell_model::LinkPoses poses = cell().linkPoses(q, true);
  world.setLinkPoses(poses);
  human_model::Person person(human_model::Anthropometry::fromStature(1.75));
  const std::size_t index = world.addPerson("p", person.shapes());
  for (const double x : { -1.4, -1.0, -0.8 })
  {
    human_model::BodyState state;
    state.position_xy = Eigen::Vector2d(x, 0.45);
    state.reach_right = Eigen::Vector3d(-0.3, 0.5, 1.1);
    const auto parts = person.place(state);
    world.setPersonParts(index, parts);
    const PersonRobotDistance d = world.personRobotDistance(index);
    // Brute force over vertex pairs: an upper bound of the true distance, close to it for dense meshes.
    double brute = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> robot_points;
    for (const auto& shape : cell().loadShapes(cell_model::GeometrySet::Collision, cell().subtreeLinks("track_carriage")))
      for (const auto& v : shape.mesh.vertices)
        robot_points.push_back(poses.at(shape.link) * shape.origin * v.cast<double>());
    for (const auto& part : parts)
      for (const auto& v : person.shapes()[part.shape].mesh.vertices)
      {
        const Eigen::Vector3d p = part.world_T_part * v.cast<double>();
        for (const auto& r : robot_points)
          brute = std::min(brute, (p - r).norm());
      }
    EXPECT_LE(d.distance_m, brute + 1e-6) << "x = " << x;
    EXPECT_GT(d.distance_m, brute - 0.03) << "x = " << x;
    EXPECT_NEAR((d.robot_point - d.person_point).norm(), d.distance_m, 1e-4);
    EXPECT_FALSE(d.robot_link.empty());
  }
}

TEST(CellSimulator, DepthImagesAgreeWithRaysCastInTheBulletWorld)
{
  // Two independent geometry engines: OSMesa renders the depth image, Bullet casts rays through
  // the pixel centres. They must agree on the noise-free depth, and the noisy image must lie
  // within the noise model around it.
  // No speed command comes, so the robot stands (in its protective stop) where the frame saw it.
  CellSimulator sim(cell(), sensors(), scenario("sensors: {cameras: [kinect_inner_right]}\n", 0.1));
  DepthFrame frame;
  for (const auto& out : sim.stepsUntilEnd())
    if (!out.depth_frames.empty() && frame.image.empty())
      frame = out.depth_frames[0];
  ASSERT_FALSE(frame.image.empty());
  ASSERT_EQ(frame.image.type(), CV_16UC1);
  CellWorld world(cell(), cell().subtreeLinks("track_carriage"));
  cell_model::JointPositions q;
  for (std::size_t i = 0; i < robotAxisNames().size(); ++i)
    q[robotAxisNames()[i]] = sim.controller().state().path.axes[i];
  cell_model::LinkPoses poses = cell().linkPoses(q, true);
  poses["spindle"] = poses.at("tool_mount");
  world.setLinkPoses(poses);
  const auto& in = sensors().cameras.at(1).intrinsics;
  int compared = 0, within_noise = 0;
  for (int v = 5; v < in.height; v += 23)
    for (int u = 5; u < in.width; u += 23)
    {
      const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      const Eigen::Vector3d from = frame.true_pose.translation();
      const Eigen::Vector3d to = frame.true_pose * (ray * 8.0);
      const double hit = world.castRay(from, to);
      const float ideal = frame.ideal_m.at<float>(v, u);
      if (hit < 0.0 || ideal <= 0.0f)
        continue;
      const double z = hit / ray.norm();
      // Pixels on a silhouette may see the other side of the edge: compare where the depth is smooth.
      const float l = frame.ideal_m.at<float>(v, u - 1), r = frame.ideal_m.at<float>(v, u + 1);
      if (std::abs(l - ideal) > 0.02f || std::abs(r - ideal) > 0.02f)
        continue;
      EXPECT_NEAR(ideal, z, 1e-3) << "pixel " << u << "," << v;
      const std::uint16_t mm = frame.image.at<std::uint16_t>(v, u);
      if (mm > 0 && std::abs(mm * 1e-3 - z) < 5.0 * kinectAxialSigma(z, 1.2) + 1e-3)
        ++within_noise;
      compared += mm > 0 ? 1 : 0;
    }
  EXPECT_GT(compared, 250);
  EXPECT_GT(within_noise, 0.99 * compared);
}

TEST(CellSimulator, RatesOfEverySensor)
{
  CellSimulator sim(cell(), sensors(), scenario("", 2.0));
  std::map<std::string, int> frames;
  int joint_states = 0, scans = 0, io = 0;
  for (const auto& out : runAll(sim))
  {
    joint_states += static_cast<int>(out.joint_states.size());
    scans += static_cast<int>(out.scans.size());
    io += out.cell_io ? 1 : 0;
    for (const auto& f : out.depth_frames)
      ++frames[f.camera];
  }
  EXPECT_NEAR(joint_states, 400, 2);
  EXPECT_NEAR(scans, 2 * 66, 3);
  EXPECT_NEAR(io, 40, 2);
  ASSERT_EQ(frames.size(), 4u);
  for (const auto& [camera, n] : frames)
    EXPECT_NEAR(n, 60, 1) << camera;
}

TEST(CellSimulator, CamerasSeeTheRobotWhereTheUrdfKinematicsPutIt)
{
  // A moving robot, so that a frame paired with the wrong joint state would show.
  CellSimulatorOptions moving;
  moving.robot_without_safety = true;
  CellSimulator sim(cell(), sensors(), scenario("sensors: {cameras: [kinect_inner_left]}\n", 0.5), moving);
  depth_render::DepthRenderer renderer;
  std::vector<std::pair<std::string, std::pair<depth_render::MeshId, Eigen::Isometry3d>>> robot;
  for (const auto& shape : cell().loadShapes(cell_model::GeometrySet::Collision))
    robot.push_back({ shape.link, { renderer.addMesh(shape.mesh), shape.origin } });
  JointStateSample last;
  int compared = 0;
  for (const auto& out : runAll(sim))
  {
    for (const auto& js : out.joint_states)
      last = js;
    for (const auto& frame : out.depth_frames)
    {
      // Independent placement: the URDF's kinematics at the published joint positions.
      cell_model::JointPositions q;
      for (std::size_t i = 0; i < last.names.size(); ++i)
        q[last.names[i]] = last.positions[i];
      cell_model::LinkPoses poses = cell().linkPoses(q);
      poses["spindle"] = poses.at("tool_mount");
      std::vector<depth_render::Instance> instances;
      const auto robot_links = cell().subtreeLinks("track_carriage");
      for (const auto& [link, mesh] : robot)
        if (std::find(robot_links.begin(), robot_links.end(), link) != robot_links.end() || link == "spindle")
          instances.push_back({ mesh.first, poses.at(link) * mesh.second, 1 });
      ASSERT_NEAR(last.stamp_s, frame.stamp_s, 0.0051);
      const auto& c = sensors().cameras.at(0);
      depth_render::PinholeCamera cam{ c.intrinsics.width, c.intrinsics.height, c.intrinsics.fx, c.intrinsics.fy,
                                       c.intrinsics.cx,    c.intrinsics.cy,     0.2,             8.0 };
      depth_render::RenderOutput mine;
      renderer.render(cam, sim.calibratedCameraPose("kinect_inner_left"), instances, mine);
      int both = 0, either = 0;
      for (int v = 0; v < mine.labels.rows; ++v)
        for (int u = 0; u < mine.labels.cols; ++u)
        {
          const bool a = mine.labels.at<std::uint16_t>(v, u) != 0;
          const bool b = frame.labels.at<std::uint16_t>(v, u) == kLabelRobot;
          both += a && b;
          either += a || b;
        }
      ASSERT_GT(either, 1000) << "the robot is in view";
      // The joint state may be up to 5 ms older than the frame, and the robot is occluded in
      // places in the simulator's image (by the table), not in this robot-only one.
      EXPECT_GT(static_cast<double>(both) / either, 0.9);
      ++compared;
    }
  }
  EXPECT_GE(compared, 10);
}

TEST(CellSimulator, SameScenarioTwiceGivesIdenticalGroundTruthAndImages)
{
  const std::string people = R"(
people:
  - name: op
    start: {xy: [-2.2, 0.6]}
    actions: [{at: 0.1, walk: {to: [[-1.0, 0.45]], speed_mps: 1.2}}]
)";
  CellSimulator a(cell(), sensors(), scenario(people, 1.0));
  CellSimulator b(cell(), sensors(), scenario(people, 1.0));
  const auto ra = runAll(a), rb = runAll(b);
  ASSERT_EQ(ra.size(), rb.size());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < ra.size(); ++i)
  {
    ASSERT_EQ(ra[i].time_s, rb[i].time_s);
    ASSERT_EQ(ra[i].distance_truth.has_value(), rb[i].distance_truth.has_value());
    if (ra[i].distance_truth)
    {
      EXPECT_EQ(ra[i].distance_truth->min_distance_m, rb[i].distance_truth->min_distance_m);
      ++compared;
    }
    ASSERT_EQ(ra[i].depth_frames.size(), rb[i].depth_frames.size());
    for (std::size_t f = 0; f < ra[i].depth_frames.size(); ++f)
      EXPECT_EQ(cv::norm(ra[i].depth_frames[f].image, rb[i].depth_frames[f].image, cv::NORM_INF), 0.0);
    for (std::size_t s = 0; s < ra[i].scans.size(); ++s)
      EXPECT_EQ(ra[i].scans[s].ranges, rb[i].scans[s].ranges);
  }
  EXPECT_GT(compared, 90u) << "the distance truth comes at 100 Hz";
}

TEST(CellSimulator, TheStaticCellRenderedOnceGivesTheSameFramesAsAWholeRenderOfEach)
{
  // The robot moving, a person walking into the view, a sliding door opening (the static cell
  // changes while it moves) and a camera drifting (its pose changes): the frames of the cached
  // static cell with the moving parts rendered against it equal whole renders, pixel for pixel
  // (ideal depth, labels, and the noisy image draw for draw), but where two surfaces lie at
  // exactly the same depth.
  const std::string extra = R"(
people:
  - name: op
    start: {xy: [-2.2, 0.6]}
    actions: [{at: 0.1, walk: {to: [[-1.0, 0.45]], speed_mps: 1.2}}]
door_actions:
  - {at: 0.2, door: sliding_door_left, open: true}
faults:
  - {at: 0.9, type: camera_drift, camera: kinect_inner_left, xyz: [0.02, 0.0, 0.0], rpy: [0.0, 0.0, 0.01]}
)";
  CellSimulatorOptions whole_options;
  whole_options.static_background = false;
  CellSimulator cached(cell(), sensors(), scenario(extra, 1.2)), whole(cell(), sensors(), scenario(extra, 1.2), whole_options);
  std::size_t frames = 0, differing = 0, ties = 0, person_pixels = 0, robot_pixels = 0;
  while (!cached.finished())
  {
    const StepOutputs a = cached.step(), b = whole.step();
    ASSERT_EQ(a.time_s, b.time_s);
    ASSERT_EQ(a.depth_frames.size(), b.depth_frames.size());
    for (std::size_t f = 0; f < a.depth_frames.size(); ++f)
    {
      const DepthFrame &fa = a.depth_frames[f], &fb = b.depth_frames[f];
      ++frames;
      const cv::Mat label_differs = fa.labels != fb.labels;
      differing += static_cast<std::size_t>(cv::countNonZero(label_differs | (fa.ideal_m != fb.ideal_m)));
      ties += static_cast<std::size_t>(cv::countNonZero(label_differs & (fa.ideal_m == fb.ideal_m)));
      person_pixels += static_cast<std::size_t>(cv::countNonZero(fb.labels == kLabelFirstPerson));
      robot_pixels += static_cast<std::size_t>(cv::countNonZero(fb.labels == kLabelRobot));
      if (cv::countNonZero(label_differs) == 0)
        EXPECT_EQ(cv::countNonZero(fa.image != fb.image), 0) << fa.camera << " at " << fa.stamp_s;
    }
  }
  EXPECT_EQ(frames, 4u * 36u);
  EXPECT_EQ(differing, ties) << "only surfaces at equal depth may differ";
  EXPECT_LT(ties, frames * 10) << "a handful of pixels per frame at most";
  EXPECT_GT(person_pixels, 10000u);
  EXPECT_GT(robot_pixels, 100000u);
  EXPECT_GE(cached.profile().static_renders, 4u + 2u);  // each camera once, the door, the drift

  // With the doors still and no drift, each camera renders its static cell once.
  CellSimulator still(cell(), sensors(), scenario("", 0.5));
  std::size_t still_frames = 0;
  while (!still.finished())
    still_frames += still.step().depth_frames.size();
  EXPECT_EQ(still_frames, 4u * 15u);
  EXPECT_EQ(still.profile().static_renders, 4u);
}

TEST(CellSimulator, FaultsDoWhatTheySay)
{
  const std::string faults = R"(
sensors: {cameras: [kinect_inner_left, kinect_inner_right]}
faults:
  - {at: 0.2, duration_s: 0.4, type: camera_silent, camera: kinect_inner_left}
  - {at: 0.2, duration_s: 0.4, type: camera_freeze, camera: kinect_inner_right}
  - {at: 0.7, duration_s: 0.5, type: camera_freeze, camera: kinect_inner_left, rate_hz: 4}
  - {at: 0.7, duration_s: 0.5, type: camera_blinded, camera: kinect_inner_right, fraction: 0.5}
  - {at: 0.2, duration_s: 0.3, type: joint_states_stop}
  - {at: 0.6, duration_s: 0.3, type: joint_states_delay, delay_s: 0.1}
  - {at: 0.2, duration_s: 0.5, type: scanner_silent, scanner: scanner_2}
)";
  CellSimulator sim(cell(), sensors(), scenario(faults, 1.3));
  int left_silent = 0, left_slow = 0, scans2_silent = 0, js_stopped = 0, js_late = 0, status_late = 0, statuses = 0;
  std::vector<cv::Mat> frozen;
  double blinded_invalid = 0;
  int blinded_frames = 0;
  for (const auto& out : sim.stepsUntilEnd())
  {
    const double t = out.time_s;
    for (const auto& f : out.depth_frames)
    {
      if (f.camera == "kinect_inner_left" && t >= 0.2 && t < 0.6)
        ++left_silent;
      if (f.camera == "kinect_inner_left" && t >= 0.75 && t < 1.2)
        ++left_slow;
      if (f.camera == "kinect_inner_right" && t >= 0.25 && t < 0.6)
        frozen.push_back(f.image);
      if (f.camera == "kinect_inner_right" && t >= 0.7 && t < 1.2)
      {
        blinded_invalid += 1.0 - static_cast<double>(cv::countNonZero(f.image)) / f.image.total();
        ++blinded_frames;
      }
    }
    for (const auto& s : out.scans)
      if (s.scanner == "scanner_2" && t >= 0.2 && t < 0.7)
        ++scans2_silent;
    if (out.robot_status)
    {
      ++statuses;
      if (out.robot_status->stamp_s != t)
        ++status_late;
    }
    for (const auto& js : out.joint_states)
    {
      if (js.stamp_s >= 0.2 && js.stamp_s < 0.5)
        ++js_stopped;
      if (t - js.stamp_s > 0.09)
        ++js_late;
    }
  }
  EXPECT_EQ(left_silent, 0);
  EXPECT_NEAR(left_slow, 2, 1) << "4 Hz over 0.45 s";
  ASSERT_GE(frozen.size(), 8u);
  for (const auto& f : frozen)
    EXPECT_EQ(cv::norm(f, frozen.front(), cv::NORM_INF), 0.0) << "a frozen camera repeats its image";
  ASSERT_GT(blinded_frames, 10);
  EXPECT_GT(blinded_invalid / blinded_frames, 0.45);
  EXPECT_EQ(scans2_silent, 0);
  EXPECT_EQ(js_stopped, 0);
  EXPECT_NEAR(js_late, 60, 3) << "0.3 s of 200 Hz joint states, 0.1 s late";
  EXPECT_NEAR(statuses, 260, 2) << "the controller's status at 200 Hz throughout, joint-state faults or not";
  EXPECT_EQ(status_late, 0);
}

TEST(CellSimulator, DriftedCameraSeesTheCellFromElsewhere)
{
  CellSimulator calibrated(cell(), sensors(), scenario("sensors: {cameras: [kinect_inner_left]}\n", 0.1));
  CellSimulator drifted(cell(), sensors(),
                        scenario("sensors: {cameras: [kinect_inner_left]}\nfaults: [{at: 0, type: camera_drift, camera: "
                                 "kinect_inner_left, xyz: [0.05, 0, 0]}]\n",
                                 0.1));
  cv::Mat a, b;
  for (const auto& out : calibrated.stepsUntilEnd())
    if (!out.depth_frames.empty() && a.empty())
      a = out.depth_frames[0].ideal_m;
  for (const auto& out : drifted.stepsUntilEnd())
    if (!out.depth_frames.empty() && b.empty())
      b = out.depth_frames[0].ideal_m;
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1) / a.total(), 0.005) << "5 cm sideways changes the view";
}

TEST(CellSimulator, PeopleInsideTheCabinAndTheirLegsInTheScans)
{
  const std::string people = R"(
people:
  - name: op
    start: {xy: [-3.5, 0.6]}
    actions: [{at: 0.0, walk: {to: [[-1.5, 0.6]], speed_mps: 1.4}}]
)";
  CellSimulator sim(cell(), sensors(), scenario(people + "sensors: {cameras: [kinect_outer_left]}\n", 2.0));
  bool outside_seen = false, inside_seen = false;
  int two_legs = 0, scans_with_person = 0;
  for (const auto& out : sim.stepsUntilEnd())
  {
    if (out.people_truth)
    {
      const auto& p = out.people_truth->people.at(0);
      const double x = p.instant.body.position_xy.x();
      if (x < -2.6)
      {
        EXPECT_FALSE(p.inside_cabin);
        outside_seen = true;
      }
      if (x > -2.4)
      {
        EXPECT_TRUE(p.inside_cabin);
        inside_seen = true;
      }
      EXPECT_NEAR((p.skeleton[static_cast<std::size_t>(human_model::Joint::Head)] -
                   p.skeleton[static_cast<std::size_t>(human_model::Joint::Pelvis)]).norm(),
                  0.75, 0.2);
    }
    // scanner_1 (front left corner): count separate short-range blobs on the person's side.
    for (const auto& s : out.scans)
    {
      if (s.scanner != "scanner_1" || out.time_s < 1.0)
        continue;
      // Ranges much shorter than the empty cell's in the same beams are the legs; the empty
      // cell is at least 1.2 m away along the person's beams.
      int blobs = 0;
      bool in_blob = false;
      for (float r : s.ranges)
      {
        const bool near = std::isfinite(r) && r < 1.2f;
        if (near && !in_blob)
          ++blobs;
        in_blob = near;
      }
      if (blobs > 0)
        ++scans_with_person;
      if (blobs >= 2)
        ++two_legs;
    }
  }
  EXPECT_TRUE(outside_seen);
  EXPECT_TRUE(inside_seen);
  EXPECT_GT(scans_with_person, 10);
  EXPECT_GT(two_legs, scans_with_person / 3) << "a walking person shows two legs in many scans";
}

namespace
{

// The controller's command watchdog, on a cheap run: one camera, not rendered. The program's
// speed is 100 mm/s; the scenario keeps the default command_timeout_s.
std::unique_ptr<CellSimulator> watchdogRun(double duration, const CellSimulatorOptions& options = CellSimulatorOptions())
{
  auto sim = std::make_unique<CellSimulator>(cell(), sensors(), scenario("sensors: {cameras: [kinect_inner_left]}\n", duration),
                                             options);
  sim->setCameraRendered("kinect_inner_left", false);
  return sim;
}

}  // namespace

TEST(CellSimulator, WithoutSpeedCommandsTheRobotNeverMoves)
{
  const auto run = watchdogRun(2.0);
  CellSimulator& sim = *run;
  const double start = sim.controller().state().path.distance_m;
  int statuses = 0;
  for (const auto& out : sim.stepsUntilEnd())
    if (out.robot_status)
    {
      ++statuses;
      const ControllerState& c = out.robot_status->controller;
      EXPECT_EQ(c.tcp_speed_mm_s, 0.0) << "at " << out.time_s;
      EXPECT_EQ(c.mode, ControllerState::Mode::ProtectiveStop) << "at " << out.time_s;
      EXPECT_EQ(c.path.distance_m, start) << "at " << out.time_s;
    }
  EXPECT_NEAR(statuses, 400, 2);
}

TEST(CellSimulator, SpeedCommandsRunTheRobotAndItStopsWhenTheyStop)
{
  // Commands at 100 Hz until 1.5 s, none until 3 s, then again; the safety manager's reset
  // (the acknowledgement of the lost link) at 3.5 s.
  const auto run = watchdogRun(5.0);
  CellSimulator& sim = *run;
  const ControllerTiming& timing = sim.controller().timing();
  const double timeout = sim.scenario().robot.command_timeout_s;
  const double programmed = 100.0;
  double next_command = 0.0, last_command = -1.0;
  bool acknowledged = false;
  std::vector<ControllerState> states;
  while (!sim.finished())
  {
    const StepOutputs out = sim.step();
    if (out.robot_status)
      states.push_back(out.robot_status->controller);
    const double t = sim.time();
    if ((t < 1.5 || t >= 3.0) && t >= next_command - 1e-9)
    {
      sim.commandSpeed(SpeedRequest());
      if (t < 1.5)
        last_command = t;
      next_command = t + 0.01;
    }
    if (t > 1.0 && t < 1.5)
      EXPECT_TRUE(sim.safetyLinkOk()) << "at " << t;
    if (t > 1.5 + timeout + 0.01 && t < 3.0)
      EXPECT_FALSE(sim.safetyLinkOk()) << "at " << t;
    if (t > 1.5 + timeout + 0.01 && t < 3.5)
      EXPECT_TRUE(sim.acknowledgementNeeded()) << "the lost link needs an acknowledgement, at " << t;
    if (t >= 3.5 && !acknowledged)
    {
      EXPECT_TRUE(sim.acknowledgeSafetyLink());
      acknowledged = true;
    }
  }
  EXPECT_FALSE(sim.acknowledgementNeeded());
  ASSERT_GT(last_command, 1.4);
  // The stop's latest moment: the timeout, the protective stop's delay, braking from full speed
  // (the controller's status comes every 5 ms; 1e-9 for the rounding of the sums).
  const double stop_starts = last_command + timeout + timing.protective_stop_delay_s;
  const double stopped_by = stop_starts + programmed / timing.deceleration_mm_s2 + 0.005 + 1e-9;
  double first_stopped = std::nan("");
  for (const auto& c : states)
  {
    if (c.time_s > 1.0 && c.time_s < 1.5)
    {
      EXPECT_NEAR(c.tcp_speed_mm_s, programmed, 1e-6) << "runs while the commands come, at " << c.time_s;
    }
    if (c.time_s > 1.5 && c.time_s < stop_starts - 1e-9)
    {
      EXPECT_NEAR(c.tcp_speed_mm_s, programmed, 1e-6) << "the watchdog stopped before its timeout, at " << c.time_s;
    }
    if (c.time_s > 1.5 && c.time_s < 3.0 && std::isnan(first_stopped) && c.tcp_speed_mm_s == 0.0 &&
        c.mode == ControllerState::Mode::ProtectiveStop)
      first_stopped = c.time_s;
    if (c.time_s >= stopped_by && c.time_s < 3.0)
    {
      EXPECT_EQ(c.tcp_speed_mm_s, 0.0) << "no command for longer than the timeout, at " << c.time_s;
      EXPECT_EQ(c.mode, ControllerState::Mode::ProtectiveStop) << "at " << c.time_s;
    }
    // Commands after the loss do not move the robot by themselves: only after the
    // acknowledgement (3.5 s) does the next Run resume, after its delay.
    if (c.time_s >= 3.0 && c.time_s < 3.5 + timing.resume_delay_s - 1e-9)
    {
      EXPECT_EQ(c.tcp_speed_mm_s, 0.0) << "moved without the acknowledgement, at " << c.time_s;
    }
    if (c.time_s > 3.5 + 0.01 + timing.resume_delay_s + programmed / timing.acceleration_mm_s2 + 0.01)
    {
      EXPECT_NEAR(c.tcp_speed_mm_s, programmed, 1e-6) << "resumed with the commands, at " << c.time_s;
      EXPECT_EQ(c.mode, ControllerState::Mode::Running) << "at " << c.time_s;
    }
  }
  ASSERT_FALSE(std::isnan(first_stopped)) << "never in a protective stop at standstill";
  EXPECT_LE(first_stopped, stopped_by);
}

TEST(CellSimulator, RobotWithoutSafetyRunsWithoutCommands)
{
  CellSimulatorOptions options;
  options.robot_without_safety = true;
  const auto run = watchdogRun(2.0, options);
  CellSimulator& sim = *run;
  const ControllerTiming& timing = sim.controller().timing();
  int checked = 0;
  for (const auto& out : sim.stepsUntilEnd())
    if (out.robot_status)
    {
      const ControllerState& c = out.robot_status->controller;
      EXPECT_NE(c.mode, ControllerState::Mode::ProtectiveStop) << "at " << out.time_s;
      // Full programmed speed after the start-up ramp, also long after the command timeout.
      if (out.time_s > 100.0 / timing.acceleration_mm_s2 + 0.01)
      {
        EXPECT_NEAR(c.tcp_speed_mm_s, 100.0, 1e-6) << "at " << out.time_s;
        ++checked;
      }
    }
  EXPECT_GT(checked, 300);
}

TEST(CellSimulator, BadScenarioNamesAreRejected)
{
  EXPECT_THROW(CellSimulator(cell(), sensors(), scenario("faults: [{at: 0, type: camera_silent, camera: kinect_nowhere}]\n")),
               ScenarioError);
  EXPECT_THROW(CellSimulator(cell(), sensors(), scenario("cell: {doors: {garage_door: open}}\n")), ScenarioError);
  EXPECT_THROW(CellSimulator(cell(), sensors(), scenario("sensors: {cameras: [kinect_nowhere]}\n")), ScenarioError);
  EXPECT_THROW(CellSimulator(cell(), sensors(), parseScenario(R"(
name: t
duration_s: 1
robot:
  program:
    - {axes: [0, 0, 0, 0, 0, 0, 0]}
    - {axes: [0, 0, 3.0, 0, 0, 0, 0]}
)",
                                                              "t")),
               ScenarioError);
}

TEST(SensorsConfig, AMisspeltKeyInTheShippedFileRefusesNamingIt)
{
  std::ifstream in(package() + "/config/sensors.yaml");
  std::stringstream text;
  text << in.rdbuf();
  auto refusal = [&](const std::string& from, const std::string& to) {
    std::string t = text.str();
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    const std::string path = testing::TempDir() + "/sensors_misspelt.yaml";
    std::ofstream(path) << t;
    try
    {
      loadSensorsConfig(path);
    }
    catch (const std::runtime_error& e)
    {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal("xyz", "xyz").find("accepted"), 0u) << "the file itself is accepted";
  EXPECT_NE(refusal("    rpy: [0.0, 0.4714, -0.7854]", "    rpy: [0.0, 0.4714, -0.7854]\n    distortion: [0.1, 0, 0, 0, 0]")
                .find("cameras.kinect_inner_left.distortion: unknown key"),
            std::string::npos);
  EXPECT_NE(refusal("scanners:", "scaners:").find("scaners: unknown key"), std::string::npos);
}
