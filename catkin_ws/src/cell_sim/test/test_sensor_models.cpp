// Kinect V2 and scanner models: noise statistics against the model, invalid pixels, encodings.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "cell_sim/sensor_models.h"

using namespace cell_sim;

namespace
{

const cell_model::PinholeIntrinsics kKinect{ 512, 424, 365.456, 365.456, 254.878, 205.395 };

cv::Mat plane(float z) { return cv::Mat(424, 512, CV_32FC1, cv::Scalar(z)); }

}  // namespace

TEST(FastRandom, NormalSamplesHaveUnitSpreadAndAreRepeatable)
{
  FastRandom a(42), b(42), c(43);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  bool differs = false;
  for (int i = 0; i < n; ++i)
  {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs |= x != c.normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.01);
}

TEST(KinectModel, TheSameSeedGivesTheSameFramesWhereverTheModelsAndTheirInputsLie)
{
  // Two models of one seed, their intrinsics and configurations in different places (the heap,
  // the stack): the same frames. (A compiler once seeded the stream with an address.)
  const auto heap_intrinsics = std::make_unique<cell_model::PinholeIntrinsics>(kKinect);
  const auto heap_config = std::make_unique<DepthNoiseConfig>();
  const cell_model::PinholeIntrinsics stack_intrinsics = kKinect;
  const DepthNoiseConfig stack_config;
  auto a = std::make_unique<DepthNoiseModel>(*heap_config, *heap_intrinsics, 9);
  DepthNoiseModel b(stack_config, stack_intrinsics, 9), c(stack_config, stack_intrinsics, 10);
  cv::Mat scene = plane(2.0f), oa, ob, oc;
  scene(cv::Rect(100, 100, 50, 50)).setTo(3.0f);
  a->apply(scene, oa);
  b.apply(scene, ob);
  c.apply(scene, oc);
  EXPECT_EQ(cv::countNonZero(oa != ob), 0);
  EXPECT_GT(cv::countNonZero(oa != oc), 100000) << "another seed, other noise";
}

TEST(KinectModel, AxialSigmaIsTheFankhauserModel)
{
  EXPECT_NEAR(kinectAxialSigma(1.0, 0.0), 1.3e-3, 1e-9);
  EXPECT_NEAR(kinectAxialSigma(2.0, 0.0), 1.7e-3, 1e-9);
  EXPECT_NEAR(kinectAxialSigma(4.5, 0.0), 5.325e-3, 1e-9);
  EXPECT_GT(kinectAxialSigma(2.0, 1.2), kinectAxialSigma(2.0, 0.3));
}

TEST(KinectModel, NoiseMeanAndSigmaAt1To4MetresMatchTheModel)
{
  for (const float z : { 1.0f, 2.0f, 4.0f })
  {
    DepthNoiseModel model(DepthNoiseConfig(), kKinect, 7);
    cv::Mat out;
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int frame = 0; frame < 3; ++frame)
    {
      model.apply(plane(z), out);
      // The centre of the image, where a fronto-parallel plane is seen at near-normal incidence.
      for (int v = 162; v < 262; ++v)
        for (int u = 206; u < 306; ++u)
        {
          const float d = out.at<float>(v, u);
          ASSERT_GT(d, 0.0f);
          sum += d - z;
          sum2 += (d - z) * (d - z);
          ++n;
        }
    }
    const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
    const double expected = kinectAxialSigma(z, 0.0);
    EXPECT_LT(std::abs(mean), 0.2 * expected) << "z = " << z;
    EXPECT_NEAR(sigma, expected, 0.2 * expected) << "z = " << z;
  }
}

TEST(KinectModel, OutOfRangeFlyingPixelsAndGrazingSurfacesAreInvalid)
{
  DepthNoiseModel model(DepthNoiseConfig(), kKinect, 1);
  cv::Mat out;
  model.apply(plane(0.3f), out);
  EXPECT_EQ(cv::countNonZero(out), 0) << "closer than 0.5 m";
  model.apply(plane(5.0f), out);
  EXPECT_EQ(cv::countNonZero(out), 0) << "farther than 4.5 m";
  model.apply(plane(0.0f), out);
  EXPECT_EQ(cv::countNonZero(out), 0) << "no surface";

  // A step from 1.5 m to 3 m at column 256: the pixels at the step come out invalid (flying
  // pixels), the rest is valid.
  cv::Mat step = plane(1.5f);
  step.colRange(256, 512).setTo(3.0f);
  DepthNoiseConfig no_lateral;
  no_lateral.lateral_noise_px = 0.0;
  DepthNoiseModel sharp(no_lateral, kKinect, 2);
  sharp.apply(step, out);
  for (int v = 10; v < 414; v += 50)
  {
    EXPECT_EQ(out.at<float>(v, 255), 0.0f);
    EXPECT_EQ(out.at<float>(v, 256), 0.0f);
    EXPECT_GT(out.at<float>(v, 250), 0.0f);
    EXPECT_GT(out.at<float>(v, 262), 0.0f);
  }
  // With lateral noise the invalid band around the step gets ragged, but stays near it.
  model.apply(step, out);
  int invalid_far = 0;
  for (int v = 0; v < 424; ++v)
    for (int u = 0; u < 512; ++u)
      if (out.at<float>(v, u) == 0.0f && std::abs(u - 256) > 8 && u > 1 && u < 510 && v > 1 && v < 422)
        ++invalid_far;
  EXPECT_EQ(invalid_far, 0);

  // A hand-sized object (12x12 pixels: 8 cm at 2.5 m) in front of a wall keeps most of its
  // pixels: only the discontinuity itself is dropped, not the whole jittered band.
  cv::Mat hand = plane(4.0f);
  hand(cv::Rect(250, 200, 12, 12)).setTo(2.5f);
  int hand_valid = 0;
  for (int i = 0; i < 20; ++i)
  {
    model.apply(hand, out);
    for (int v = 200; v < 212; ++v)
      for (int u = 250; u < 262; ++u)
        hand_valid += std::abs(out.at<float>(v, u) - 2.5f) < 0.05f ? 1 : 0;
  }
  EXPECT_GT(hand_valid / 20.0, 0.5 * 144) << "a small object must stay visible";

  // A plane seen at 85 degrees of incidence: z grows steeply along u.
  cv::Mat grazing(424, 512, CV_32FC1);
  for (int v = 0; v < 424; ++v)
    for (int u = 0; u < 512; ++u)
    {
      // plane through (0,0,2) tilted about the y axis so that dz/dx = tan(85 deg): z = 2 + x tan(a)
      // with x = (u - cx)/fx * z  =>  z = 2 / (1 - (u - cx)/fx * tan(a))
      const double k = (u - kKinect.cx) / kKinect.fx * std::tan(85.0 * M_PI / 180.0);
      grazing.at<float>(v, u) = k < 0.7 ? static_cast<float>(2.0 / (1.0 - k)) : 0.0f;
    }
  DepthNoiseModel g(no_lateral, kKinect, 3);
  g.apply(grazing, out);
  EXPECT_EQ(out.at<float>(212, 254), 0.0f) << "85 deg incidence is beyond 80 deg";
}

namespace
{

/// A static scene: a wall at 3.5 m, a floor rising towards the camera in the lower third, and a
/// table top at 2.2 m: discontinuities, slopes and out-of-range parts.
cv::Mat staticScene()
{
  cv::Mat scene = plane(3.5f);
  for (int v = 280; v < 424; ++v)
    scene.row(v).setTo(3.5f - 0.01f * (v - 280));
  scene(cv::Rect(300, 230, 150, 40)).setTo(2.2f);
  scene(cv::Rect(0, 0, 60, 424)).setTo(0.0f);  // nothing there (beyond the far plane)
  return scene;
}

/// The scene with a moving part: a slanted box whose depth ramps from 1.8 to 2.4 m across it.
cv::Mat withMovingPart(const cv::Mat& scene, const cv::Rect& part)
{
  cv::Mat frame = scene.clone();
  for (int v = part.y; v < part.y + part.height; ++v)
    for (int u = part.x; u < part.x + part.width; ++u)
      frame.at<float>(v, u) = 1.8f + 0.6f * static_cast<float>(u - part.x) / static_cast<float>(part.width);
  return frame;
}

}  // namespace

TEST(KinectModel, WithABackgroundTheOutputIsTheSameDrawForDraw)
{
  const cv::Mat scene = staticScene();
  DepthNoiseModel plain(DepthNoiseConfig(), kKinect, 11), cached(DepthNoiseConfig(), kKinect, 11);
  EXPECT_FALSE(cached.hasBackground());
  cached.setBackground(scene);
  EXPECT_TRUE(cached.hasBackground());
  // The part far from every edge, across the table's edge, touching the image border, the scene
  // alone (nothing changed), and the part again: the random streams must stay in step throughout.
  const std::vector<cv::Rect> parts{ cv::Rect(120, 60, 80, 70),  cv::Rect(280, 210, 90, 90), cv::Rect(440, 350, 72, 74),
                                     cv::Rect(),                 cv::Rect(50, 100, 40, 200),  cv::Rect(121, 61, 80, 70) };
  std::size_t valid = 0;
  for (const cv::Rect& part : parts)
  {
    const cv::Mat frame = part.empty() ? scene : withMovingPart(scene, part);
    cv::Mat expected, out;
    plain.apply(frame, expected);
    cached.apply(frame, out, part);
    ASSERT_EQ(out.size(), expected.size());
    EXPECT_EQ(cv::countNonZero(out != expected), 0) << "part " << part;
    valid += static_cast<std::size_t>(cv::countNonZero(expected));
  }
  EXPECT_GT(valid, parts.size() * 100000) << "most pixels are valid: the comparison covers the noise";
  // A background of another size is refused.
  EXPECT_THROW(cached.setBackground(cv::Mat(100, 100, CV_32FC1, cv::Scalar(2.0f))), std::invalid_argument);
}

TEST(KinectModel, BlindingInvalidatesTheGivenFraction)
{
  DepthNoiseModel model(DepthNoiseConfig(), kKinect, 5);
  cv::Mat depth = plane(2.0f);
  model.blind(depth, 0.4);
  const double invalid = 1.0 - static_cast<double>(cv::countNonZero(depth)) / depth.total();
  EXPECT_NEAR(invalid, 0.4, 0.01);
}

TEST(KinectModel, Rep118Encodings)
{
  cv::Mat depth = (cv::Mat_<float>(1, 3) << 0.0f, 1.2345f, 4.0f);
  cv::Mat mm, m;
  toMillimetres16(depth, mm);
  ASSERT_EQ(mm.type(), CV_16UC1);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 1), 1235);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 2), 4000);
  toMetresNaN32(depth, m);
  EXPECT_TRUE(std::isnan(m.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), 1.2345f);
}

TEST(ScannerModel, Rep117ValuesAndRangeNoise)
{
  ScanNoiseConfig config;
  FastRandom random(9);
  std::vector<float> ranges(20000, 3.0f);
  ranges[0] = std::numeric_limits<float>::infinity();  // no return
  ranges[1] = 0.01f;                                   // too close
  ranges[2] = 7.999f + 0.5f;                           // beyond range_max
  applyScanModel(config, random, ranges);
  EXPECT_TRUE(std::isinf(ranges[0]) && ranges[0] > 0);
  EXPECT_TRUE(std::isinf(ranges[1]) && ranges[1] < 0);
  EXPECT_TRUE(std::isinf(ranges[2]) && ranges[2] > 0);
  double sum = 0, sum2 = 0;
  for (std::size_t i = 3; i < ranges.size(); ++i)
  {
    sum += ranges[i] - 3.0;
    sum2 += (ranges[i] - 3.0) * (ranges[i] - 3.0);
  }
  const double n = static_cast<double>(ranges.size() - 3);
  EXPECT_NEAR(sum / n, 0.0, 0.001);
  EXPECT_NEAR(std::sqrt(sum2 / n), config.range_sigma_m, 0.1 * config.range_sigma_m);
}

TEST(SensorConfigs, RejectBadValues)
{
  DepthNoiseConfig d;
  d.max_range_m = 0.2;
  EXPECT_THROW(DepthNoiseModel(d, kKinect, 1), std::invalid_argument);
  DepthNoiseConfig e;
  e.max_incidence_deg = 95;
  EXPECT_THROW(e.validate(), std::invalid_argument);
  ScanNoiseConfig s;
  s.range_sigma_m = -1;
  EXPECT_THROW(s.validate(), std::invalid_argument);
}
