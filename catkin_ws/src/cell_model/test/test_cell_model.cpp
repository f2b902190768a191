// Unit tests of the description core: URI resolution, mesh loading, shapes and kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cell_model/cell_model.h"
#include "cell_model/mesh_loader.h"
#include "cell_model/resource_path.h"

namespace fs = std::filesystem;
using namespace cell_model;

namespace
{

// A scratch folder per test, removed afterwards.
class TempDir
{
public:
  TempDir()
  {
    path_ = fs::temp_directory_path() / ("cell_model_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

private:
  static int counter_;
  fs::path path_;
};
int TempDir::counter_ = 0;

void writeFile(const fs::path& path, const std::string& text)
{
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A unit tetrahedron-ish triangle pair as ASCII STL.
const char* kStl = R"(solid t
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
endsolid t
)";

std::string twoLinkUrdf(const std::string& mesh_uri)
{
  return R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="root"/>
  <link name="arm">
    <visual><origin xyz="0 0 0.5"/><geometry><mesh filename=")" +
         mesh_uri + R"(" scale="2 2 2"/></geometry></visual>
    <collision><geometry><box size="0.1 0.2 0.4"/></geometry></collision>
  </link>
  <link name="slider"><collision><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision></link>
  <link name="loose"/>
  <joint name="shoulder" type="revolute">
    <parent link="root"/><child link="arm"/><origin xyz="0 0 1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="slider"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" velocity="0.3" effort="10"/>
  </joint>
  <joint name="free" type="floating">
    <parent link="root"/><child link="loose"/><origin xyz="0 3 0"/>
  </joint>
</robot>
)";
}

}  // namespace

TEST(ResourcePath, ResolvesPackageUrisThroughRosPackagePath)
{
  TempDir dir;
  writeFile(dir.path() / "ws" / "folder_name" / "package.xml", "<package><name>my_pkg</name></package>");
  writeFile(dir.path() / "ws" / "folder_name" / "meshes" / "a.stl", kStl);
  const char* old = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved = old ? old : "";
  setenv("ROS_PACKAGE_PATH", (dir.path() / "ws").c_str(), 1);
  EXPECT_EQ(findPackagePath("my_pkg"), (dir.path() / "ws" / "folder_name").string());
  EXPECT_EQ(resolveResourceUri("package://my_pkg/meshes/a.stl"),
            (dir.path() / "ws" / "folder_name" / "meshes" / "a.stl").string());
  EXPECT_THROW(resolveResourceUri("package://other_pkg/meshes/a.stl"), ResourceError);
  try
  {
    resolveResourceUri("package://my_pkg/meshes/missing.stl");
    FAIL() << "expected ResourceError";
  }
  catch (const ResourceError& e)
  {
    EXPECT_NE(std::string(e.what()).find("missing.stl"), std::string::npos) << e.what();
  }
  setenv("ROS_PACKAGE_PATH", saved.c_str(), 1);
}

TEST(ResourcePath, ResolvesFileUrisAbsoluteAndRelativePaths)
{
  TempDir dir;
  writeFile(dir.path() / "m" / "a.stl", kStl);
  const std::string abs = (dir.path() / "m" / "a.stl").string();
  EXPECT_EQ(resolveResourceUri("file://" + abs), abs);
  EXPECT_EQ(resolveResourceUri(abs), abs);
  EXPECT_EQ(resolveResourceUri("m/a.stl", dir.path().string()), abs);
  EXPECT_THROW(resolveResourceUri("m/a.stl", "/nonexistent"), ResourceError);
}

TEST(MeshLoader, LoadsStlAndObjWithScale)
{
  TempDir dir;
  writeFile(dir.path() / "a.stl", kStl);
  TriangleMesh stl = loadMeshFile((dir.path() / "a.stl").string(), Eigen::Vector3f(2, 3, 1));
  EXPECT_EQ(stl.triangleCount(), 2u);
  EXPECT_TRUE(stl.bounds().max().isApprox(Eigen::Vector3f(2, 3, 0)));

  writeFile(dir.path() / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  TriangleMesh obj = loadMeshFile((dir.path() / "q.obj").string());
  EXPECT_EQ(obj.triangleCount(), 2u);  // the quad is triangulated
}

TEST(MeshLoader, ColladaAppliesUnitAndKeepsFileAxesLikeRviz)
{
  TempDir dir;
  // One triangle with a vertex at z = 100 units of 1 cm, in a Z_UP file: 1 m up in the file's axes.
  writeFile(dir.path() / "t.dae", R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 0 100</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)");
  TriangleMesh dae = loadMeshFile((dir.path() / "t.dae").string());
  ASSERT_EQ(dae.triangleCount(), 1u);
  const Eigen::AlignedBox3f box = dae.bounds();
  EXPECT_NEAR(box.max().z(), 1.0f, 1e-5f);
  EXPECT_NEAR(box.max().x(), 1.0f, 1e-5f);
  EXPECT_NEAR(box.max().y(), 0.0f, 1e-5f);
}

TEST(MeshLoader, MissingOrBrokenFileNamesTheFile)
{
  TempDir dir;
  const std::string missing = (dir.path() / "nothing_here.stl").string();
  try
  {
    loadMeshFile(missing);
    FAIL() << "expected MeshLoadError";
  }
  catch (const MeshLoadError& e)
  {
    EXPECT_NE(std::string(e.what()).find("nothing_here.stl"), std::string::npos) << e.what();
  }
  writeFile(dir.path() / "broken.stl", "this is not a mesh");
  EXPECT_THROW(loadMeshFile((dir.path() / "broken.stl").string()), MeshLoadError);
}

TEST(Primitives, HaveUrdfExtents)
{
  EXPECT_TRUE(makeBox(Eigen::Vector3f(1, 2, 3)).bounds().max().isApprox(Eigen::Vector3f(0.5f, 1, 1.5f)));
  const auto cyl = makeCylinder(0.5f, 2.0f, 32).bounds();
  EXPECT_NEAR(cyl.max().z(), 1.0f, 1e-6f);
  EXPECT_NEAR(cyl.max().x(), 0.5f, 1e-6f);
  const auto sphere = makeSphere(0.25f).bounds();
  EXPECT_NEAR(sphere.max().z(), 0.25f, 1e-6f);
  EXPECT_NEAR(sphere.min().z(), -0.25f, 1e-6f);
  EXPECT_EQ(makeBox(Eigen::Vector3f(1, 1, 1)).triangleCount(), 12u);
}

TEST(CellModel, LoadsShapesOfEveryKind)
{
  TempDir dir;
  writeFile(dir.path() / "meshes" / "a.stl", kStl);
  writeFile(dir.path() / "robot.urdf", twoLinkUrdf("meshes/a.stl"));
  CellModel model = CellModel::fromFile((dir.path() / "robot.urdf").string());
  EXPECT_EQ(model.name(), "two_link");
  EXPECT_EQ(model.rootLink(), "root");
  EXPECT_EQ(model.movableJointNames(), (std::vector<std::string>{ "shoulder", "slide" }));
  EXPECT_EQ(model.joint("slide").type, JointType::Prismatic);
  EXPECT_DOUBLE_EQ(model.joint("shoulder").max_velocity, 2.0);
  EXPECT_THROW(model.joint("elbow"), ModelError);

  auto visual = model.loadShapes(GeometrySet::Visual);
  ASSERT_EQ(visual.size(), 1u);
  EXPECT_EQ(visual[0].link, "arm");
  EXPECT_NEAR(visual[0].origin.translation().z(), 0.5, 1e-12);
  EXPECT_TRUE(visual[0].mesh.bounds().max().isApprox(Eigen::Vector3f(2, 2, 0)));  // scale applied
  auto collision = model.loadShapes(GeometrySet::Collision);
  ASSERT_EQ(collision.size(), 2u);
  EXPECT_EQ(model.subtreeLinks("arm"), (std::vector<std::string>{ "arm", "slider" }));
}

TEST(CellModel, MissingMeshFailsNamingTheFile)
{
  TempDir dir;
  writeFile(dir.path() / "robot.urdf", twoLinkUrdf("meshes/does_not_exist.stl"));
  CellModel model = CellModel::fromFile((dir.path() / "robot.urdf").string());
  try
  {
    model.loadShapes(GeometrySet::Visual);
    FAIL() << "expected an error";
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("does_not_exist.stl"), std::string::npos) << what;
    EXPECT_NE(what.find("arm"), std::string::npos) << what;
  }
}

TEST(CellModel, RejectsMalformedUrdf)
{
  EXPECT_THROW(CellModel::fromString("<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
                                     "<parent link='a'/><child link='nope'/></joint></robot>"),
               ModelError);
  EXPECT_THROW(CellModel::fromFile("/nonexistent/robot.urdf"), ModelError);
}

TEST(CellModel, ForwardKinematics)
{
  CellModel model = CellModel::fromString(twoLinkUrdf("unused.stl"));
  LinkPoses poses = model.linkPoses({ { "shoulder", M_PI / 2 }, { "slide", 0.25 } });
  // arm at (0,0,1) rotated 90 deg about z; slider 1.25 m along the arm's x = cell +y.
  EXPECT_TRUE(poses.at("arm").translation().isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(poses.at("slider").translation().isApprox(Eigen::Vector3d(0, 1.25, 1), 1e-12));
  EXPECT_TRUE(poses.at("loose").translation().isApprox(Eigen::Vector3d(0, 3, 0)));  // floating: at origin
  EXPECT_TRUE(relativePose(poses, "arm", "slider").translation().isApprox(Eigen::Vector3d(1.25, 0, 0), 1e-12));
  EXPECT_THROW(relativePose(poses, "arm", "nope"), ModelError);

  EXPECT_THROW(model.linkPoses({ { "shoulder", 0.0 } }), ModelError);  // slide missing
  EXPECT_NO_THROW(model.linkPoses({ { "shoulder", 0.0 } }, true));
  EXPECT_THROW(model.linkPoses({ { "shoulder", std::nan("") }, { "slide", 0.0 } }), ModelError);
  EXPECT_THROW(model.linkPoses({ { "shoulder", INFINITY }, { "slide", 0.0 } }), ModelError);
}
