#include "cell_model/triangle_mesh.h"

#include <algorithm>
#include <cmath>

namespace cell_model
{

void TriangleMesh::append(const TriangleMesh& other, const Eigen::Affine3f& transform)
{
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.reserve(vertices.size() + other.vertices.size());
  for (const auto& v : other.vertices)
    vertices.push_back(transform * v);
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({ t[0] + base, t[1] + base, t[2] + base });
}

Eigen::AlignedBox3f TriangleMesh::bounds() const
{
  Eigen::AlignedBox3f box;
  for (const auto& v : vertices)
    box.extend(v);
  return box;
}

TriangleMesh makeBox(const Eigen::Vector3f& size)
{
  TriangleMesh m;
  const Eigen::Vector3f h = size / 2.0f;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Two counter-clockwise triangles per face, seen from outside.
  const std::uint32_t faces[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
                                      { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
  for (const auto& f : faces)
  {
    m.triangles.push_back({ f[0], f[1], f[2] });
    m.triangles.push_back({ f[0], f[2], f[3] });
  }
  return m;
}

TriangleMesh makeCylinder(float radius, float length, int segments)
{
  TriangleMesh m;
  const auto n = static_cast<std::uint32_t>(segments);
  for (int z = 0; z < 2; ++z)
    for (std::uint32_t i = 0; i < n; ++i)
    {
      const float a = 2.0f * static_cast<float>(M_PI) * static_cast<float>(i) / static_cast<float>(n);
      m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), (z ? 0.5f : -0.5f) * length);
    }
  for (std::uint32_t i = 0; i < n; ++i)
  {
    const std::uint32_t j = (i + 1) % n;
    m.triangles.push_back({ i, j, n + j });
    m.triangles.push_back({ i, n + j, n + i });
  }
  for (std::uint32_t i = 1; i + 1 < n; ++i)
  {
    m.triangles.push_back({ 0, i + 1, i });
    m.triangles.push_back({ n, n + i, n + i + 1 });
  }
  return m;
}

TriangleMesh makeSphere(float radius, int segments)
{
  TriangleMesh m;
  const int rings = std::max(2, segments / 2);
  const auto n = static_cast<std::uint32_t>(segments);
  for (int r = 0; r <= rings; ++r)
  {
    const float polar = static_cast<float>(M_PI) * static_cast<float>(r) / static_cast<float>(rings);
    for (std::uint32_t i = 0; i < n; ++i)
    {
      const float a = 2.0f * static_cast<float>(M_PI) * static_cast<float>(i) / static_cast<float>(n);
      m.vertices.emplace_back(radius * std::sin(polar) * std::cos(a), radius * std::sin(polar) * std::sin(a),
                              radius * std::cos(polar));
    }
  }
  for (int r = 0; r < rings; ++r)
    for (std::uint32_t i = 0; i < n; ++i)
    {
      const std::uint32_t j = (i + 1) % n;
      const std::uint32_t a = static_cast<std::uint32_t>(r) * n + i, b = static_cast<std::uint32_t>(r) * n + j;
      const std::uint32_t c = a + n, d = b + n;
      if (r > 0)
        m.triangles.push_back({ a, c, b });
      if (r + 1 < rings)
        m.triangles.push_back({ b, c, d });
    }
  return m;
}

}  // namespace cell_model
