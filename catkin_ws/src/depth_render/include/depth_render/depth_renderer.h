// Offscreen depth and label images of triangle meshes for a pinhole camera (OSMesa, llvmpipe).
//
// Units: metres for lengths and depths, pixels for the intrinsics.
// Frames: every pose is given in one common "world" frame of the caller's choosing (for a cell,
// the URDF root link). A mesh's vertices are in its own frame, placed by Instance::world_T_mesh;
// the camera's REP 103 optical frame is placed by `world_T_optical`. X_T_Y maps points from frame
// Y into frame X.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

#include "cell_model/pinhole.h"
#include "cell_model/triangle_mesh.h"

namespace depth_render
{

/// OSMesa could not give a context, or a request is invalid (camera larger than the maximum or
/// with non-positive intrinsics, unknown mesh, label 0, malformed mesh). what() says which.
class RenderError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Pinhole camera, REP 103 optical frame (z forward, x right, y down), OpenCV pixel convention:
/// a point (X,Y,Z) in the optical frame projects to u = fx*X/Z + cx, v = fy*Y/Z + cy, where pixel
/// (column u, row v) has its centre at integer coordinates and row 0 is the top row.
/// Surfaces are clipped at optical Z = near_m and Z = far_m: what lies nearer than near_m is not
/// drawn (whatever is behind it shows), what lies beyond far_m is not drawn either.
struct PinholeCamera : cell_model::PinholeIntrinsics
{
  double near_m = 0.2;  ///< metres, > 0
  double far_m = 12.0;  ///< metres, > near_m
};

/// The pixels where a box (in its own frame, placed by optical_T_box in the camera's optical
/// frame) can show: the bounds of its corners' projections and a pixel more, clipped to the image;
/// the whole image when the box reaches behind the near plane (its projection is unbounded there),
/// an empty rectangle when it lies wholly before the near plane or beyond the far one, or is
/// empty. What DepthRenderer::renderRegion needs to draw the box's contents exactly.
cv::Rect projectedBounds(const PinholeCamera& camera, const Eigen::Isometry3d& optical_T_box, const Eigen::AlignedBox3f& box);

/// Handle of a mesh uploaded with DepthRenderer::addMesh; valid only for that renderer.
using MeshId = int;

/// One mesh placed in the world for one render. label 0 is reserved for "nothing".
struct Instance
{
  MeshId mesh;
  Eigen::Isometry3d world_T_mesh;
  std::uint16_t label;  ///< 1..65535; several instances may share a label
};

/// The images of one render, width x height of the camera, row 0 at the top.
struct RenderOutput
{
  cv::Mat depth;   ///< CV_32FC1, metres along the optical z axis; 0 where no surface was hit
  cv::Mat labels;  ///< CV_16UC1, label of the nearest surface; 0 where none
};

/// Owns one OSMesa context on a thread of its own, and the meshes uploaded to it.
/// Every member function may be called from any thread; requests run one at a time, in the order
/// they reach the renderer. Do not call it from inside itself (there are no callbacks).
class DepthRenderer
{
public:
  struct Options
  {
    /// The largest camera image (pixels) that render() accepts; OSMesa's colour buffer is
    /// allocated at this size once. Each distinct camera size then gets a framebuffer of its own
    /// size (about 8 bytes a pixel), kept for the renderer's lifetime.
    int max_width = 1024;
    int max_height = 1024;
    /// Rasteriser threads of llvmpipe (LP_NUM_THREADS), used only when LP_NUM_THREADS is not
    /// set already. 0 rasterises on the renderer's own thread. llvmpipe reads it once per
    /// process, so the first renderer created in a process decides for all of them.
    int llvmpipe_threads = 1;
  };

  /// Starts the GL thread and creates the context. Throws RenderError when the options are not
  /// positive or OSMesa fails.
  explicit DepthRenderer(const Options& options);
  /// With the default Options. (A default argument `= Options()` is not allowed here: the
  /// nested struct's member initializers are not usable before DepthRenderer is complete.)
  DepthRenderer();
  /// Releases the meshes and the context and joins the GL thread.
  ~DepthRenderer();
  DepthRenderer(const DepthRenderer&) = delete;
  DepthRenderer& operator=(const DepthRenderer&) = delete;

  /// Copies `mesh` (vertices in the mesh's own frame, metres) into the context once (a display
  /// list; there is no GPU, llvmpipe keeps it in main memory); the returned
  /// id can be used in every later render. The caller keeps ownership of `mesh` and may drop it.
  /// An empty mesh is accepted and draws nothing. Throws RenderError when a triangle indexes a
  /// vertex that does not exist.
  MeshId addMesh(const cell_model::TriangleMesh& mesh);
  std::size_t meshCount() const;

  /// Sets the scheduling niceness (setpriority, -20..19) of the renderer's GL thread, where
  /// llvmpipe rasterises when it has no threads of its own. A simulator rendering the world gives
  /// way to the pipeline it feeds this way. Returns false when the system refuses.
  bool setThreadNice(int nice);

  /// Renders `instances` seen from a camera whose optical frame has pose `world_T_optical`.
  /// Blocks until done; fills `out` (reallocating only when the size changes). Thread-safe:
  /// requests from any thread are executed one at a time on the renderer's own GL thread.
  /// Faces are drawn from both sides (no culling), so the winding of a mesh does not matter.
  /// Throws RenderError (and leaves `out` unspecified) when the camera is larger than the maximum
  /// size or has non-positive size, focal lengths or clip range, when an instance names a mesh
  /// this renderer does not have, or when an instance has label 0. With `with_labels` false only
  /// the depth is read back (`out.labels` is left empty), which saves a colour readback.
  void render(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
              const std::vector<Instance>& instances, RenderOutput& out, bool with_labels = true);

  /// render() restricted to the pixels of `region` (camera pixel coordinates, row 0 at the top;
  /// clipped to the image): only what falls inside it is cleared, rasterised and read back, so a
  /// small region costs little. `out` is region-sized, its pixel (0, 0) being camera pixel
  /// (region.x, region.y); every pixel it has equals the same pixel of a whole-image render().
  /// An empty region (or one outside the image) renders nothing and leaves `out` empty. Throws as
  /// render().
  void renderRegion(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
                    const std::vector<Instance>& instances, const cv::Rect& region, RenderOutput& out,
                    bool with_labels = true);

private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace depth_render
