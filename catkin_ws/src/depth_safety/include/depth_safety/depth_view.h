// A depth image's pixels as the pipeline reads them, checked once: one of the two REP 118
// encodings (depth_traits.h), a size, rows `step` bytes apart. withDepthType() is the one place
// the encoding is dispatched to the algorithm written against DepthTraits<T>.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <opencv2/core.hpp>

#include "cell_model/depth_traits.h"

namespace depth_safety
{

enum class DepthEncoding
{
  kMillimetres16,  ///< 16UC1, mm, 0 invalid
  kMetres32        ///< 32FC1, m, NaN invalid
};

/// The encoding named `name` ("16UC1" or "32FC1"); throws std::invalid_argument naming another.
inline DepthEncoding depthEncoding(const std::string& name)
{
  if (name == cell_model::DepthTraits<std::uint16_t>::kEncoding)
    return DepthEncoding::kMillimetres16;
  if (name == cell_model::DepthTraits<float>::kEncoding)
    return DepthEncoding::kMetres32;
  throw std::invalid_argument("depth encoding '" + name + "' is neither 16UC1 nor 32FC1");
}

inline const char* toString(DepthEncoding e)
{
  return e == DepthEncoding::kMillimetres16 ? cell_model::DepthTraits<std::uint16_t>::kEncoding : cell_model::DepthTraits<float>::kEncoding;
}

inline int cvType(DepthEncoding e) { return e == DepthEncoding::kMillimetres16 ? CV_16UC1 : CV_32FC1; }

/// Calls f(T{}) with T the pixel type of `e` (std::uint16_t or float) and returns its result.
template <class F>
decltype(auto) withDepthType(DepthEncoding e, F&& f)
{
  if (e == DepthEncoding::kMillimetres16)
    return std::forward<F>(f)(std::uint16_t{});
  return std::forward<F>(f)(float{});
}

template <class Byte>
struct BasicDepthView
{
  DepthEncoding encoding = DepthEncoding::kMillimetres16;
  Byte* data = nullptr;
  std::size_t step = 0;  ///< bytes per row (at least width pixels)
  int width = 0, height = 0;

  template <typename T>
  auto row(int v) const
  {
    using Pixel = std::conditional_t<std::is_const<Byte>::value, const T, T>;
    return reinterpret_cast<Pixel*>(data + static_cast<std::size_t>(v) * step);
  }
};

using DepthView = BasicDepthView<const std::uint8_t>;
using MutableDepthView = BasicDepthView<std::uint8_t>;

namespace depth_view_detail
{
template <class Byte, class Mat>
BasicDepthView<Byte> viewOf(Mat& m)
{
  BasicDepthView<Byte> view;
  if (m.type() == CV_16UC1)
    view.encoding = DepthEncoding::kMillimetres16;
  else if (m.type() == CV_32FC1)
    view.encoding = DepthEncoding::kMetres32;
  else
    throw std::invalid_argument("a depth matrix must be CV_16UC1 or CV_32FC1");
  view.data = m.data;
  view.step = m.step;
  view.width = m.cols;
  view.height = m.rows;
  return view;
}
}  // namespace depth_view_detail

/// A view of a single-channel CV_16UC1 or CV_32FC1 matrix (throws std::invalid_argument otherwise).
inline DepthView depthViewOf(const cv::Mat& m) { return depth_view_detail::viewOf<const std::uint8_t>(m); }
inline MutableDepthView depthViewOf(cv::Mat& m) { return depth_view_detail::viewOf<std::uint8_t>(m); }

/// A matrix over the view's pixels (no copy: valid while the view's data is).
inline cv::Mat matOf(const DepthView& view)
{
  return cv::Mat(view.height, view.width, cvType(view.encoding), const_cast<std::uint8_t*>(view.data), view.step);
}

}  // namespace depth_safety
