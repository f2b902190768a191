#include "gesture_tracking/person_segmentation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "cell_model/depth_traits.h"

namespace gesture_tracking
{
namespace
{
/// Pixels this close to the image's edge (beyond the pixel step) count as on it: the depth
/// camera's outermost pixels are often invalid, so a person cut by the edge may end a pixel in.
constexpr int kImageEdgePixels = 2;
}  // namespace

void SegmentationConfig::validate() const
{
  auto positive = [](double v, const char* key)
  {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("segmentation.") + key + ": must be > 0");
  };
  positive(min_range_m, "min_range_m");
  positive(grid_cell_m, "grid_cell_m");
  positive(min_person_height_m, "min_person_height_m");
  positive(background_static_s, "background_static_s");
  positive(background_tolerance_m, "background_tolerance_m");
  positive(background_margin_m, "background_margin_m");
  if (!(max_range_m > min_range_m))
    throw std::invalid_argument("segmentation.max_range_m: must be > min_range_m");
  if (!(floor_margin_m >= 0.0) || !(max_height_m > floor_margin_m))
    throw std::invalid_argument("segmentation.max_height_m: must be > floor_margin_m >= 0");
  if (!(region_max.x() > region_min.x()) || !(region_max.y() > region_min.y()))
    throw std::invalid_argument("segmentation.region_max: must be above region_min in x and y");
  if ((region_max - region_min).maxCoeff() / grid_cell_m > 2000.0)
    throw std::invalid_argument("segmentation.grid_cell_m: too small for the region");
  if (min_points < 1)
    throw std::invalid_argument("segmentation.min_points: must be >= 1");
  if (pixel_step < 1 || pixel_step > 8)
    throw std::invalid_argument("segmentation.pixel_step: must be 1..8");
}

PersonSegmenter::PersonSegmenter(const SegmentationConfig& config, const DepthCamera& camera)
  : config_(config), camera_(camera)
{
  config_.validate();
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    throw std::invalid_argument("camera: width, height, fx and fy must be > 0");
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  background_depth_.assign(pixels, 0.0f);
  background_since_.assign(pixels, 0.0);
}

template <typename T>
void PersonSegmenter::collect(const cv::Mat& depth, double stamp_s)
{
  using Traits = cell_model::DepthTraits<T>;
  const Eigen::Matrix3f rotation = camera_.cell_T_optical.rotation().cast<float>();
  const Eigen::Vector3f origin = camera_.cell_T_optical.translation().cast<float>();
  const float fx = static_cast<float>(camera_.fx), fy = static_cast<float>(camera_.fy);
  const float cx = static_cast<float>(camera_.cx), cy = static_cast<float>(camera_.cy);
  const float min_range = static_cast<float>(config_.min_range_m), max_range = static_cast<float>(config_.max_range_m);
  const float floor_z = static_cast<float>(config_.floor_margin_m), max_z = static_cast<float>(config_.max_height_m);
  const float tolerance = static_cast<float>(config_.background_tolerance_m);
  const float margin = static_cast<float>(config_.background_margin_m);
  const Eigen::Vector2f lo = config_.region_min.cast<float>(), hi = config_.region_max.cast<float>();
  const float cell = static_cast<float>(config_.grid_cell_m);
  const int grid_w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell));
  const int step = config_.pixel_step;
  const int edge = kImageEdgePixels + step;
  background_pixels_ = 0;

  for (int v = 0; v < camera_.height; v += step)
  {
    const T* row = depth.ptr<T>(v);
    // Ray of pixel (u, v) in the cell frame, times the depth: origin + d * (a + u * b).
    const Eigen::Vector3f row_base = rotation * Eigen::Vector3f(-cx / fx, (static_cast<float>(v) - cy) / fy, 1.0f);
    const Eigen::Vector3f per_column = rotation.col(0) / fx;
    for (int u = 0; u < camera_.width; u += step)
    {
      const T raw = row[u];
      if (!Traits::valid(raw))
        continue;
      const float d = Traits::toMetres(raw);
      const std::size_t index = static_cast<std::size_t>(v) * camera_.width + u;
      // Background: the depth this pixel has held (data time).
      float& held = background_depth_[index];
      if (std::abs(d - held) > tolerance)
      {
        if (!(d < held - margin) || stamp_s - background_since_[index] < config_.background_static_s)
        {
          // Something nearer than a settled background does not reset it: a person passing in
          // front of a parked trolley leaves the trolley in the background.
          held = d;
          background_since_[index] = stamp_s;
        }
      }
      const bool settled = stamp_s - background_since_[index] >= config_.background_static_s;
      if (settled && d >= held - margin)
      {
        ++background_pixels_;
        continue;
      }
      if (d < min_range || d > max_range)
        continue;
      const Eigen::Vector3f p = origin + d * (row_base + static_cast<float>(u) * per_column);
      if (p.z() < floor_z || p.z() > max_z || p.x() < lo.x() || p.x() >= hi.x() || p.y() < lo.y() || p.y() >= hi.y())
        continue;
      const int gx = static_cast<int>((p.x() - lo.x()) / cell), gy = static_cast<int>((p.y() - lo.y()) / cell);
      points_.push_back(p);
      areas_.push_back((d / fx) * (d / fy) * static_cast<float>(step * step));
      on_edge_.push_back(u < edge || u >= camera_.width - edge || v < edge);
      cells_.push_back(gy * grid_w + gx);
    }
  }
}

int PersonSegmenter::splitAtHeads(int labels, int grid_w, int grid_h)
{
  // Each floor cell's highest point, and its points (sorted by cell, counting sort).
  const std::size_t cells = cell_count_.size();
  std::vector<float> top(cells, -1.0f);
  std::vector<int> first(cells + 1, 0), by_cell(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i)
  {
    top[cells_[i]] = std::max(top[cells_[i]], points_[i].z());
    ++first[cells_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c)
    first[c + 1] += first[c];
  {
    std::vector<int> next(first.begin(), first.end() - 1);
    for (std::size_t i = 0; i < points_.size(); ++i)
      by_cell[next[cells_[i]]++] = static_cast<int>(i);
  }
  // A head is a peak: a cell tall enough for a person, at least 0.1 m higher than everything of
  // its group 0.2-0.3 m around (the shoulders, 0.25-0.3 m below the head's top), with a trunk
  // under it: points 0.7-1.0 m below its top within one cell around (a person's chest and belly,
  // or a seated one's hips). A raised hand is a peak as high as a head, but its arm comes down
  // to the shoulder, 0.4-0.5 m to the side, and no lower than the shoulder: nothing of it is
  // that low under it. Heads are taken highest first, each at least 0.4 m from the higher heads
  // of its group (two people side by side are further apart).
  constexpr float kTrunkFrom = 0.7f, kTrunkTo = 1.0f, kPeak = 0.1f;
  constexpr double kRingFrom = 0.2, kRingTo = 0.3, kHeadsApart = 0.4;
  const int ring = static_cast<int>(std::ceil(kRingTo / config_.grid_cell_m));
  const int min_trunk_points = std::max(1, config_.min_points / 10);
  struct Head
  {
    int cell, group;
  };
  std::vector<int> order;
  for (int c = 0; c < static_cast<int>(cells); ++c)
    if (cell_label_[c] >= 0 && top[c] >= config_.min_person_height_m)
      order.push_back(c);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return top[a] > top[b] || (top[a] == top[b] && a < b); });
  const double cell = config_.grid_cell_m;
  auto apart = [&](int a, int b)
  { return std::hypot((a % grid_w - b % grid_w) * cell, (a / grid_w - b / grid_w) * cell); };
  std::vector<Head> heads;
  for (int c : order)
  {
    const bool near_a_higher_head = std::any_of(heads.begin(), heads.end(), [&](const Head& h)
                                                { return h.group == cell_label_[c] && apart(h.cell, c) < kHeadsApart; });
    if (near_a_higher_head)
      continue;
    const int cx = c % grid_w, cy = c / grid_w;
    bool peak = true;
    for (int ny = std::max(0, cy - ring); ny <= std::min(grid_h - 1, cy + ring) && peak; ++ny)
      for (int nx = std::max(0, cx - ring); nx <= std::min(grid_w - 1, cx + ring) && peak; ++nx)
      {
        const int n = ny * grid_w + nx;
        const double d = apart(c, n);
        peak = cell_label_[n] != cell_label_[c] || d < kRingFrom - 1e-6 || d > kRingTo + 1e-6 || top[n] <= top[c] - kPeak;
      }
    if (!peak)
      continue;
    int trunk = 0;
    for (int ny = std::max(0, cy - 1); ny <= std::min(grid_h - 1, cy + 1); ++ny)
      for (int nx = std::max(0, cx - 1); nx <= std::min(grid_w - 1, cx + 1); ++nx)
      {
        const int n = ny * grid_w + nx;
        for (int k = first[n]; k < first[n + 1]; ++k)
        {
          const float below = top[c] - points_[by_cell[k]].z();
          trunk += below >= kTrunkFrom && below <= kTrunkTo;
        }
      }
    if (trunk >= min_trunk_points)
      heads.push_back({ c, cell_label_[c] });
  }
  // A group with more than one head is split: each of its cells goes to the nearest head.
  std::vector<int> heads_in(static_cast<std::size_t>(labels), 0);
  for (const Head& h : heads)
    ++heads_in[static_cast<std::size_t>(h.group)];
  std::vector<int> head_label(heads.size(), -1);
  for (int c = 0; c < static_cast<int>(cells); ++c)
  {
    const int group = cell_label_[c];
    if (group < 0 || heads_in[static_cast<std::size_t>(group)] < 2)
      continue;
    std::size_t nearest = heads.size();
    for (std::size_t k = 0; k < heads.size(); ++k)
      if (heads[k].group == group && (nearest == heads.size() || apart(heads[k].cell, c) < apart(heads[nearest].cell, c)))
        nearest = k;
    if (head_label[nearest] < 0)
      head_label[nearest] = labels++;
    cell_label_[c] = head_label[nearest];
  }
  return labels;
}

std::vector<PersonCloud> PersonSegmenter::segment(const cv::Mat& depth, double stamp_s)
{
  if (depth.cols != camera_.width || depth.rows != camera_.height)
    throw std::invalid_argument("depth image: " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                                ", the camera is " + std::to_string(camera_.width) + "x" +
                                std::to_string(camera_.height));
  points_.clear();
  areas_.clear();
  on_edge_.clear();
  cells_.clear();
  if (depth.type() == CV_16UC1)
    collect<std::uint16_t>(depth, stamp_s);
  else if (depth.type() == CV_32FC1)
    collect<float>(depth, stamp_s);
  else
    throw std::invalid_argument("depth image: must be 16UC1 (mm) or 32FC1 (m)");

  // Group by floor cell: occupied cells, 8-connected, flood-filled.
  const double cell = config_.grid_cell_m;
  const int grid_w = static_cast<int>(std::ceil((config_.region_max.x() - config_.region_min.x()) / cell));
  const int grid_h = static_cast<int>(std::ceil((config_.region_max.y() - config_.region_min.y()) / cell));
  cell_count_.assign(static_cast<std::size_t>(grid_w) * grid_h, 0);
  cell_label_.assign(cell_count_.size(), -1);
  for (int c : cells_)
    ++cell_count_[c];
  int labels = 0;
  std::vector<int> stack;
  for (std::size_t start = 0; start < cell_count_.size(); ++start)
  {
    if (cell_count_[start] == 0 || cell_label_[start] >= 0)
      continue;
    stack.assign(1, static_cast<int>(start));
    cell_label_[start] = labels;
    while (!stack.empty())
    {
      const int c = stack.back();
      stack.pop_back();
      const int cx = c % grid_w, cy = c / grid_w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const int nx = cx + dx, ny = cy + dy;
          if (nx < 0 || ny < 0 || nx >= grid_w || ny >= grid_h)
            continue;
          const int n = ny * grid_w + nx;
          if (cell_count_[n] > 0 && cell_label_[n] < 0)
          {
            cell_label_[n] = labels;
            stack.push_back(n);
          }
        }
    }
    ++labels;
  }
  labels = splitAtHeads(labels, grid_w, grid_h);

  std::vector<PersonCloud> groups(static_cast<std::size_t>(labels));
  for (std::size_t i = 0; i < points_.size(); ++i)
  {
    PersonCloud& g = groups[static_cast<std::size_t>(cell_label_[cells_[i]])];
    g.points.push_back(points_[i]);
    g.pixel_area_m2.push_back(areas_[i]);
    g.cut_by_image_edge = g.cut_by_image_edge || on_edge_[i];
  }
  std::vector<PersonCloud> people;
  for (PersonCloud& g : groups)
  {
    if (static_cast<int>(g.points.size()) < config_.min_points)
      continue;
    Eigen::Vector2d sum(0, 0);
    double top = -1e9;
    for (const Eigen::Vector3f& p : g.points)
    {
      sum += p.head<2>().cast<double>();
      top = std::max(top, static_cast<double>(p.z()));
    }
    if (top < config_.min_person_height_m)
      continue;
    g.floor_xy = sum / static_cast<double>(g.points.size());
    g.top_m = top;
    people.push_back(std::move(g));
  }
  std::sort(people.begin(), people.end(),
            [](const PersonCloud& a, const PersonCloud& b) { return a.points.size() > b.points.size(); });
  return people;
}

}  // namespace gesture_tracking
