// REP 118 depth encodings behind one traits type: 16UC1 millimetres with 0 for invalid, or 32FC1
// metres with NaN for invalid. Every depth-space algorithm is written once against these.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace cell_model
{

template <typename T>
struct DepthTraits;

template <>
struct DepthTraits<std::uint16_t>
{
  static constexpr const char* kEncoding = "16UC1";
  static bool valid(std::uint16_t d) { return d != 0; }
  static float toMetres(std::uint16_t d) { return static_cast<float>(d) * 0.001f; }
  static std::uint16_t fromMetres(float m)
  {
    return static_cast<std::uint16_t>(std::min(65535.0f, std::max(1.0f, std::round(m * 1000.0f))));
  }
  static std::uint16_t invalid() { return 0; }
};

template <>
struct DepthTraits<float>
{
  static constexpr const char* kEncoding = "32FC1";
  static bool valid(float d) { return std::isfinite(d) && d > 0.0f; }
  static float toMetres(float d) { return d; }
  static float fromMetres(float m) { return m; }
  static float invalid() { return std::numeric_limits<float>::quiet_NaN(); }
};

}  // namespace cell_model
