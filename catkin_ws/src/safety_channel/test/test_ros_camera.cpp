// The camera model a camera_info gives (safety_channel/ros_camera.h): image_geometry's reading of
// P, K where P is not given, and the camera_infos the pipeline cannot project through, refused;
// the checks behind it (cell_model/input_checks.h) and the depth input's adaptation of a driver's
// camera_info.
#include <gtest/gtest.h>

#include <string>

#include "safety_channel/ros_camera.h"

namespace
{

// The Kinect V2 depth camera of the simulated cell, as its driver would send it.
sensor_msgs::CameraInfo kinect()
{
  sensor_msgs::CameraInfo m;
  m.width = 512;
  m.height = 424;
  m.distortion_model = "plumb_bob";
  m.D.assign(5, 0.0);
  m.K = { 365.456, 0, 254.878, 0, 365.456, 205.395, 0, 0, 1 };
  m.R = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  m.P = { 365.456, 0, 254.878, 0, 0, 365.456, 205.395, 0, 0, 0, 1, 0 };
  return m;
}

bool says(const std::string& why, const std::string& text) { return why.find(text) != std::string::npos; }

}  // namespace

TEST(CameraModel, TheRectifiedImagesProjectionIsP)
{
  sensor_msgs::CameraInfo m = kinect();
  m.P = { 360.0, 0, 250.0, 0, 0, 361.0, 210.0, 0, 0, 0, 1, 0 };
  cell_model::PinholeIntrinsics k;
  ASSERT_EQ(safety_channel::cameraModelOf(m, k), "");
  EXPECT_EQ(k.width, 512);
  EXPECT_EQ(k.height, 424);
  EXPECT_EQ(k.fx, 360.0);
  EXPECT_EQ(k.fy, 361.0);
  EXPECT_EQ(k.cx, 250.0);
  EXPECT_EQ(k.cy, 210.0);
  // The renderer's camera keeps its clipping planes when given the model.
  struct Renderer : cell_model::PinholeIntrinsics
  {
    double near_m = 0.25;
  };
  const Renderer r = cell_model::withIntrinsics<Renderer>(k);
  EXPECT_EQ(r.fx, 360.0);
  EXPECT_EQ(r.near_m, 0.25);
}

TEST(CameraModel, WithoutPItIsK)
{
  sensor_msgs::CameraInfo m = kinect();
  m.P.fill(0.0);
  cell_model::PinholeIntrinsics k;
  ASSERT_EQ(safety_channel::cameraModelOf(m, k), "");
  EXPECT_EQ(k.fx, 365.456);
  EXPECT_EQ(k.fy, 365.456);
  EXPECT_EQ(k.cx, 254.878);
  EXPECT_EQ(k.cy, 205.395);
  // Nor does an empty distortion model trouble it.
  m.distortion_model.clear();
  m.D.clear();
  ASSERT_EQ(safety_channel::cameraModelOf(m, k), "");
  EXPECT_EQ(k.fx, 365.456);
}

TEST(CameraModel, WhatThePipelineCannotProjectThroughIsRefusedSayingWhy)
{
  const cell_model::PinholeIntrinsics before{ 1, 2, 3, 4, 5, 6 };
  struct Case
  {
    const char* what;
    void (*change)(sensor_msgs::CameraInfo&);
    const char* says;
  };
  const Case cases[] = {
    { "distortion", [](sensor_msgs::CameraInfo& m) { m.D[0] = 0.09; }, "non-zero distortion" },
    { "no size", [](sensor_msgs::CameraInfo& m) { m.width = 0; }, "0x424" },
    { "no focal length", [](sensor_msgs::CameraInfo& m) { m.K[0] = 0.0; }, "no focal lengths" },
    { "binning", [](sensor_msgs::CameraInfo& m) { m.binning_x = 2; }, "binning 2x0" },
    { "a region of interest", [](sensor_msgs::CameraInfo& m) { m.roi.width = 100; m.roi.height = 100; }, "region of interest" },
    { "a skewed P", [](sensor_msgs::CameraInfo& m) { m.P[5] = -1.0; }, "P has no focal lengths" },
  };
  for (const Case& c : cases)
  {
    sensor_msgs::CameraInfo m = kinect();
    c.change(m);
    cell_model::PinholeIntrinsics k = before;
    const std::string why = safety_channel::cameraModelOf(m, k);
    EXPECT_TRUE(says(why, c.says)) << c.what << ": " << why;
    EXPECT_EQ(k, before) << c.what;
  }
  // A region of interest that is the whole image is no region of interest.
  sensor_msgs::CameraInfo whole = kinect();
  whole.roi.width = 512;
  whole.roi.height = 424;
  cell_model::PinholeIntrinsics k;
  EXPECT_EQ(safety_channel::cameraModelOf(whole, k), "");
}

TEST(CameraInfoChecks, CameraInfoMustBeAUsablePinholeCamera)
{
  EXPECT_EQ(cell_model::checkCameraInfo(cell_model::cameraInfoFields(kinect())), "");
  sensor_msgs::CameraInfo m = kinect();
  m.P.fill(0.0);  // not given (the test nodes send none)
  m.D.clear();
  EXPECT_EQ(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)), "");
  m = kinect();
  m.K[0] = 0.0;
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("focal"), std::string::npos);
  m = kinect();
  m.K[4] = -365.0;
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("focal"), std::string::npos);
  m = kinect();
  m.K[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("finite"), std::string::npos);
  m = kinect();
  m.K[8] = 0.0;
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)), "");
  m = kinect();
  m.P[5] = 0.0;
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("P"), std::string::npos);
  m = kinect();
  m.P[3] = std::numeric_limits<double>::infinity();
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("P"), std::string::npos);
  m = kinect();
  m.D[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)).find("D"), std::string::npos);
  m = kinect();
  m.height = 0;
  EXPECT_NE(cell_model::checkCameraInfo(cell_model::cameraInfoFields(m)), "");
}

TEST(CameraInfoChecks, ADistortedCameraIsRefused)
{
  // A raw image's camera_info (the Kinect V2 IR lens): the pinhole projection would misplace
  // every pixel away from the centre.
  sensor_msgs::CameraInfo m = kinect();
  m.D = { 0.0905, -0.2669, 0.0, 0.0, 0.0955 };
  const std::string why = cell_model::checkCameraInfo(cell_model::cameraInfoFields(m));
  EXPECT_NE(why.find("distortion"), std::string::npos) << why;
  EXPECT_NE(why.find("rectified"), std::string::npos) << why;
}

TEST(CameraInfoChecks, DriverCameraInfoOfARectifiedInputUsesPAndNoDistortion)
{
  // kinect2_bridge sends the raw camera's D with its rectified image; the image follows P.
  sensor_msgs::CameraInfo m = kinect();
  m.D = { 0.0905, -0.2669, 0.0, 0.0, 0.0955 };
  m.P = { 360.0, 0, 250.0, 0, 0, 361.0, 210.0, 0, 0, 0, 1, 0 };
  cell_model::CameraInfoFields out;
  EXPECT_EQ(cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(m), true, out), "");
  const std::array<double, 9> expected_k{ 360.0, 0, 250.0, 0, 361.0, 210.0, 0, 0, 1 };
  EXPECT_EQ(out.K, expected_k);
  EXPECT_EQ(out.D, std::vector<double>(5, 0.0));
  EXPECT_EQ(cell_model::checkCameraInfo(out), "");
  // Not declared rectified: a distorted image, refused.
  const std::string why = cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(m), false, out);
  EXPECT_NE(why.find("distorted image"), std::string::npos) << why;
  // Rectified but no P, or P of a stereo pair's second camera: no projection to take.
  sensor_msgs::CameraInfo no_p = m;
  no_p.P.fill(0.0);
  EXPECT_NE(cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(no_p), true, out).find("no P"), std::string::npos);
  sensor_msgs::CameraInfo stereo = m;
  stereo.P[3] = -18.0;
  EXPECT_NE(cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(stereo), true, out).find("P is not"), std::string::npos);
  // No distortion: passed on as it is, rectified or not.
  for (bool rectified : { false, true })
  {
    EXPECT_EQ(cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(kinect()), rectified, out), "");
    EXPECT_EQ(out.K, cell_model::cameraInfoFields(kinect()).K);
  }
}
