// Render + readback time of the cell's collision meshes as kinect_inner_left sees them at zero
// joint positions: the robot links alone (what the robot filter renders every frame) and the whole
// cell (what the simulator renders). Usage: bench_depth_render [frames]   (default 300)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "cell_model/resource_path.h"
#include "depth_render/depth_renderer.h"

namespace
{

struct Scene
{
  std::string name;
  std::vector<depth_render::Instance> instances;
  std::size_t triangles = 0;
};

/// Every collision shape of `links` (all links when empty) at its pose, labelled by link.
Scene makeScene(const std::string& name, const std::vector<cell_model::LinkShape>& shapes,
                const std::vector<depth_render::MeshId>& mesh_ids, const cell_model::LinkPoses& poses,
                const std::set<std::string>& links)
{
  Scene scene{ name, {}, 0 };
  std::vector<std::string> labelled_links;
  for (std::size_t i = 0; i < shapes.size(); ++i)
  {
    const cell_model::LinkShape& shape = shapes[i];
    if (!links.empty() && links.count(shape.link) == 0)
      continue;
    auto label_it = std::find(labelled_links.begin(), labelled_links.end(), shape.link);
    if (label_it == labelled_links.end())
      label_it = labelled_links.insert(labelled_links.end(), shape.link);
    const auto label = static_cast<std::uint16_t>(1 + (label_it - labelled_links.begin()));
    scene.instances.push_back({ mesh_ids[i], poses.at(shape.link) * shape.origin, label });
    scene.triangles += shape.mesh.triangleCount();
  }
  return scene;
}

void bench(depth_render::DepthRenderer& renderer, const depth_render::PinholeCamera& camera,
           const Eigen::Isometry3d& world_T_optical, const Scene& scene, int frames)
{
  depth_render::RenderOutput out;
  for (int i = 0; i < 20; ++i)  // warm-up: first-use compilation of llvmpipe's shaders
    renderer.render(camera, world_T_optical, scene.instances, out);

  std::vector<double> ms(static_cast<std::size_t>(frames));
  for (double& frame_ms : ms)
  {
    const auto start = std::chrono::steady_clock::now();
    renderer.render(camera, world_T_optical, scene.instances, out);
    frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / ms.size();
  const double p95 = sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(0.95 * sorted.size()))];
  const int hit_pixels = cv::countNonZero(out.labels);
  std::printf("%-12s %9zu %10zu %8.1f%% %9.3f %9.3f %9.3f\n", scene.name.c_str(), scene.instances.size(),
              scene.triangles, 100.0 * hit_pixels / (camera.width * camera.height), mean, sorted[sorted.size() / 2],
              p95);
}

}  // namespace

int main(int argc, char** argv)
{
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  const std::string camera_frame = "kinect_inner_left_depth_optical_frame";
  try
  {
    const cell_model::CellModel cell =
        cell_model::CellModel::fromFile(cell_model::resolveResourceUri("package://cell_description/urdf/cell.urdf"));
    const std::vector<cell_model::LinkShape> shapes = cell.loadShapes(cell_model::GeometrySet::Collision);
    const cell_model::LinkPoses poses = cell.linkPoses({}, true);

    depth_render::DepthRenderer::Options options;  // llvmpipe_threads = 1, as the simulator runs it
    depth_render::DepthRenderer renderer(options);
    std::vector<depth_render::MeshId> mesh_ids;
    for (const cell_model::LinkShape& shape : shapes)
      mesh_ids.push_back(renderer.addMesh(shape.mesh));

    // Kinect V2 depth intrinsics of kinect_inner_left (config/sensors.yaml).
    depth_render::PinholeCamera camera;
    camera.width = 512;
    camera.height = 424;
    camera.fx = camera.fy = 365.456;
    camera.cx = 254.878;
    camera.cy = 205.395;
    const Eigen::Isometry3d world_T_optical = poses.at(camera_frame);

    const std::set<std::string> robot_links{ "base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6" };
    const Scene robot = makeScene("robot", shapes, mesh_ids, poses, robot_links);
    const Scene whole_cell = makeScene("whole cell", shapes, mesh_ids, poses, {});

    std::printf("bench_depth_render: %dx%d from %s, zero joints, %d frames each, llvmpipe_threads=%s\n",
                camera.width, camera.height, camera_frame.c_str(), frames,
                std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "?");
    std::printf("%-12s %9s %10s %9s %9s %9s %9s\n", "scene", "instances", "triangles", "hit", "mean_ms", "p50_ms",
                "p95_ms");
    bench(renderer, camera, world_T_optical, robot, frames);
    bench(renderer, camera, world_T_optical, whole_cell, frames);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "bench_depth_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
