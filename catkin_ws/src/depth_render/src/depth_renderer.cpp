#include "depth_render/depth_renderer.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <string>

#include "serial_thread.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace depth_render
{
namespace
{

// addMesh hands the vertex and index arrays to GL as they are.
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(GLfloat), "vertices must be packed xyz floats");
static_assert(sizeof(std::array<std::uint32_t, 3>) == 3 * sizeof(GLuint), "triangles must be packed indices");

/// Maps optical-frame points (X, Y, Z, 1) to GL clip coordinates, with w_clip = Z.
/// GL puts the centre of OpenCV pixel (u, v) at window x = u + 0.5 and window y = H - (v + 0.5)
/// (window y counts from the bottom row), so x_ndc = (2u + 1)/W - 1 and y_ndc = 1 - (2v + 1)/H;
/// substituting u = fx X/Z + cx and v = fy Y/Z + cy and multiplying by w = Z gives the first two
/// rows. The third row sends Z = near to z_ndc = -1 and Z = far to +1, as glFrustum does.
/// Working in the optical frame directly (rather than GL's y-up, z-backward eye frame) mirrors
/// the image, which only swaps front and back faces; culling is off, so that does not matter.
Eigen::Matrix4d clipFromOptical(const PinholeCamera& c)
{
  const double w = c.width, h = c.height, n = c.near_m, f = c.far_m;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 * c.fx / w;
  m(0, 2) = (2.0 * c.cx + 1.0) / w - 1.0;
  m(1, 1) = -2.0 * c.fy / h;
  m(1, 2) = 1.0 - (2.0 * c.cy + 1.0) / h;
  m(2, 2) = (f + n) / (f - n);
  m(2, 3) = -2.0 * f * n / (f - n);
  m(3, 2) = 1.0;
  return m;
}

void checkCamera(const PinholeCamera& c, const DepthRenderer::Options& limits)
{
  const auto finite_positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (c.width <= 0 || c.height <= 0 || c.width > limits.max_width || c.height > limits.max_height)
    throw RenderError("depth_render: camera of " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                      " pixels is empty or exceeds the renderer's maximum of " + std::to_string(limits.max_width) +
                      "x" + std::to_string(limits.max_height));
  if (!finite_positive(c.fx) || !finite_positive(c.fy) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
    throw RenderError("depth_render: camera intrinsics need fx, fy > 0 and finite cx, cy");
  if (!finite_positive(c.near_m) || !std::isfinite(c.far_m) || c.far_m <= c.near_m)
    throw RenderError("depth_render: camera clip range needs 0 < near_m < far_m");
}

/// Flat colour that encodes `label` exactly in an RGBA8 buffer: low byte red, high byte green.
void setLabelColour(std::uint16_t label)
{
  glColor4ub(static_cast<GLubyte>(label & 0xFFu), static_cast<GLubyte>(label >> 8), 0, 255);
}

std::uint16_t labelOfColour(const GLubyte* rgba)
{
  return static_cast<std::uint16_t>(rgba[0] | (rgba[1] << 8));
}

void throwOnGlError(const std::string& while_doing)
{
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR)
  {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04x", error);
    throw RenderError("depth_render: GL error " + std::string(code) + " while " + while_doing);
  }
}

/// llvmpipe reads LP_NUM_THREADS when it creates its screen; a caller's own setting wins.
void requestLlvmpipeThreads(int threads)
{
  static std::mutex environment_mutex;
  std::lock_guard<std::mutex> lock(environment_mutex);
  setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), /*overwrite=*/0);
}

}  // namespace

cv::Rect projectedBounds(const PinholeCamera& c, const Eigen::Isometry3d& optical_T_box, const Eigen::AlignedBox3f& box)
{
  const cv::Rect whole(0, 0, c.width, c.height);
  if (box.isEmpty())
    return cv::Rect();
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min, v_min = u_min, v_max = -u_min;
  int in_front = 0, beyond = 0;
  for (int i = 0; i < 8; ++i)
  {
    const Eigen::Vector3d p = optical_T_box * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i)).cast<double>();
    if (p.z() > c.far_m)
      ++beyond;
    if (p.z() <= c.near_m)
      continue;
    ++in_front;
    u_min = std::min(u_min, c.fx * p.x() / p.z() + c.cx);
    u_max = std::max(u_max, c.fx * p.x() / p.z() + c.cx);
    v_min = std::min(v_min, c.fy * p.y() / p.z() + c.cy);
    v_max = std::max(v_max, c.fy * p.y() / p.z() + c.cy);
  }
  if (in_front == 0 || beyond == 8)
    return cv::Rect();
  if (in_front < 8)
    return whole;  // crosses the near plane: its projection is unbounded
  const auto lo = [](double x) { return static_cast<int>(std::max(-1e6, std::floor(x))) - 1; };
  const auto hi = [](double x) { return static_cast<int>(std::min(1e6, std::ceil(x))) + 2; };
  return cv::Rect(cv::Point(lo(u_min), lo(v_min)), cv::Point(hi(u_max), hi(v_max))) & whole;
}


class DepthRenderer::Impl
{
public:
  explicit Impl(const Options& options) : options_(options)
  {
    if (options.max_width <= 0 || options.max_height <= 0 || options.llvmpipe_threads < 0)
      throw RenderError("depth_render: Options need max_width, max_height > 0 and llvmpipe_threads >= 0");
    requestLlvmpipeThreads(options.llvmpipe_threads);
    gl_thread_.call([this] { createContext(); });
  }

  ~Impl()
  {
    gl_thread_.call([this] { destroyContext(); });
  }

  MeshId addMesh(const cell_model::TriangleMesh& mesh)
  {
    const std::size_t vertex_count = mesh.vertices.size();
    for (const auto& triangle : mesh.triangles)
      for (const std::uint32_t index : triangle)
        if (index >= vertex_count)
          throw RenderError("depth_render: addMesh: triangle index " + std::to_string(index) +
                            " but the mesh has " + std::to_string(vertex_count) + " vertices");
    if (mesh.triangles.size() > static_cast<std::size_t>(std::numeric_limits<GLsizei>::max() / 3))
      throw RenderError("depth_render: addMesh: mesh has too many triangles for one draw call");
    return gl_thread_.call([&] { return uploadMesh(mesh); });
  }

  std::size_t meshCount()
  {
    return gl_thread_.call([this] { return mesh_lists_.size(); });
  }

  bool setThreadNice(int nice)
  {
    return gl_thread_.call([nice] { return setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice) == 0; });
  }

  void render(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
              const std::vector<Instance>& instances, RenderOutput& out, bool with_labels)
  {
    checkCamera(camera, options_);
    for (const Instance& instance : instances)
      if (instance.label == 0)
        throw RenderError("depth_render: render: label 0 is reserved for 'no surface'");
    gl_thread_.call([&] {
      draw(camera, world_T_optical, instances, cv::Rect(0, 0, camera.width, camera.height));
      readBack(camera, cv::Rect(0, 0, camera.width, camera.height), out, with_labels);
    });
  }

  void renderRegion(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
                    const std::vector<Instance>& instances, const cv::Rect& region, RenderOutput& out,
                    bool with_labels)
  {
    checkCamera(camera, options_);
    for (const Instance& instance : instances)
      if (instance.label == 0)
        throw RenderError("depth_render: render: label 0 is reserved for 'no surface'");
    const cv::Rect clipped = region & cv::Rect(0, 0, camera.width, camera.height);
    if (clipped.empty())
    {
      for (const Instance& instance : instances)  // the same refusals as a render that draws
        if (instance.mesh < 0 || static_cast<std::size_t>(instance.mesh) >= meshCount())
          throw RenderError("depth_render: render: unknown mesh id " + std::to_string(instance.mesh));
      out.depth.release();
      out.labels.release();
      return;
    }
    gl_thread_.call([&] {
      draw(camera, world_T_optical, instances, clipped);
      readBack(camera, clipped, out, with_labels);
    });
  }

private:
  // Everything below runs on gl_thread_ only.

  void createContext()
  {
    context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!context_)
      throw RenderError("depth_render: OSMesaCreateContextExt failed");
    try
    {
      setUpContext();
    }
    catch (...)
    {
      destroyContext();
      throw;
    }
  }

  void setUpContext()
  {
    colour_buffer_.assign(static_cast<std::size_t>(options_.max_width) * options_.max_height * 4, 0);
    bindFramebuffer(options_.max_width, options_.max_height);
    GLint depth_bits = 0;
    glGetIntegerv(GL_DEPTH_BITS, &depth_bits);
    if (depth_bits < 24)
      throw RenderError("depth_render: OSMesa gave " + std::to_string(depth_bits) + " depth bits, not 24");

    // Only the depth test may change what lands in a pixel: the colour must stay the exact label.
    glDisable(GL_LIGHTING);
    glDisable(GL_BLEND);
    glDisable(GL_DITHER);
    glDisable(GL_MULTISAMPLE);
    glDisable(GL_CULL_FACE);  // meshes may have mixed winding
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_FOG);
    glShadeModel(GL_FLAT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClearColor(0.f, 0.f, 0.f, 0.f);  // label 0
    glClearDepth(1.0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    throwOnGlError("setting up the context");
  }

  /// Makes the context current on a framebuffer of exactly the camera's size, backed by the
  /// max-size colour buffer. A max-size framebuffer with a smaller glViewport would work too, but
  /// llvmpipe clears and bins the whole framebuffer: at 512x424 in 1024x1024 that costs about
  /// 0.5 ms a frame. OSMesa keeps one framebuffer per size it has seen, so switching back is cheap.
  void bindFramebuffer(int width, int height)
  {
    if (width == bound_width_ && height == bound_height_)
      return;
    if (!OSMesaMakeCurrent(context_, colour_buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      throw RenderError("depth_render: OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" +
                        std::to_string(height) + " framebuffer");
    bound_width_ = width;
    bound_height_ = height;
  }

  void destroyContext()
  {
    if (!context_)
      return;
    for (const GLuint list : mesh_lists_)
      glDeleteLists(list, 1);
    mesh_lists_.clear();
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context_);
    context_ = nullptr;
  }

  MeshId uploadMesh(const cell_model::TriangleMesh& mesh)
  {
    const GLuint list = glGenLists(1);
    if (list == 0)
      throw RenderError("depth_render: addMesh: glGenLists failed");
    // A display list copies the client arrays at compile time, so `mesh` may go afterwards.
    glNewList(list, GL_COMPILE);
    if (!mesh.empty())
    {
      glEnableClientState(GL_VERTEX_ARRAY);
      glVertexPointer(3, GL_FLOAT, 0, mesh.vertices.data());
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * mesh.triangles.size()), GL_UNSIGNED_INT,
                     mesh.triangles.data());
      glDisableClientState(GL_VERTEX_ARRAY);
    }
    glEndList();
    try
    {
      throwOnGlError("compiling a mesh");
    }
    catch (const RenderError&)
    {
      glDeleteLists(list, 1);
      throw;
    }
    mesh_lists_.push_back(list);
    return static_cast<MeshId>(mesh_lists_.size() - 1);
  }

  /// GL's window rectangle of an image region: window y counts from the bottom row.
  static void windowRect(const PinholeCamera& camera, const cv::Rect& region, GLint& x, GLint& y, GLsizei& w, GLsizei& h)
  {
    x = region.x;
    y = camera.height - (region.y + region.height);
    w = region.width;
    h = region.height;
  }

  /// Draws into `region` (inside the image) only: the scissor limits the clear and the
  /// rasterisation; llvmpipe skips the bins outside it.
  void draw(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
            const std::vector<Instance>& instances, const cv::Rect& region)
  {
    for (const Instance& instance : instances)
      if (instance.mesh < 0 || static_cast<std::size_t>(instance.mesh) >= mesh_lists_.size())
        throw RenderError("depth_render: render: unknown mesh id " + std::to_string(instance.mesh));

    bindFramebuffer(camera.width, camera.height);
    glViewport(0, 0, camera.width, camera.height);
    const bool whole = region.x == 0 && region.y == 0 && region.width == camera.width && region.height == camera.height;
    if (whole)
      glDisable(GL_SCISSOR_TEST);
    else
    {
      GLint x, y;
      GLsizei w, h;
      windowRect(camera, region, x, y, w, h);
      glScissor(x, y, w, h);
      glEnable(GL_SCISSOR_TEST);
    }
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(clipFromOptical(camera).data());  // Eigen is column-major, as GL wants
    glMatrixMode(GL_MODELVIEW);
    const Eigen::Isometry3d optical_T_world = world_T_optical.inverse();
    for (const Instance& instance : instances)
    {
      // The product is formed in double, so large world coordinates cancel before GL's floats.
      const Eigen::Matrix4d optical_T_mesh = (optical_T_world * instance.world_T_mesh).matrix();
      glLoadMatrixd(optical_T_mesh.data());
      setLabelColour(instance.label);
      glCallList(mesh_lists_[static_cast<std::size_t>(instance.mesh)]);
    }
  }

  /// Reads `region` (inside the image) back into region-sized images.
  void readBack(const PinholeCamera& camera, const cv::Rect& region, RenderOutput& out, bool with_labels)
  {
    GLint x0, y0;
    GLsizei width, height;
    windowRect(camera, region, x0, y0, width, height);
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    window_depth_readback_.resize(pixels);
    glReadPixels(x0, y0, width, height, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, window_depth_readback_.data());
    // Window depth d in [0, 1] (GL_UNSIGNED_INT scales it to 0..2^32-1) inverts the third row of
    // clipFromOptical: Z = f n / (f - d (f - n)).
    const double n = camera.near_m, f = camera.far_m;
    const double fn = f * n;
    const double range_per_step = (f - n) / static_cast<double>(std::numeric_limits<GLuint>::max());
    out.depth.create(height, width, CV_32FC1);
    if (!with_labels)
    {
      // Depth only (the virtual robot image): the cleared depth, 1.0, is "no surface".
      throwOnGlError("reading the depth back");
      out.labels.release();
      for (int gl_row = 0; gl_row < height; ++gl_row)
      {
        const GLuint* window_depth = &window_depth_readback_[static_cast<std::size_t>(gl_row) * width];
        float* depth = out.depth.ptr<float>(height - 1 - gl_row);
        for (int u = 0; u < width; ++u)
          depth[u] = window_depth[u] == std::numeric_limits<GLuint>::max()
                         ? 0.f
                         : static_cast<float>(fn / (f - window_depth[u] * range_per_step));
      }
      return;
    }
    rgba_readback_.resize(4 * pixels);
    glReadPixels(x0, y0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_readback_.data());
    throwOnGlError("reading the image back");

    out.labels.create(height, width, CV_16UC1);
    for (int gl_row = 0; gl_row < height; ++gl_row)
    {
      const int row = height - 1 - gl_row;  // GL row 0 is the bottom one
      const GLubyte* rgba = &rgba_readback_[4 * static_cast<std::size_t>(gl_row) * width];
      const GLuint* window_depth = &window_depth_readback_[static_cast<std::size_t>(gl_row) * width];
      float* depth = out.depth.ptr<float>(row);
      std::uint16_t* labels = out.labels.ptr<std::uint16_t>(row);
      for (int u = 0; u < width; ++u)
      {
        // Every drawn surface has a label > 0, so label 0 is exactly "cleared background".
        const std::uint16_t label = labelOfColour(rgba + 4 * u);
        labels[u] = label;
        depth[u] = label == 0 ? 0.f : static_cast<float>(fn / (f - window_depth[u] * range_per_step));
      }
    }
  }

  const Options options_;
  OSMesaContext context_ = nullptr;
  std::vector<GLubyte> colour_buffer_;  // OSMesa's RGBA8 buffer, max_width x max_height
  int bound_width_ = 0, bound_height_ = 0;  // size of the framebuffer the context is current on
  std::vector<GLuint> mesh_lists_;      // display list of MeshId i at index i
  std::vector<GLubyte> rgba_readback_;
  std::vector<GLuint> window_depth_readback_;
  SerialThread gl_thread_;  // last: joined before the state it works on goes
};

DepthRenderer::DepthRenderer(const Options& options) : impl_(std::make_unique<Impl>(options))
{
}

DepthRenderer::DepthRenderer() : DepthRenderer(Options())
{
}

DepthRenderer::~DepthRenderer() = default;

MeshId DepthRenderer::addMesh(const cell_model::TriangleMesh& mesh)
{
  return impl_->addMesh(mesh);
}

std::size_t DepthRenderer::meshCount() const
{
  return impl_->meshCount();
}

bool DepthRenderer::setThreadNice(int nice) { return impl_->setThreadNice(nice); }

void DepthRenderer::renderRegion(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
                                 const std::vector<Instance>& instances, const cv::Rect& region, RenderOutput& out,
                                 bool with_labels)
{
  impl_->renderRegion(camera, world_T_optical, instances, region, out, with_labels);
}

void DepthRenderer::render(const PinholeCamera& camera, const Eigen::Isometry3d& world_T_optical,
                           const std::vector<Instance>& instances, RenderOutput& out, bool with_labels)
{
  impl_->render(camera, world_T_optical, instances, out, with_labels);
}

}  // namespace depth_render
