// RobotRender: the virtual depth image of the robot for one camera, paired with each real frame
// (same stamp, same size), at the joint state interpolated at the frame's stamp; and the virtual
// depth image of the static cell (the background) for the same frame.
//
// Subscribes: <camera>/depth/image_raw + <camera>/depth/camera_info (same stamp), joint_states,
//             cell/io (the mounted tool); TF from the fixed frame to the camera's optical frame.
// Publishes:  <camera>/robot_depth/image (32FC1 metres, NaN where there is no robot),
//             <camera>/robot_depth/nearest (32FC1 metres, NaN where none: the nearest robot
//             surface within ~lateral_margin_px of each pixel, see nearestWithin; what the filter
//             compares with, since silhouettes jitter sideways),
//             <camera>/robot_depth/labels (16UC1: 1 + index of the robot part seen, in the order
//             RobotParts gives for the same robot_root_link and tools; 0 = none),
//             <camera>/background_depth/image (32FC1 metres, NaN where nothing: the nearest static
//             surface within ~lateral_margin_px of each pixel, see nearestWithin; rendered again
//             only when the doors, the mounted tool or the camera pose change),
//             <camera>/background_depth/exact (32FC1 metres, NaN where nothing: the static cell as
//             rendered, without the lateral spreading; only for the frames due for the calibration
//             check, every calibration/period_s of data time: the filter compares it with the
//             live frame, see calibration_check.h),
//             /diagnostics (how many frames were rendered ahead and on arrival).
// The joint positions of a frame are those of the newest joint state at or before its stamp (held,
// at most ~max_joint_extrapolation_s old).
// Rendering ahead (~render_ahead, default on): a frame's exposure is over before the frame arrives,
// and so is the joint state at its stamp. Once the joint state that fixes the joint positions at
// the next frame's expected stamp is in, the images for that stamp are rendered, off the frame's
// path. When the frame comes, they are
// published only if everything they were made from is what the frame itself gives (stamp, joint
// positions at that stamp, camera pose at that stamp, intrinsics, tool; see RenderInputs::sameAs);
// otherwise the frame is rendered as it comes. Either way the output is the same images
// (test/render_ahead.test).
// When a frame cannot be rendered (bad camera_info, no TF, no joint state near its stamp, NaN
// joint angles) nothing is published for it and a throttled error says why; the filter's health
// then goes to fault (its output goes stale), never to "no robot".
// Every input is checked first (input_checks.h): image and camera_info readable and in the
// camera's optical frame ~optical_frame, joint states with matching names and finite positions,
// cell/io with matching lists and a known tool, stamps set, not more than ~max_future_stamp_s
// ahead of the clock and (joint states) not going back. A rejected input is counted per input in
// /diagnostics with the last reason; a rejected cell/io makes the tool unknown (no frame is
// rendered until a good one). No exception leaves a callback.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "safety_channel/checked_tf_listener.h"

#include <boost/bind/bind.hpp>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include "depth_safety/calibration_check.h"
#include "depth_safety/input_checks.h"
#include "depth_safety/joint_history.h"
#include "depth_safety/robot_depth_model.h"

#include "nodelet_common.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
namespace
{

// Rejected inputs stay in the diagnostics' summary this long (steady s).
constexpr double kRecentFaultS = 1.0;

double steadyNow() { return ros::SteadyTime::now().toSec(); }

}  // namespace

class RobotRender : public nodelet::Nodelet
{
public:
  ~RobotRender() override
  {
    if (render_ahead_)
      std::fprintf(stderr, "robot render for %s: %llu frames rendered ahead, %llu on arrival\n", camera_.c_str(),
                   static_cast<unsigned long long>(frames_rendered_ahead_), static_cast<unsigned long long>(frames_rendered_on_arrival_));
  }

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string description;
    const DepthSafetyConfig config = readDepthNodeletConfig(
        pnh, getName(), config_hash_, [this](cell_model::ConfigReader& r) { readCameraKeys(r, camera_, optical_frame_); });
    fixed_frame_ = config.fixed_frame;
    max_extrapolation_s_ = config.max_joint_extrapolation_s;
    lateral_margin_px_ = config.filter.lateral_margin_px;
    render_ahead_ = config.render_ahead;
    calibration_ = config.calibration;
    const double max_future = config.max_future_stamp_s;
    frame_stamps_ = StampCheck(max_future);
    // Joint states come from several publishers (robot driver, door PLC), each with its own
    // stamps: the history orders them per joint (a joint going back starts its series afresh).
    joint_stamps_ = StampCheck(max_future);
    joints_.setMaxHold(config.joint_max_hold_s);
    io_stamps_ = StampCheck(max_future, std::numeric_limits<double>::infinity(), true);  // a state, often latched without a stamp
    tools_ = config.tools;
    faults_ = InputFaults({ kFrame, kInfo, kJoints, kIO });

    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      const auto model = cell_model::CellModel::fromString(description);
      // The link poses are the description's root's: the camera is placed in that frame too,
      // by TF (a stock support package's root is not at the cell's origin).
      root_frame_ = model.rootLink();
      model_ = std::make_unique<RobotDepthModel>(model, model.subtreeLinks(config.robot_root_link), config.tools,
                                                 config.tool_mount_link, config.padding, 1024, 1024);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    tf_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<safety_channel::CheckedTransformListener>(*tf_);
    pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/image", 5);
    labels_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/labels", 5);
    nearest_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/nearest", 5);
    background_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/background_depth/image", 5);
    exact_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/background_depth/exact", 5);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, camera_ + "/robot_depth/image", 20.0, 100.0, 0.5);
    joint_sub_ = nh.subscribe("joint_states", 400, &RobotRender::onJointState, this);
    io_sub_ = nh.subscribe("cell/io", 5, &RobotRender::onCellIO, this);
    // Frames and joint states on the one single-threaded queue, in the order they come: a frame
    // sees every joint state published before it.
    image_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    info_sub_.subscribe(nh, camera_ + "/depth/camera_info", 5);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(image_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotRender::onFrame, this, boost::placeholders::_1, boost::placeholders::_2));
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " robot render", this, &RobotRender::diagnose);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      try
      {
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        NODELET_ERROR_THROTTLE(1.0, "robot render for %s: diagnostics: %s", camera_.c_str(), e.what());
      }
      catch (...)
      {
        NODELET_ERROR_THROTTLE(1.0, "robot render for %s: diagnostics: unknown exception", camera_.c_str());
      }
    });
    NODELET_INFO("robot render for %s: %zu joints, padding %.3f m", camera_.c_str(), model_->requiredJoints().size(), config.padding.offset_m);
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    status.add("configuration hash", config_hash_);
    std::lock_guard<std::mutex> render_lock(render_mutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<std::string> recent = faults_.recent(steadyNow(), kRecentFaultS);
    std::string summary;
    for (const auto& r : recent)
      summary += (summary.empty() ? "inputs rejected: " : "; ") + r;
    if (recent.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "rendering");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    status.add("render ahead", render_ahead_ ? "true" : "false");
    status.add("frames rendered ahead", frames_rendered_ahead_);
    status.add("frames rendered on arrival", frames_rendered_on_arrival_);
    addInputFaults(status, faults_);
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const char* input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    NODELET_ERROR_THROTTLE(1.0, "robot render for %s: %s rejected: %s", camera_.c_str(), input, why.c_str());
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    try
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        std::string error = checkJointState(*msg);
        if (error.empty())
          error = joint_stamps_.check(msg->header.stamp.toSec(), ros::Time::now().toSec());
        if (!error.empty() || !addJointState(joints_, *msg, error))
        {
          reject(kJoints, error);
          return;
        }
        faults_.accept(kJoints);
      }
      if (render_ahead_)
        renderAhead();
    }
    catch (const std::exception& e)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kJoints, std::string("cannot be used: ") + e.what());
    }
    catch (...)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kJoints, "cannot be used: unknown exception");
    }
  }

  // The inputs a frame's images are made from; the images made ahead are used only for a frame
  // that gives exactly the same ones.
  struct RenderInputs
  {
    ros::Time stamp;
    depth_render::PinholeCamera camera;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    cell_model::JointPositions q;
    std::string tool;

    // Stamps are nanoseconds and a predicted one can be off by a rounding: the stamp only
    // names the frame; what the images are made from must be the same exactly.
    bool sameAs(const RenderInputs& o) const
    {
      return std::abs((stamp - o.stamp).toSec()) < 1e-4 && q == o.q && camera.width == o.camera.width &&
             camera.height == o.camera.height && camera.fx == o.camera.fx && camera.fy == o.camera.fy &&
             camera.cx == o.camera.cx && camera.cy == o.camera.cy && pose.matrix() == o.pose.matrix() && tool == o.tool;
    }
  };
  struct RenderedImages
  {
    RenderInputs inputs;
    sensor_msgs::ImagePtr robot, nearest, labels, background;  // not published yet: still ours
    cv::Mat exact_background;  // the static cell as rendered (shared with the cache, never written)
  };

  // Renders ahead for the next frame's expected stamp, once the joint state that fixes the joint
  // positions there is in (see the header comment).
  void renderAhead()
  {
    std::lock_guard<std::mutex> render_lock(render_mutex_);
    if (!last_frame_ || frame_period_s_ <= 0.0)
      return;
    RenderInputs inputs;
    inputs.stamp = last_frame_->stamp + ros::Duration(frame_period_s_);
    inputs.camera = last_camera_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const double expected = inputs.stamp.toSec();
      if (!joints_.settledAt(expected) || !io_seen_)
        return;
      try
      {
        inputs.q = joints_.heldAt(expected, max_extrapolation_s_);
      }
      catch (const std::exception&)
      {
        return;
      }
      inputs.tool = mounted_tool_;
      // The expected frame is overdue (a camera stopped or dropped frames): nothing to predict,
      // and rendering for it at every joint state would only take the GL and the workers.
      if (joints_.newestStamp() > expected + 2.0 * frame_period_s_)
        return;
    }
    try
    {
      // The camera pose at the coming stamp is not known yet: take the latest, which the frame's
      // own must then equal. Looked up before the comparison: the images made ahead stand only
      // while every input, the pose too, is the same.
      inputs.pose = tf2::transformToEigen(tf_->lookupTransform(root_frame_, last_frame_->frame_id, ros::Time(0)));
      if (ahead_ && ahead_->inputs.sameAs(inputs))
        return;
      std_msgs::Header header = *last_frame_;
      header.stamp = inputs.stamp;
      ahead_ = std::make_unique<RenderedImages>(renderImages(inputs, header));
    }
    catch (const std::exception&)
    {
      ahead_.reset();  // the frame will be rendered as it comes and say why if it cannot
    }
  }

  RenderedImages renderImages(const RenderInputs& inputs, const std_msgs::Header& header)
  {
    cv::Mat depth, labels, nearest;
    model_->render(inputs.camera, inputs.pose, inputs.q, inputs.tool, depth, &labels);
    nearestWithin(depth, lateral_margin_px_, nearest);
    const std::string key = backgroundKey(inputs.q, inputs.tool, inputs.pose, inputs.camera);
    if (key != background_key_)
    {
      cv::Mat exact;  // a new matrix: the one cached before may still be held by a RenderedImages
      model_->renderBackground(inputs.camera, inputs.pose, inputs.q, inputs.tool, exact);
      nearestWithin(exact, lateral_margin_px_, background_);
      background_exact_ = exact;
      background_key_ = key;
    }
    // New messages per output: they belong to the subscribers once published.
    return RenderedImages{ inputs,          toImage(header, depth), toImage(header, nearest), toImage(header, labels),
                           toImage(header, background_), background_exact_ };
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string problem = checkCellIO(*msg, tools_);
      if (problem.empty())
        problem = io_stamps_.check(msg->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        // The tool it names cannot be trusted, nor the one before it any longer.
        io_seen_ = false;
        reject(kIO, problem);
        return;
      }
      faults_.accept(kIO);
      mounted_tool_ = msg->mounted_tool;
      io_seen_ = true;
    }
    catch (const std::exception& e)
    {
      io_seen_ = false;
      reject(kIO, std::string("cannot be used: ") + e.what());
    }
  }

  static sensor_msgs::ImagePtr toImage(const std_msgs::Header& header, const cv::Mat& mat)
  {
    sensor_msgs::ImagePtr out(new sensor_msgs::Image);
    out->header = header;
    out->height = mat.rows;
    out->width = mat.cols;
    out->is_bigendian = 0;
    if (mat.type() == CV_32FC1)
    {
      out->encoding = "32FC1";
      out->step = out->width * 4;
      out->data.resize(static_cast<std::size_t>(out->step) * out->height);
      for (int v = 0; v < mat.rows; ++v)
      {
        float* row = reinterpret_cast<float*>(&out->data[static_cast<std::size_t>(v) * out->step]);
        const float* d = mat.ptr<float>(v);
        for (int u = 0; u < mat.cols; ++u)
          row[u] = d[u] > 0.0f ? d[u] : std::numeric_limits<float>::quiet_NaN();  // REP 118: NaN is "nothing here"
      }
    }
    else
    {
      out->encoding = "16UC1";
      out->step = out->width * 2;
      out->data.resize(static_cast<std::size_t>(out->step) * out->height);
      for (int v = 0; v < mat.rows; ++v)
        std::memcpy(&out->data[static_cast<std::size_t>(v) * out->step], mat.ptr<std::uint16_t>(v), out->step);
    }
    return out;
  }

  // The background changes only with the doors, the tool and the camera: key on those.
  std::string backgroundKey(const cell_model::JointPositions& q, const std::string& tool, const Eigen::Isometry3d& pose,
                            const depth_render::PinholeCamera& camera) const
  {
    std::string key = tool + "|" + std::to_string(camera.width) + "x" + std::to_string(camera.height) + "|" +
                      std::to_string(camera.fx) + "," + std::to_string(camera.cx) + "," + std::to_string(camera.cy);
    for (const auto& joint : model_->backgroundJoints())
    {
      const auto it = q.find(joint);
      key += "|" + std::to_string(std::lround((it == q.end() ? 0.0 : it->second) * 1000.0));  // mm or mrad
    }
    const Eigen::Matrix4d m = pose.matrix();
    for (int i = 0; i < 12; ++i)
      key += "|" + std::to_string(std::lround(m(i % 3, i / 3) * 1e4));
    return key;
  }

  // Why the pair cannot be rendered as the camera's ("" when it can), and which input is at fault.
  std::string frameProblem(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info, const char*& input)
  {
    input = kFrame;
    std::string problem = checkImage(imageLayout(image));
    if (problem.empty())
      problem = checkFrame(image.header.frame_id, optical_frame_);
    if (problem.empty())
    {
      std::lock_guard<std::mutex> lock(mutex_);
      problem = frame_stamps_.check(image.header.stamp.toSec(), ros::Time::now().toSec());
    }
    if (!problem.empty())
      return problem;
    input = kInfo;
    problem = checkCameraInfo(cameraInfoFields(info));
    if (problem.empty())
      problem = checkFrame(info.header.frame_id, optical_frame_);
    if (problem.empty() && (info.width != image.width || info.height != image.height))
      problem = "camera_info is " + std::to_string(info.width) + "x" + std::to_string(info.height) + ", the image " +
                std::to_string(image.width) + "x" + std::to_string(image.height);
    return problem;
  }

  void onFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> render_lock(render_mutex_);  // one frame at a time: the model and the background
    try
    {
      const char* input = kFrame;
      const std::string problem = frameProblem(*image, *info, input);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!problem.empty())
        {
          reject(input, problem);
          return;
        }
        faults_.accept(kFrame);
        faults_.accept(kInfo);
      }
      RenderInputs inputs;
      inputs.stamp = image->header.stamp;
      depth_render::PinholeCamera camera;
      camera.near_m = 0.2;
      camera.far_m = 12.0;
      inputs.camera = intrinsicsFrom(cameraInfoFields(*info), camera);
      inputs.pose = tf2::transformToEigen(tf_->lookupTransform(root_frame_, image->header.frame_id, image->header.stamp));
      {
        // The joint positions of the frame are those of the newest joint state at or before its
        // stamp (JointHistory::heldAt): the same whatever comes after, so that a replay gives the
        // same images.
        std::lock_guard<std::mutex> lock(mutex_);
        inputs.q = joints_.heldAt(image->header.stamp.toSec(), max_extrapolation_s_);
        if (!io_seen_)
          throw std::runtime_error("no cell/io yet: the mounted tool is unknown");
        inputs.tool = mounted_tool_;
      }
      if (last_frame_)
      {
        const double period = (image->header.stamp - last_frame_->stamp).toSec();
        if (period > 0.0 && period < 0.5)
          frame_period_s_ = period;
      }
      last_frame_ = image->header;
      last_camera_ = inputs.camera;
      std::unique_ptr<RenderedImages> ahead = std::move(ahead_);
      const bool use_ahead = ahead && ahead->inputs.sameAs(inputs);
      ++(use_ahead ? frames_rendered_ahead_ : frames_rendered_on_arrival_);
      RenderedImages images = use_ahead ? std::move(*ahead) : renderImages(inputs, image->header);
      for (const sensor_msgs::ImagePtr& m : { images.robot, images.nearest, images.labels, images.background })
        m->header = image->header;
      // The exact static cell for the calibration check, for the frames due for one.
      sensor_msgs::ImagePtr exact;
      if (calibrationDue(calibration_, last_exact_s_, image->header.stamp.toSec()) && !images.exact_background.empty())
      {
        exact = toImage(image->header, images.exact_background);
        last_exact_s_ = image->header.stamp.toSec();
      }
      // Published as the last step.
      output_diag_->tick(image->header.stamp);
      if (exact)
        exact_pub_.publish(exact);
      background_pub_.publish(images.background);
      nearest_pub_.publish(images.nearest);
      labels_pub_.publish(images.labels);
      pub_.publish(images.robot);
    }
    catch (const std::exception& e)
    {
      notRendered(image->header.stamp, e.what());
    }
    catch (...)
    {
      notRendered(image->header.stamp, "unknown exception");
    }
  }

  // A frame whose inputs passed but that could not be rendered (no TF, no joint state near its
  // stamp, no cell/io): counted with the frame's input, logged (throttled).
  void notRendered(const ros::Time& stamp, const std::string& why)
  {
    try
    {
      std::lock_guard<std::mutex> lock(mutex_);
      faults_.reject(kFrame, "not rendered: " + why, steadyNow());
    }
    catch (...)
    {
    }
    NODELET_ERROR_THROTTLE(1.0, "robot render for %s: frame %.3f not rendered: %s", camera_.c_str(), stamp.toSec(), why.c_str());
  }

  // The topics, as the input counts name them.
  static constexpr const char* kFrame = "depth/image_raw";
  static constexpr const char* kInfo = "depth/camera_info";
  static constexpr const char* kJoints = "joint_states";
  static constexpr const char* kIO = "cell/io";

  std::string camera_, fixed_frame_, optical_frame_, root_frame_;
  std::vector<std::string> tools_;
  double max_extrapolation_s_ = 0.02;
  bool render_ahead_ = true;
  // Guarded by render_mutex_: the last frame, its period and the images made ahead for the next.
  std::optional<std_msgs::Header> last_frame_;
  depth_render::PinholeCamera last_camera_{};
  double frame_period_s_ = 0.0;
  std::unique_ptr<RenderedImages> ahead_;
  std::uint64_t frames_rendered_ahead_ = 0, frames_rendered_on_arrival_ = 0;

  int lateral_margin_px_ = 4;
  std::unique_ptr<RobotDepthModel> model_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<safety_channel::CheckedTransformListener> tf_listener_;  // no /tf message can crash the manager
  ros::Publisher pub_, nearest_pub_, labels_pub_, background_pub_, exact_pub_;
  CalibrationConfig calibration_;
  double last_exact_s_ = -std::numeric_limits<double>::infinity();  // guarded by render_mutex_
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  std::string config_hash_;  // of config/depth_safety.yaml as in force (the same in every nodelet of the pipeline)
  ros::SteadyTimer diagnostics_timer_;
  cv::Mat background_, background_exact_;  // guarded by render_mutex_
  std::string background_key_;
  ros::Subscriber joint_sub_, io_sub_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  std::mutex mutex_, render_mutex_;  // render_mutex_ first when both
  // Guarded by mutex_.
  JointHistory joints_;
  std::string mounted_tool_;
  bool io_seen_ = false;
  StampCheck frame_stamps_, joint_stamps_, io_stamps_;
  InputFaults faults_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::RobotRender, nodelet::Nodelet)
