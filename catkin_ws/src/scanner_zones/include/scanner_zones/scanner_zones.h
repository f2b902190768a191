// The scanners' channel as one ROS-free object: scans of every scanner, the joint states and the
// cell state in; zone states, persons and health out (paper section 4.2). The nodelet
// (ScannerZones) is a thin layer over it.
#pragma once

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cell_model/robot_parts.h"
#include "cell_model/sensor_health.h"
#include "scanner_zones/cell_reference.h"
#include "scanner_zones/detection.h"
#include "scanner_zones/scan_points.h"
#include "scanner_zones/zones.h"

namespace scanner_zones
{

struct ScannerZonesConfig
{
  std::vector<std::string> scanners;     ///< names; their geometry comes from the sensors config
  ReferenceConfig reference;             ///< plane_height_m comes from the scanners' poses
  DetectionConfig detection;
  TrackingConfig tracking;
  cell_model::HealthConfig health;     ///< per scanner (scans and beams)
  double max_scan_skew_s = 0.05;         ///< scans of the scanners this far apart (data time) count as one pair
  double max_joint_age_s = 0.2;          ///< steady time since the last joint state before the reference is stale
  ZoneConfig zones;
  void validate() const;                 ///< throws std::invalid_argument naming the key
};

/// Parses config/scanner_zones.yaml (the text). Throws std::invalid_argument naming the key that
/// is missing, unknown or out of range.
ScannerZonesConfig parseScannerZonesConfig(const std::string& yaml_text);

struct PersonReport
{
  Track track;  ///< where and how it was last seen; unseen_s > 0: held, hidden behind something
  bool inside_cabin = false;
  bool in_protective_zone = false;
  std::vector<std::string> warning_zones;
  double robot_distance_m = 0.0;  ///< d_0: nearest point of its clusters to the robot's footprint (m)
};

struct Evaluation
{
  double stamp_s = 0.0;  ///< newest scan used (data time)
  bool ok = false;       ///< false: do not trust any of it
  std::vector<std::string> reasons;
  std::string bank;
  bool protective_intruded = false;
  std::vector<std::string> warning_zones;
  std::vector<bool> warning_intruded;
  std::vector<PersonReport> persons;
  std::size_t persons_in_cabin = 0;
  double min_robot_distance_m = -1.0;  ///< -1: nobody seen
  std::vector<Cluster> clusters;       ///< every intruder cluster (for rviz)
  std::vector<cell_model::HealthReport> health;  ///< per scanner, in config order
};

/// Not thread-safe. Times: data stamps and steady arrival/now times, seconds.
class ScannerZones
{
public:
  /// `scanners` in config order; `robot` names the robot's links and tools. Throws
  /// std::invalid_argument or cell_model::ModelError when something does not fit.
  ScannerZones(const cell_model::CellModel& model, const cell_model::RobotParts& robot, const ScannerZonesConfig& config,
               const std::vector<ScannerConfig>& scanners);
  ~ScannerZones();

  std::size_t scannerCount() const { return scanners_.size(); }
  const ScannerZonesConfig& config() const { return config_; }
  const CellReference& reference() const { return *reference_; }

  /// A scan of scanner `index`; `cell_T_scanner` empty when its pose (TF) is not known. A scan
  /// that does not match the scanner's layout, or without a pose, is a fault of that scanner.
  void onScan(std::size_t index, double stamp_s, double arrival_s, const ScanLayout& layout, const std::vector<float>& ranges,
              const std::optional<Eigen::Isometry3d>& cell_T_scanner);
  /// A scan that could not even be read (the nodelet says why).
  void onBadScan(std::size_t index, double arrival_s, const std::string& why);
  /// Joint positions (every movable joint) and the mounted tool; a problem (a joint missing, not
  /// finite) makes the reference unknown until the next good one.
  void onJoints(const cell_model::JointPositions& q, const std::string& mounted_tool, double arrival_s);
  /// A joint state that was rejected (the nodelet says why): the reference is unknown until the
  /// next good one.
  void onBadJoints(const std::string& why);
  /// The description's root in the cell frame (CellReference::setRootPose).
  void setRootPose(const Eigen::Isometry3d& cell_T_root);
  /// The doors and the working phase ("" while unknown) choose the zone bank.
  void setCellState(bool any_door_open, const std::string& phase);
  /// A cell state that was rejected (a malformed cell I/O; the nodelet says why): a fault until
  /// the next setCellState, the bank chosen before stays (so that the zones are still shown).
  void onBadCellState(const std::string& why);

  /// Everything, from the newest scans (each scanner's newest, if within max_scan_skew_s of the
  /// newest of all). Never "clear" when something is wrong: ok is false then, with the reasons.
  /// The persons are followed over the scans (PersonTracker) whenever the newest scan is new.
  Evaluation evaluate(double now_s);

private:
  struct ScannerState;
  ScannerZonesConfig config_;
  std::vector<ScannerConfig> scanners_;
  std::vector<std::unique_ptr<ScannerState>> states_;
  std::unique_ptr<CellReference> reference_;
  PersonTracker tracker_;
  double tracked_stamp_s_ = -1.0;
  std::string reference_problem_ = "no joint states yet";
  double last_joints_s_ = -1.0;
  bool any_door_open_ = false, cell_state_known_ = false;
  std::string phase_, cell_state_problem_;
};

}  // namespace scanner_zones
