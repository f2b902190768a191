// One camera's depth pipeline (paper sections 6.1-6.3), ROS-free: the virtual images of each
// frame (rendered ahead of the frame when the joint state that fixes them is in), the eq. 5
// filter, the obstacles, the robot points and the eqs. 6-9 distance, and the distance again for
// every newer joint state (the frame's robot points moved to it). One object owns what the stages
// share: the camera's intrinsics, pose and joint history of a frame travel from the render to the
// distance as one RenderInputs (the nodelets send it as cell_msgs/RenderInfo), never rebuilt.
//
// The stages are separate classes so that each nodelet of the design card wraps one of them
// (RenderStage: depth_safety/RobotRender, filterFrame: RobotFilter, DistanceStage: Distance), and
// CameraPipeline chains them in one thread (the tests' harness, the benchmarks and the combined
// depth_safety/CameraPipeline nodelet). None is thread-safe: one owner, or a lock.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "depth_safety/config.h"
#include "depth_safety/depth_distance.h"
#include "depth_safety/depth_view.h"
#include "depth_safety/joint_history.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"

namespace depth_safety
{

/// Where a camera's optical frame is: in the description root's frame (where the link poses are)
/// and in the fixed frame (where the outputs are). The same when the root is the fixed frame.
struct CameraPose
{
  Eigen::Isometry3d root_T_optical = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d fixed_T_optical = Eigen::Isometry3d::Identity();
};

/// What a frame's virtual images are made from (the frame's render info).
struct RenderInputs
{
  double stamp_s = 0.0;  ///< the frame's stamp (data time)
  PinholeIntrinsics camera;
  CameraPose pose;
  cell_model::JointPositions q;  ///< every joint at the frame's instant (JointHistory::heldAt)
  std::string tool;              ///< mounted ("" none)

  /// The same images follow: stamps within 0.1 ms (a predicted stamp can be off by a rounding;
  /// the stamp only names the frame), everything else exactly equal.
  bool sameAs(const RenderInputs& o) const;
};

/// The virtual images of one frame, aligned pixel for pixel with it: CV_32FC1 metres, 0 where
/// nothing; labels CV_16UC1, 1 + the RobotParts index of the part seen, 0 none.
struct RenderedFrame
{
  RenderInputs inputs;
  cv::Mat robot;       ///< the robot (padded)
  cv::Mat nearest;     ///< the nearest robot surface within lateral_margin_px (what the filter compares with)
  cv::Mat labels;
  cv::Mat background;  ///< the nearest static surface within lateral_margin_px (cached: never write)
  cv::Mat exact;       ///< the static cell as rendered (cached: never write)
  bool ahead = false;  ///< rendered before the frame came
};

/// Stage 1 (RobotRender): the virtual images of a camera's frames.
/// Joint positions: those of the newest joint state at or before the frame's stamp (held, at most
/// max_joint_extrapolation_s old; JointHistory::heldAt), so that a replay gives the same images.
/// Rendering ahead (config render_ahead): once the joint state that fixes the joint positions at
/// the next frame's expected stamp is in, its images are made; a frame takes them only when its
/// own inputs are the same (RenderInputs::sameAs), otherwise it is rendered as it comes: either
/// way the same images. The static cell is rendered again only when the doors, the tool, the
/// camera or its pose change.
class RenderStage
{
public:
  /// Throws cell_model errors naming a link or mesh of the description that cannot be used.
  RenderStage(const cell_model::CellModel& model, const DepthSafetyConfig& config, int max_width = 1024, int max_height = 1024);

  /// Throws std::invalid_argument when the sample is malformed (names and positions differ).
  void addJointState(JointSample sample) { joints_.add(std::move(sample)); }
  /// The mounted tool ("" none), as cell I/O says; unknown until set (no frame is rendered).
  void setTool(const std::string& tool);
  void toolUnknown() { tool_known_ = false; }

  /// The inputs of the frame stamped `stamp_s`. Throws std::runtime_error naming what is missing
  /// (joints too old or never seen, the tool unknown).
  RenderInputs frameInputs(double stamp_s, const PinholeIntrinsics& camera, const CameraPose& pose) const;
  /// The images of a frame: those made ahead when made from the same inputs, else rendered now.
  /// Notes the frame for the next one's expected stamp. Throws on a missing joint.
  RenderedFrame render(const RenderInputs& inputs);
  /// After a joint state: makes the images of the next frame expected when the joint state that
  /// fixes its joint positions is in and they are not made yet; `latest_pose` gives the camera's
  /// pose now (it is asked only then). True when it rendered. Never throws: when anything fails
  /// the frame will be rendered as it comes and say why.
  bool renderAhead(const std::function<CameraPose()>& latest_pose);

  /// Whether the frame stamped `stamp_s` is due for the calibration check (every
  /// calibration.period_s of data time); notes it when it is.
  bool calibrationDue(double stamp_s);

  const cell_model::RobotParts& parts() const { return model_.parts(); }
  /// The renderer itself (the calibration tests render the static cell with it).
  RobotDepthModel& model() { return model_; }
  const JointHistory& joints() const { return joints_; }
  std::uint64_t framesRenderedAhead() const { return frames_ahead_; }
  std::uint64_t framesRenderedOnArrival() const { return frames_on_arrival_; }
  std::uint64_t backgroundRenders() const { return background_renders_; }
  std::size_t requiredJointCount() const { return model_.requiredJoints().size(); }

private:
  RenderedFrame renderNow(const RenderInputs& inputs);
  std::string backgroundKey(const RenderInputs& inputs) const;

  RobotDepthModel model_;
  int lateral_margin_px_;
  double max_extrapolation_s_;
  bool render_ahead_;
  CalibrationConfig calibration_;
  double last_exact_s_;
  JointHistory joints_;
  std::string tool_;
  bool tool_known_ = false;
  std::optional<RenderInputs> last_frame_;
  double frame_period_s_ = 0.0;
  std::optional<RenderedFrame> ahead_;
  cv::Mat background_, exact_;
  std::string background_key_;
  std::uint64_t frames_ahead_ = 0, frames_on_arrival_ = 0, background_renders_ = 0;
};

/// Stage 2 (RobotFilter): eq. 5 on a real frame in either encoding, into `out` (the same
/// encoding and size; its own step): the robot (rendered.nearest), the static cell
/// (rendered.background) and what lies behind them at max_depth_m; what is left are obstacles.
/// Throws std::invalid_argument when the sizes or encodings differ.
RobotFilterStats filterFrame(const DepthView& real, const RenderedFrame& rendered, const RobotFilterConfig& config,
                             const MutableDepthView& out);

/// What a distance stage says for one instant.
struct CameraDistanceOutcome
{
  bool valid = false;
  std::string reason;       ///< why not valid
  DistanceResult result;    ///< valid only
  double compute_s = 0.0;   ///< steady time of the computation
  double stamp_s = 0.0;     ///< the instant it is for (the frame's or the joint state's)
  double frame_stamp_s = 0.0;
};

/// Stage 3 (Distance): per frame, the obstacles of the filtered image and the robot points of the
/// virtual image, the distance (eqs. 6-9); per newer joint state, the same obstacles against the
/// frame's robot points moved to the joint state (RobotParts::motionInCamera, moveRobotPoints),
/// so that the distance follows the robot at the joint-state rate. Nothing reads as "clear" by
/// default: without a usable frame every joint state gets an invalid outcome saying why.
class DistanceStage
{
public:
  DistanceStage(cell_model::RobotParts parts, const DepthSafetyConfig& config);

  /// A frame: `filtered` (stage 2's output), its virtual robot image and labels, and what they were
  /// rendered from. Throws std::runtime_error when the labels name no robot part or the frame's
  /// joints miss one (then call frameNotUsed).
  CameraDistanceOutcome onFrame(const DepthView& filtered, const cv::Mat& robot, const cv::Mat& labels, const RenderInputs& info);
  /// The newest frame cannot be used: the previous one must not stand in for it.
  void frameNotUsed(const std::string& why);
  /// A newer joint state, `q` every joint at its newest: nothing (at or before the frame: the
  /// frame's own result is newer; or recomputation off), or the outcome.
  std::optional<CameraDistanceOutcome> onJointState(double stamp_s, const cell_model::JointPositions& q);

  bool haveFrame() const { return have_frame_; }
  const std::string& frameProblem() const { return frame_problem_; }
  /// The frame in use (valid while haveFrame()).
  const RenderInputs& frameInfo() const { return frame_info_; }
  const ObstacleImage& obstacles() const { return obstacles_; }
  const ObstacleStats& obstacleStats() const { return obstacle_stats_; }
  const std::vector<RobotPoint>& framePoints() const { return frame_points_; }
  const cell_model::RobotParts& parts() const { return parts_; }
  const DistanceConfig& config() const { return config_; }

private:
  CameraDistanceOutcome compute(const std::vector<RobotPoint>& points, double stamp_s);

  cell_model::RobotParts parts_;
  DistanceConfig config_;
  ObstacleConfig obstacle_config_;
  double max_frame_age_s_;
  bool recompute_on_joints_;
  std::unique_ptr<FastDepthDistance> fast_;
  PinholeIntrinsics intrinsics_;
  bool have_frame_ = false;
  std::string frame_problem_;
  RenderInputs frame_info_;
  ObstacleImage obstacles_;
  ObstacleStats obstacle_stats_;
  std::vector<RobotPoint> frame_points_, moved_points_;
  std::vector<Eigen::Isometry3d> frame_poses_;
  cell_model::JointPositions last_q_;
  CameraDistanceOutcome last_;
};

/// The three stages in one thread, for one camera.
class CameraPipeline
{
public:
  CameraPipeline(const cell_model::CellModel& model, const DepthSafetyConfig& config, int max_width = 1024, int max_height = 1024);

  struct FrameOutputs
  {
    RenderedFrame rendered;
    cv::Mat filtered;  ///< the real frame's encoding (CV_16UC1 mm or CV_32FC1 m)
    RobotFilterStats filter_stats;
    CameraDistanceOutcome distance;
  };

  /// A frame: render (or take what was rendered ahead), filter, distance. Throws what the stages
  /// throw (the frame is then not used: the distance of later joint states says so).
  FrameOutputs onFrame(const DepthView& real, double stamp_s, const PinholeIntrinsics& camera, const CameraPose& pose);
  /// The same for a frame whose inputs the caller knows (a simulator's exact joint positions).
  FrameOutputs onFrame(const DepthView& real, const RenderInputs& inputs);
  /// A joint state: into the history (throws std::invalid_argument when malformed), and the
  /// distance at it. Then, off the distance's path, render().renderAhead().
  std::optional<CameraDistanceOutcome> onJointState(JointSample sample);

  RenderStage& render() { return render_; }
  DistanceStage& distance() { return distance_; }
  const RobotFilterConfig& filterConfig() const { return filter_config_; }

private:
  RenderStage render_;
  RobotFilterConfig filter_config_;
  DistanceStage distance_;
};

}  // namespace depth_safety
