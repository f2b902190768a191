// The cell description in urdf/ against shared/cell_facts.md and config/sensors.yaml.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "cell_model/cell_model.h"
#include "cell_model/resource_path.h"

using namespace cell_model;

namespace
{

const std::string kRepo = CELL_REPO_ROOT;
const std::vector<std::string> kRobotLinks = { "base_link", "link_1", "link_2", "link_3",
                                               "link_4",    "link_5", "link_6" };
const std::vector<std::string> kArmJoints = { "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6" };

const CellModel& cell()
{
  // Through package:// resolution, as rviz and every project loader find it.
  static const CellModel model =
      CellModel::fromFile(resolveResourceUri("package://cell_description/urdf/cell.urdf"));
  return model;
}

// Independent forward kinematics of the IRB 4600-60/2.05, written from the cell_facts table:
// tool0 in base_link as a product of elementary transforms.
Eigen::Isometry3d referenceTool0(const std::array<double, 6>& q)
{
  using Eigen::AngleAxisd;
  using Eigen::Translation3d;
  using Eigen::Vector3d;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t = t * Translation3d(0, 0, 0.495) * AngleAxisd(q[0], Vector3d::UnitZ());
  t = t * Translation3d(0.175, 0, 0) * AngleAxisd(q[1], Vector3d::UnitY());
  t = t * Translation3d(0, 0, 0.900) * AngleAxisd(q[2], Vector3d::UnitY());
  t = t * Translation3d(0, 0, 0.175) * AngleAxisd(q[3], Vector3d::UnitX());
  t = t * Translation3d(0.960, 0, 0) * AngleAxisd(q[4], Vector3d::UnitY());
  t = t * Translation3d(0.135, 0, 0) * AngleAxisd(q[5], Vector3d::UnitX());
  return t * AngleAxisd(M_PI / 2, Vector3d::UnitY());
}

JointPositions zeros()
{
  JointPositions q;
  for (const auto& j : cell().movableJointNames())
    q[j] = 0.0;
  return q;
}

Eigen::Isometry3d poseFromXyzRpy(const YAML::Node& node)
{
  const auto xyz = node["xyz"].as<std::vector<double>>();
  const auto rpy = node["rpy"].as<std::vector<double>>();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  t.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

Eigen::AlignedBox3f boundsOfLink(GeometrySet set, const std::string& link)
{
  Eigen::AlignedBox3f box;
  for (const auto& shape : cell().loadShapes(set, { link }))
  {
    TriangleMesh placed;
    placed.append(shape.mesh, shape.origin.cast<float>());
    box.extend(placed.bounds());
  }
  return box;
}

}  // namespace

TEST(CellDescription, ParsesWithEveryPartOfTheCell)
{
  const CellModel& m = cell();
  EXPECT_EQ(m.rootLink(), "cell");
  for (const std::string& link :
       { "base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "tool0", "ft_sensor",
         "quick_changer", "tool_mount", "track_base", "track_carriage", "spindle", "fluidjet_lance", "qa_head",
         "spindle_tcp", "tool_depot", "tool_warehouse", "working_table", "part", "cabin", "sliding_door_left",
         "sliding_door_right", "hinged_door_left", "hinged_door_right", "scanner_1_link", "scanner_2_link" })
    EXPECT_TRUE(m.hasLink(link)) << link;
  for (const std::string cam : { "kinect_inner_left", "kinect_inner_right", "kinect_outer_left", "kinect_outer_right" })
  {
    EXPECT_TRUE(m.hasLink(cam + "_link")) << cam;
    EXPECT_TRUE(m.hasLink(cam + "_depth_optical_frame")) << cam;
  }
  EXPECT_EQ(m.joint("sliding_door_left_joint").type, JointType::Prismatic);
  EXPECT_EQ(m.joint("sliding_door_right_joint").type, JointType::Prismatic);
  EXPECT_EQ(m.joint("hinged_door_left_joint").type, JointType::Revolute);
  EXPECT_EQ(m.joint("hinged_door_right_joint").type, JointType::Revolute);
  for (const std::string door : { "sliding_door_left_joint", "sliding_door_right_joint", "hinged_door_left_joint",
                                  "hinged_door_right_joint" })
  {
    EXPECT_DOUBLE_EQ(m.joint(door).lower, 0.0) << door << ": 0 is closed";
    EXPECT_GT(m.joint(door).upper, 1.0) << door << ": opens wide enough to walk through";
  }
  // Tools hang on floating joints: the cell publishes where they are, not robot_state_publisher.
  for (const std::string tool : { "spindle", "fluidjet_lance", "qa_head" })
    EXPECT_EQ(m.joint("depot_slot_" + tool + "_to_" + tool).type, JointType::Floating) << tool;
  // Every link hangs below the cell frame.
  EXPECT_EQ(m.subtreeLinks("cell").size(), m.linkNames().size());
}

TEST(CellDescription, EveryMeshLoads)
{
  std::size_t visual = 0, collision = 0;
  for (const auto& shape : cell().loadShapes(GeometrySet::Visual))
  {
    EXPECT_FALSE(shape.mesh.empty()) << shape.source;
    ++visual;
  }
  for (const auto& shape : cell().loadShapes(GeometrySet::Collision))
  {
    EXPECT_FALSE(shape.mesh.empty()) << shape.source;
    ++collision;
  }
  EXPECT_GE(visual, 30u);
  EXPECT_EQ(visual, collision);
}

TEST(CellDescription, RobotMeshesAreLowPolyWithTheRealSilhouette)
{
  std::size_t render_triangles = 0;
  for (const auto& link : kRobotLinks)
  {
    const auto visual = cell().loadShapes(GeometrySet::Visual, { link });
    const auto render = cell().loadShapes(GeometrySet::Collision, { link });
    ASSERT_EQ(visual.size(), 1u) << link;
    ASSERT_EQ(render.size(), 1u) << link;
    EXPECT_NE(visual[0].source, render[0].source) << link << ": two meshes per robot link";
    EXPECT_GT(visual[0].mesh.triangleCount(), render[0].mesh.triangleCount()) << link;
    render_triangles += render[0].mesh.triangleCount();
    // Both levels describe the same solid: bounds agree within 1 cm.
    const auto a = boundsOfLink(GeometrySet::Visual, link);
    const auto b = boundsOfLink(GeometrySet::Collision, link);
    EXPECT_LT((a.min() - b.min()).cwiseAbs().maxCoeff(), 0.01f) << link;
    EXPECT_LT((a.max() - b.max()).cwiseAbs().maxCoeff(), 0.01f) << link;
  }
  for (const std::string& link : { "ft_sensor", "quick_changer", "spindle", "fluidjet_lance", "qa_head" })
    render_triangles += cell().loadShapes(GeometrySet::Collision, { link })[0].mesh.triangleCount();
  EXPECT_LE(render_triangles, 20000u) << "whole robot with its tools, render meshes";

  // Envelope of the data-sheet drawings (cell_facts): base about 0.9 x 0.7 m, upper arm about
  // 0.30 m wide and spanning joint 2 to joint 3, forearm about 0.22 m reaching to the wrist.
  const auto base = boundsOfLink(GeometrySet::Collision, "base_link");
  EXPECT_NEAR(base.sizes().x(), 0.90, 0.03);
  EXPECT_NEAR(base.sizes().y(), 0.70, 0.03);
  const auto upper_arm = boundsOfLink(GeometrySet::Collision, "link_2");
  EXPECT_GT(upper_arm.max().z(), 0.9);
  EXPECT_LT(upper_arm.min().z(), 0.0);
  EXPECT_NEAR(upper_arm.sizes().x(), 0.38, 0.05);  // hubs of radius 0.19 around a 0.30 m beam
  const auto forearm = boundsOfLink(GeometrySet::Collision, "link_4");
  EXPECT_NEAR(forearm.sizes().z(), 0.22, 0.01);
  EXPECT_GT(forearm.max().x(), 0.96);
  const auto turret = boundsOfLink(GeometrySet::Collision, "link_1");
  EXPECT_NEAR(turret.min().z(), -0.245, 0.01) << "turret sits on the base top";
}

TEST(CellDescription, Tool0AtZeroJointsIsWhereTheDataSheetSays)
{
  const LinkPoses poses = cell().linkPoses(zeros());
  const Eigen::Isometry3d tool0 = relativePose(poses, "base_link", "tool0");
  EXPECT_NEAR(tool0.translation().x(), 1.270, 1e-9);
  EXPECT_NEAR(tool0.translation().y(), 0.000, 1e-9);
  EXPECT_NEAR(tool0.translation().z(), 1.570, 1e-9);
  // tool0's z axis points out of the flange, along base_link x at zero joints.
  EXPECT_TRUE(tool0.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-9));
}

TEST(CellDescription, ForwardKinematicsAgreesWithAnIndependentChain)
{
  std::mt19937 rng(20201);
  for (int trial = 0; trial < 20; ++trial)
  {
    JointPositions q = zeros();
    std::array<double, 6> arm{};
    for (std::size_t i = 0; i < kArmJoints.size(); ++i)
    {
      const JointInfo& j = cell().joint(kArmJoints[i]);
      arm[i] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
      q[kArmJoints[i]] = arm[i];
    }
    const double track = std::uniform_real_distribution<double>(-1.5, 1.5)(rng);
    q["track_joint"] = track;
    const LinkPoses poses = cell().linkPoses(q);
    const Eigen::Isometry3d expected = referenceTool0(arm);
    const Eigen::Isometry3d actual = relativePose(poses, "base_link", "tool0");
    EXPECT_LT((actual.translation() - expected.translation()).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((actual.linear() - expected.linear()).norm(), 1e-9) << "trial " << trial;
    // The track carries the base along x at y = -0.9 with the carriage top 0.25 m up.
    const Eigen::Vector3d base = poses.at("base_link").translation();
    EXPECT_NEAR(base.x(), track, 1e-12);
    EXPECT_NEAR(base.y(), -0.9, 1e-12);
    EXPECT_NEAR(base.z(), 0.25, 1e-12);
  }
}

TEST(CellDescription, LimitsAndSpeedsAreThoseOfTheDataSheet)
{
  struct Row
  {
    const char* joint;
    double lower_deg, upper_deg, speed;
    Eigen::Vector3d axis;
  };
  const Row rows[] = {
    { "joint_1", -180, 180, 3.054, Eigen::Vector3d::UnitZ() }, { "joint_2", -90, 150, 3.054, Eigen::Vector3d::UnitY() },
    { "joint_3", -180, 75, 3.054, Eigen::Vector3d::UnitY() },  { "joint_4", -400, 400, 4.363, Eigen::Vector3d::UnitX() },
    { "joint_5", -125, 120, 4.363, Eigen::Vector3d::UnitY() }, { "joint_6", -400, 400, 6.283, Eigen::Vector3d::UnitX() },
  };
  for (const Row& row : rows)
  {
    const JointInfo& j = cell().joint(row.joint);
    EXPECT_EQ(j.type, JointType::Revolute) << row.joint;
    EXPECT_NEAR(j.lower, row.lower_deg * M_PI / 180.0, 1e-6) << row.joint;
    EXPECT_NEAR(j.upper, row.upper_deg * M_PI / 180.0, 1e-6) << row.joint;
    EXPECT_DOUBLE_EQ(j.max_velocity, row.speed) << row.joint;
    EXPECT_TRUE(j.axis.isApprox(row.axis)) << row.joint;
  }
  const JointInfo& track = cell().joint("track_joint");
  EXPECT_EQ(track.type, JointType::Prismatic);
  EXPECT_NEAR(track.upper - track.lower, 3.0, 1e-9) << "3.0 m of travel";
  EXPECT_TRUE(track.axis.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_GT(track.max_velocity, 0.0);
}

TEST(CellDescription, SensorFramesMatchTheCalibrationInConfig)
{
  const YAML::Node sensors = YAML::LoadFile(kRepo + "/config/sensors.yaml");
  const LinkPoses poses = cell().linkPoses(zeros());
  ASSERT_EQ(sensors["cameras"].size(), 4u);
  for (const auto& entry : sensors["cameras"])
  {
    const std::string cam = entry.first.as<std::string>();
    const Eigen::Isometry3d expected = poseFromXyzRpy(entry.second);
    const Eigen::Isometry3d link = poses.at(cam + "_link");
    EXPECT_LT((link.translation() - expected.translation()).norm(), 1e-6) << cam;
    EXPECT_LT((link.linear() - expected.linear()).norm(), 1e-6) << cam;
    // REP 103 optical frame: z forward (= link x), x right (= link -y), y down (= link -z).
    const Eigen::Matrix3d optical = relativePose(poses, cam + "_link", cam + "_depth_optical_frame").linear();
    EXPECT_TRUE(optical.col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-9)) << cam;
    EXPECT_TRUE(optical.col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-9)) << cam;
    EXPECT_TRUE(optical.col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9)) << cam;
    EXPECT_EQ(entry.second["width"].as<int>(), 512) << cam;
    EXPECT_EQ(entry.second["height"].as<int>(), 424) << cam;
  }
  ASSERT_EQ(sensors["scanners"].size(), 2u);
  for (const auto& entry : sensors["scanners"])
  {
    const std::string scanner = entry.first.as<std::string>();
    const Eigen::Isometry3d expected = poseFromXyzRpy(entry.second);
    const Eigen::Isometry3d link = poses.at(scanner + "_link");
    EXPECT_LT((link.translation() - expected.translation()).norm(), 1e-6) << scanner;
    EXPECT_LT((link.linear() - expected.linear()).norm(), 1e-6) << scanner;
    EXPECT_NEAR(link.translation().z(), 0.5, 0.05) << scanner << ": calf height";
    const double beams = (entry.second["angle_max_rad"].as<double>() - entry.second["angle_min_rad"].as<double>()) /
                         entry.second["angle_increment_rad"].as<double>();
    EXPECT_NEAR(beams + 1.0, 751.0, 1e-3) << scanner;
  }
  // The inner cameras look at the robot: the track centre is in front of them.
  for (const std::string cam : { "kinect_inner_left", "kinect_inner_right" })
  {
    const Eigen::Isometry3d optical = poses.at(cam + "_depth_optical_frame");
    const Eigen::Vector3d robot = optical.inverse() * Eigen::Vector3d(0, -0.9, 1.0);
    EXPECT_GT(robot.z(), 2.5) << cam;
    EXPECT_LT(robot.z(), 4.5) << cam;
  }
}

TEST(CellDescription, CommittedGeneratorOutputIsCurrent)
{
  const std::string command = "/usr/bin/python3 " + kRepo + "/urdf/generate_cell.py --check";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}
