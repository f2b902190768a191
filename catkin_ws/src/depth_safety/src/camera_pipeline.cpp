#include "depth_safety/camera_pipeline.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "depth_safety/calibration_check.h"

namespace depth_safety
{
namespace
{

bool sameIntrinsics(const PinholeIntrinsics& a, const PinholeIntrinsics& b)
{
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

bool sameJoints(const cell_model::JointPositions& a, const cell_model::JointPositions& b, const std::vector<std::string>& names)
{
  for (const auto& n : names)
  {
    const auto ia = a.find(n), ib = b.find(n);
    if (ia == a.end() || ib == b.end() || ia->second != ib->second)
      return false;
  }
  return true;
}

double steadySeconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string sizeOf(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

}  // namespace

bool RenderInputs::sameAs(const RenderInputs& o) const
{
  return std::abs(stamp_s - o.stamp_s) < 1e-4 && q == o.q && sameIntrinsics(camera, o.camera) &&
         pose.root_T_optical.matrix() == o.pose.root_T_optical.matrix() &&
         pose.fixed_T_optical.matrix() == o.pose.fixed_T_optical.matrix() && tool == o.tool;
}

// ---------------------------------------------------------------------------------------------
// RenderStage

RenderStage::RenderStage(const cell_model::CellModel& model, const DepthSafetyConfig& config, int max_width, int max_height)
  : model_(model, model.subtreeLinks(config.robot_root_link), config.tools, config.tool_mount_link, config.padding, max_width,
           max_height),
    lateral_margin_px_(config.filter.lateral_margin_px),
    max_extrapolation_s_(config.max_joint_extrapolation_s),
    render_ahead_(config.render_ahead),
    calibration_(config.calibration),
    last_exact_s_(-std::numeric_limits<double>::infinity())
{
  joints_.setMaxHold(config.joint_max_hold_s);
}

void RenderStage::setTool(const std::string& tool)
{
  tool_ = tool;
  tool_known_ = true;
}

RenderInputs RenderStage::frameInputs(double stamp_s, const PinholeIntrinsics& camera, const CameraPose& pose) const
{
  RenderInputs in;
  in.stamp_s = stamp_s;
  in.camera = camera;
  in.pose = pose;
  in.q = joints_.heldAt(stamp_s, max_extrapolation_s_);
  if (!tool_known_)
    throw std::runtime_error("no cell/io yet: the mounted tool is unknown");
  in.tool = tool_;
  return in;
}

RenderedFrame RenderStage::render(const RenderInputs& inputs)
{
  if (last_frame_)
  {
    const double period = inputs.stamp_s - last_frame_->stamp_s;
    if (period > 0.0 && period < 0.5)
      frame_period_s_ = period;
  }
  last_frame_ = inputs;
  std::optional<RenderedFrame> ahead = std::move(ahead_);
  ahead_.reset();
  const bool use_ahead = ahead && ahead->inputs.sameAs(inputs);
  ++(use_ahead ? frames_ahead_ : frames_on_arrival_);
  RenderedFrame out = use_ahead ? std::move(*ahead) : renderNow(inputs);
  out.inputs = inputs;  // the frame's own stamp
  out.ahead = use_ahead;
  return out;
}

bool RenderStage::renderAhead(const std::function<CameraPose()>& latest_pose)
{
  if (!render_ahead_ || !last_frame_ || frame_period_s_ <= 0.0 || !tool_known_)
    return false;
  RenderInputs next;
  next.stamp_s = last_frame_->stamp_s + frame_period_s_;
  next.camera = last_frame_->camera;
  if (!joints_.settledAt(next.stamp_s))
    return false;
  // The expected frame is overdue (a camera stopped or dropped frames): nothing to predict, and
  // rendering for it at every joint state would only take the renderer.
  if (joints_.newestStamp() > next.stamp_s + 2.0 * frame_period_s_)
    return false;
  try
  {
    next.q = joints_.heldAt(next.stamp_s, max_extrapolation_s_);
    next.tool = tool_;
    // The camera pose at the coming stamp is not known yet: take the latest, which the frame's
    // own must then equal.
    next.pose = latest_pose();
    if (ahead_ && ahead_->inputs.sameAs(next))
      return false;
    ahead_ = renderNow(next);
    return true;
  }
  catch (const std::exception&)
  {
    ahead_.reset();
    return false;
  }
}

RenderedFrame RenderStage::renderNow(const RenderInputs& inputs)
{
  const auto camera = cell_model::withIntrinsics<depth_render::PinholeCamera>(inputs.camera);  // near 0.2 m, far 12 m
  RenderedFrame out;
  out.inputs = inputs;
  model_.render(camera, inputs.pose.root_T_optical, inputs.q, inputs.tool, out.robot, &out.labels);
  nearestWithin(out.robot, lateral_margin_px_, out.nearest);
  const std::string key = backgroundKey(inputs);
  if (key != background_key_)
  {
    // New matrices: the frames handed out before still hold the old ones.
    cv::Mat exact, background;
    model_.renderBackground(camera, inputs.pose.root_T_optical, inputs.q, inputs.tool, exact);
    nearestWithin(exact, lateral_margin_px_, background);
    exact_ = exact;
    background_ = background;
    background_key_ = key;
    ++background_renders_;
  }
  out.background = background_;
  out.exact = exact_;
  return out;
}

std::string RenderStage::backgroundKey(const RenderInputs& inputs) const
{
  const PinholeIntrinsics& k = inputs.camera;
  std::string key = inputs.tool + "|" + sizeOf(k.width, k.height) + "|" + std::to_string(k.fx) + "," + std::to_string(k.fy) + "," +
                    std::to_string(k.cx) + "," + std::to_string(k.cy);
  for (const auto& joint : model_.backgroundJoints())
  {
    const auto it = inputs.q.find(joint);
    key += "|" + std::to_string(std::lround((it == inputs.q.end() ? 0.0 : it->second) * 1000.0));  // mm or mrad
  }
  const Eigen::Matrix4d m = inputs.pose.root_T_optical.matrix();
  for (int i = 0; i < 12; ++i)
    key += "|" + std::to_string(std::lround(m(i % 3, i / 3) * 1e4));
  return key;
}

bool RenderStage::calibrationDue(double stamp_s)
{
  if (!depth_safety::calibrationDue(calibration_, last_exact_s_, stamp_s))
    return false;
  last_exact_s_ = stamp_s;
  return true;
}

// ---------------------------------------------------------------------------------------------
// The filter

RobotFilterStats filterFrame(const DepthView& real, const RenderedFrame& rendered, const RobotFilterConfig& config,
                             const MutableDepthView& out)
{
  for (const cv::Mat* m : { &rendered.nearest, &rendered.background })
    if (m->type() != CV_32FC1 || m->cols != real.width || m->rows != real.height)
      throw std::invalid_argument("a virtual image is not 32FC1 " + sizeOf(real.width, real.height) + " as the real frame");
  if (out.encoding != real.encoding || out.width != real.width || out.height != real.height)
    throw std::invalid_argument("the filtered image is not the real frame's encoding and size");
  return withDepthType(real.encoding, [&](auto pixel) {
    using T = decltype(pixel);
    return filterRobot<T>(real.row<T>(0), real.step, rendered.nearest.ptr<float>(), rendered.nearest.step, real.width, real.height,
                          config, out.row<T>(0), out.step, rendered.background.ptr<float>(), rendered.background.step);
  });
}

// ---------------------------------------------------------------------------------------------
// DistanceStage

DistanceStage::DistanceStage(cell_model::RobotParts parts, const DepthSafetyConfig& config)
  : parts_(std::move(parts)),
    config_(config.distance),
    obstacle_config_(config.obstacles),
    max_frame_age_s_(config.max_frame_age_s),
    recompute_on_joints_(config.recompute_on_joint_states)
{
}

CameraDistanceOutcome DistanceStage::compute(const std::vector<RobotPoint>& points, double stamp_s)
{
  const double t0 = steadySeconds();
  CameraDistanceOutcome out;
  out.valid = true;
  out.result = fast_->compute(points);
  out.stamp_s = stamp_s;
  out.frame_stamp_s = frame_info_.stamp_s;
  out.compute_s = steadySeconds() - t0;
  return out;
}

CameraDistanceOutcome DistanceStage::onFrame(const DepthView& filtered, const cv::Mat& robot, const cv::Mat& labels,
                                             const RenderInputs& info)
{
  try
  {
    const PinholeIntrinsics& k = info.camera;
    if (filtered.width != k.width || filtered.height != k.height)
      throw std::runtime_error("the filtered image is " + sizeOf(filtered.width, filtered.height) + ", the frame was rendered " +
                               sizeOf(k.width, k.height));
    if (robot.type() != CV_32FC1 || labels.type() != CV_16UC1 || robot.size() != labels.size() || robot.cols != k.width ||
        robot.rows != k.height)
      throw std::runtime_error("the robot image and labels are not 32FC1 and 16UC1 " + sizeOf(k.width, k.height));
    const double t0 = steadySeconds();
    if (!fast_ || !sameIntrinsics(k, intrinsics_))
    {
      fast_ = std::make_unique<FastDepthDistance>(k, config_);
      intrinsics_ = k;
    }
    obstacles_ = withDepthType(filtered.encoding, [&](auto pixel) {
      using T = decltype(pixel);
      return obstaclesFromFiltered<T>(filtered.row<T>(0), filtered.step, k.width, k.height, obstacle_config_, &obstacle_stats_);
    });
    fast_->setObstacles(obstacles_);
    frame_points_ = robotPointsFromImage(robot, labels);
    for (const auto& p : frame_points_)
      if (p.link >= parts_.links().size())
        throw std::runtime_error("robot label " + std::to_string(p.link + 1) + " names no robot part: " +
                                 "the render and the distance must share robot_root_link and tools");
    // The motion re-projected later is relative to the pose the robot was rendered in.
    parts_.checkJoints(info.q);
    frame_poses_ = parts_.poses(info.q, info.tool);
    frame_info_ = info;
    have_frame_ = true;
    CameraDistanceOutcome out = compute(frame_points_, info.stamp_s);
    out.compute_s = steadySeconds() - t0;
    last_q_ = info.q;
    last_ = out;
    return out;
  }
  catch (const std::exception& e)
  {
    frameNotUsed(e.what());
    CameraDistanceOutcome out;
    out.reason = e.what();
    out.stamp_s = out.frame_stamp_s = info.stamp_s;
    return out;
  }
}

void DistanceStage::frameNotUsed(const std::string& why)
{
  have_frame_ = false;
  frame_problem_ = why;
}

std::optional<CameraDistanceOutcome> DistanceStage::onJointState(double stamp_s, const cell_model::JointPositions& q)
{
  if (!recompute_on_joints_)
    return std::nullopt;
  CameraDistanceOutcome invalid;
  invalid.stamp_s = stamp_s;
  invalid.frame_stamp_s = frame_info_.stamp_s;
  if (!have_frame_)
  {
    invalid.reason = frame_problem_.empty() ? "no depth frame yet" : "last frame not usable: " + frame_problem_;
    return invalid;
  }
  if (stamp_s <= frame_info_.stamp_s)
    return std::nullopt;  // the frame's own result is newer
  if (stamp_s - frame_info_.stamp_s > max_frame_age_s_)
  {
    invalid.reason = "the newest depth frame is " + std::to_string(stamp_s - frame_info_.stamp_s) + " s older than the joint state";
    return invalid;
  }
  try
  {
    parts_.checkJoints(q);
    if (sameJoints(q, last_q_, parts_.requiredJoints()))
    {
      CameraDistanceOutcome out = last_;  // the robot did not move
      out.stamp_s = stamp_s;
      out.compute_s = 0.0;
      return out;
    }
    const double t0 = steadySeconds();
    const auto motion = cell_model::RobotParts::motionInCamera(frame_poses_, parts_.poses(q, frame_info_.tool), frame_info_.pose.root_T_optical);
    moveRobotPoints(intrinsics_, frame_points_, motion, moved_points_);
    CameraDistanceOutcome out = compute(moved_points_, stamp_s);
    out.compute_s = steadySeconds() - t0;
    last_q_ = q;
    last_ = out;
    return out;
  }
  catch (const std::exception& e)
  {
    invalid.reason = e.what();
    return invalid;
  }
}

// ---------------------------------------------------------------------------------------------
// CameraPipeline

namespace
{
cell_model::RobotParts partsOf(const cell_model::CellModel& model, const DepthSafetyConfig& config)
{
  return cell_model::RobotParts(model, model.subtreeLinks(config.robot_root_link), config.tools, config.tool_mount_link);
}
}  // namespace

CameraPipeline::CameraPipeline(const cell_model::CellModel& model, const DepthSafetyConfig& config, int max_width, int max_height)
  : render_(model, config, max_width, max_height), filter_config_(config.filter), distance_(partsOf(model, config), config)
{
}

CameraPipeline::FrameOutputs CameraPipeline::onFrame(const DepthView& real, double stamp_s, const PinholeIntrinsics& camera,
                                                     const CameraPose& pose)
{
  RenderInputs inputs;
  try
  {
    inputs = render_.frameInputs(stamp_s, camera, pose);
  }
  catch (const std::exception& e)
  {
    distance_.frameNotUsed(std::string("not rendered: ") + e.what());
    throw;
  }
  return onFrame(real, inputs);
}

CameraPipeline::FrameOutputs CameraPipeline::onFrame(const DepthView& real, const RenderInputs& inputs)
{
  FrameOutputs out;
  try
  {
    out.rendered = render_.render(inputs);
    out.filtered.create(real.height, real.width, cvType(real.encoding));
    out.filter_stats = filterFrame(real, out.rendered, filter_config_, depthViewOf(out.filtered));
  }
  catch (const std::exception& e)
  {
    distance_.frameNotUsed(std::string("not rendered: ") + e.what());
    throw;
  }
  const cv::Mat& filtered = out.filtered;
  out.distance = distance_.onFrame(depthViewOf(filtered), out.rendered.robot, out.rendered.labels, out.rendered.inputs);
  return out;
}

std::optional<CameraDistanceOutcome> CameraPipeline::onJointState(JointSample sample)
{
  const double stamp = sample.stamp_s;
  render_.addJointState(std::move(sample));
  return distance_.onJointState(stamp, render_.joints().newest());
}

}  // namespace depth_safety
