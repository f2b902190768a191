#include "gesture_tracking/config.h"

#include <stdexcept>
#include <vector>

#include "cell_model/yaml_fields.h"

namespace gesture_tracking
{

namespace
{

using cell_model::yamlAllowOnly;
using cell_model::yamlKeyPath;
using cell_model::yamlRead;

void readXY(const YAML::Node& node, const char* key, const std::string& path, Eigen::Vector2d& value)
{
  if (!node[key])
    return;
  std::vector<double> xy;
  yamlRead(node, key, path, xy);
  if (xy.size() != 2)
    throw std::invalid_argument(yamlKeyPath(path, key) + ": must be [x, y]");
  value = Eigen::Vector2d(xy[0], xy[1]);
}

void readSegmentation(const YAML::Node& s, const std::string& path, SegmentationConfig& c)
{
  yamlAllowOnly(s, path,
                { "min_range_m", "max_range_m", "floor_margin_m", "max_height_m", "region_min", "region_max", "grid_cell_m",
                  "min_person_height_m", "min_points", "pixel_step", "background_static_s", "background_tolerance_m",
                  "background_margin_m" });
  yamlRead(s, "min_range_m", path, c.min_range_m);
  yamlRead(s, "max_range_m", path, c.max_range_m);
  yamlRead(s, "floor_margin_m", path, c.floor_margin_m);
  yamlRead(s, "max_height_m", path, c.max_height_m);
  readXY(s, "region_min", path, c.region_min);
  readXY(s, "region_max", path, c.region_max);
  yamlRead(s, "grid_cell_m", path, c.grid_cell_m);
  yamlRead(s, "min_person_height_m", path, c.min_person_height_m);
  yamlRead(s, "min_points", path, c.min_points);
  yamlRead(s, "pixel_step", path, c.pixel_step);
  yamlRead(s, "background_static_s", path, c.background_static_s);
  yamlRead(s, "background_tolerance_m", path, c.background_tolerance_m);
  yamlRead(s, "background_margin_m", path, c.background_margin_m);
}

}  // namespace

const TrackerConfig& GestureTrackingConfig::forCamera(const std::string& camera) const
{
  const auto it = cameras.find(camera);
  if (it == cameras.end())
    throw std::invalid_argument("cameras." + camera + ": not configured");
  return it->second;
}

GestureTrackingConfig parseGestureTrackingConfig(const std::string& yaml_text)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument(std::string("not YAML: ") + e.what());
  }
  yamlAllowOnly(root, "", { "segmentation", "skeleton", "tracking", "gestures", "cameras" });
  GestureTrackingConfig c;
  if (const YAML::Node s = root["segmentation"])
    readSegmentation(s, "segmentation", c.tracker.segmentation);
  if (const YAML::Node s = root["skeleton"])
  {
    yamlAllowOnly(s, "skeleton",
                  { "open_relief_m", "closed_relief_m", "min_hand_points", "min_arm_area_m2", "raised_height_ratio" });
    SkeletonConfig& k = c.tracker.skeleton;
    yamlRead(s, "open_relief_m", "skeleton", k.open_relief_m);
    yamlRead(s, "closed_relief_m", "skeleton", k.closed_relief_m);
    yamlRead(s, "min_hand_points", "skeleton", k.min_hand_points);
    yamlRead(s, "min_arm_area_m2", "skeleton", k.min_arm_area_m2);
    yamlRead(s, "raised_height_ratio", "skeleton", k.raised_height_ratio);
  }
  if (const YAML::Node t = root["tracking"])
  {
    yamlAllowOnly(t, "tracking", { "gate_m", "hold_s" });
    yamlRead(t, "gate_m", "tracking", c.tracker.tracking.gate_m);
    yamlRead(t, "hold_s", "tracking", c.tracker.tracking.hold_s);
  }
  if (const YAML::Node g = root["gestures"])
  {
    yamlAllowOnly(g, "gestures", { "hold_s", "max_gap_s", "min_confidence", "lost_s", "idle_timeout_s" });
    if (const YAML::Node h = g["hold_s"])
    {
      std::vector<const char*> names;
      for (std::size_t i = 0; i < kCommands; ++i)
        names.push_back(commandKey(static_cast<Command>(i)));
      yamlAllowOnly(h, "gestures.hold_s",
                    { names[0], names[1], names[2], names[3], names[4], names[5], names[6] });
      for (std::size_t i = 0; i < kCommands; ++i)
        yamlRead(h, names[i], "gestures.hold_s", c.gestures.hold_s[i]);
    }
    yamlRead(g, "max_gap_s", "gestures", c.gestures.max_gap_s);
    yamlRead(g, "min_confidence", "gestures", c.gestures.min_confidence);
    yamlRead(g, "lost_s", "gestures", c.gestures.lost_s);
    yamlRead(g, "idle_timeout_s", "gestures", c.gestures.idle_timeout_s);
  }
  c.tracker.segmentation.validate();
  c.tracker.skeleton.validate();
  c.tracker.tracking.validate();
  c.gestures.validate();
  if (const YAML::Node cams = root["cameras"])
  {
    if (!cams.IsMap())
      throw std::invalid_argument("cameras: must be a map of camera names");
    for (const auto& kv : cams)
    {
      const std::string name = kv.first.as<std::string>();
      const std::string path = "cameras." + name;
      TrackerConfig t = c.tracker;
      yamlAllowOnly(kv.second, path, { "segmentation" });
      if (const YAML::Node s = kv.second["segmentation"])
        readSegmentation(s, path + ".segmentation", t.segmentation);
      try
      {
        t.segmentation.validate();
      }
      catch (const std::invalid_argument& e)
      {
        throw std::invalid_argument(path + "." + e.what());
      }
      c.cameras[name] = t;
    }
  }
  return c;
}

}  // namespace gesture_tracking
