// Tests of the QA model (cell_process/qa_model.h): areal parameters against surfaces whose Sa is
// known by hand, the generator, the measurement's noise against its configured sigma, the process
// models against their documented formulas, the thresholds and the YAML checks.
#include "cell_process/qa_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>

using namespace cell_process;

namespace
{

constexpr double kPi = 3.14159265358979323846;

std::string configDir()
{
  return std::string(CELL_PROCESS_SOURCE_DIR) + "/../cell_description/config/process/";
}

std::string readText(const std::string& path)
{
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The message of the std::invalid_argument that f throws ("" and a test failure if none).
std::string errorOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const std::invalid_argument& e)
  {
    return e.what();
  }
  catch (const std::exception& e)
  {
    ADD_FAILURE() << "threw another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

/// text with `from` replaced once by `to` (the test fails if `from` is not there).
std::string replaced(const std::string& text, const std::string& from, const std::string& to)
{
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the text";
  if (at == std::string::npos)
    return text;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

HeightMap makeMap(int nx, int ny, double dx, const std::function<double(double, double)>& z)
{
  HeightMap m;
  m.nx = nx;
  m.ny = ny;
  m.dx_m = dx;
  m.z_m.resize(static_cast<std::size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      m.at(ix, iy) = z((ix + 0.5) * dx, (iy + 0.5) * dx);
  return m;
}

/// A square test part with one zone over all of it.
PartGeometry squarePart(double side_m = 0.1, int rows = 2, int cols = 2)
{
  PartGeometry g;
  g.name = "test_part";
  g.material = "steel";
  g.size_x_m = side_m;
  g.size_y_m = side_m;
  g.grid_rows = rows;
  g.grid_cols = cols;
  g.zones.push_back({"all", 0.0, 0.0, side_m, side_m});
  return g;
}

SurfaceConfig uniformSurface(double sa_um, double cell_mm = 0.5)
{
  SurfaceConfig s;
  s.initial_sa_um = sa_um;
  s.variation_rel = 0.0;
  s.cell_size_mm = cell_mm;
  s.autocorrelation_length_um = 40.0;
  return s;
}

/// A process model with literal constants (independent of the shipped file, so the hand
/// computations below stay valid whatever qa_model.yaml is tuned to).
ProcessModelConfig literalModel()
{
  ProcessModelConfig c;
  c.af.footprint_radius_mm = 12.5;
  c.af.sliding_radius_mm = 8.3;
  c.af.grades[400] = {5.0e-12, 0.28, 2.0};
  c.af.grades[1200] = {2.0e-12, 0.10, 0.8};
  c.fp.footprint_radius_mm = 2.0;
  c.fp.coherent_length_mm = 20.0;
  c.fp.standoff_decay_mm = 15.0;
  c.fp.slurry = "f1200";
  c.fp.slurries["f1200"] = {0.02, 0.025, 0.15};
  c.fp.slurries["f800"] = {0.03, 0.05, 0.25};
  return c;
}

ParameterValues afParams(double rpm = 6000, double feed = 20, double force = 20, double grade = 400, double passes = 2)
{
  return {{"spindle_speed_rpm", rpm}, {"feed_mm_s", feed}, {"contact_force_n", force}, {"abrasive_grade", grade},
          {"passes", passes}};
}

ParameterValues fpParams(double pressure = 6, double standoff = 10, double dwell = 0.5, double passes = 1)
{
  return {{"pressure_bar", pressure}, {"standoff_mm", standoff}, {"dwell_s", dwell}, {"passes", passes}};
}

double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

// ================================================================================================
// Areal parameters (ISO 25178-2) on surfaces with a known Sa
// ================================================================================================

TEST(ArealSa, TiltedPlaneHasNoRoughness)
{
  // z = 1 mm + 2 % slope along x - 1 % along y: 13 um of height change over the map, all of it
  // form. The least-squares plane is the surface itself: Sa = Sq = 0 up to rounding (~1e-19 m).
  const HeightMap m = makeMap(64, 48, 10e-6, [](double x, double y) { return 1e-3 + 0.02 * x - 0.01 * y; });
  EXPECT_LT(arealSa_um(m), 1e-6);  // 1 pm
  EXPECT_LT(arealSq_um(m), 1e-6);
}

TEST(ArealSa, CosineOverWholePeriods)
{
  // z = A cos(2 pi x / lambda), 4 whole periods of N = 32 samples at x_i = (i + 1/2) dx. Its mean
  // is 0 and it is even about the map's centre, hence orthogonal to the tilt: form removal leaves
  // it as it is. (A sine starting at x = 0 is odd about the centre: the plane would take some of
  // it away.)
  // Continuum: Sa = A * mean|cos| = 2A/pi, Sq = A/sqrt(2).
  // Sampled: the N samples of one period give |cos| = sin(pi (j + 1/2) / M) twice over j < M = N/2,
  // and sum_j sin(pi (j + 1/2) / M) = 1 / sin(pi / (2M)) (imaginary part of a geometric sum), so
  // Sa = A * 2 / (N sin(pi / N)); mean cos^2 over whole periods is exactly 1/2.
  const double A = 0.4e-6, N = 32, dx = 10e-6, lambda = N * dx;
  const HeightMap m = makeMap(128, 16, dx, [&](double x, double) { return A * std::cos(2 * kPi * x / lambda); });
  const double sa_sampled_um = 0.4 * 2.0 / (N * std::sin(kPi / N));  // = 0.25506 um
  EXPECT_NEAR(arealSa_um(m), sa_sampled_um, 1e-9);
  // Within the sampling error of the continuum value, 2A/pi = 0.254648 um: the ratio is
  // (pi/N) / sin(pi/N) ~ 1 + (pi/N)^2 / 6 = 1.0016.
  EXPECT_NEAR(arealSa_um(m), 2 * 0.4 / kPi, 0.0017 * 0.2547);
  EXPECT_NEAR(arealSq_um(m), 0.4 / std::sqrt(2.0), 1e-9);
}

TEST(ArealSa, SquareWave)
{
  // z = +-A (the sign of the same cosine): no sample on a zero crossing with N divisible by 4,
  // half the samples +A and half -A, even about the centre: the plane is z = 0 and every |z| = A,
  // so Sa = Sq = A exactly.
  const double A = 0.25e-6, dx = 5e-6, lambda = 16 * dx;
  const HeightMap m = makeMap(64, 10, dx, [&](double x, double) {
    return std::cos(2 * kPi * x / lambda) >= 0 ? A : -A;
  });
  EXPECT_NEAR(arealSa_um(m), 0.25, 1e-12);
  EXPECT_NEAR(arealSq_um(m), 0.25, 1e-12);
}

TEST(ArealSa, FormRemovalMakesPlacementIrrelevant)
{
  // The cosine of CosineOverWholePeriods on a plane 5 um up, tilted 1 mrad about y and 0.5 about x:
  // 1.3 um of tilt across the map, three times the roughness. Form removal takes all of it.
  const double A = 0.4e-6, N = 32, dx = 10e-6, lambda = N * dx;
  const auto wave = [&](double x, double) { return A * std::cos(2 * kPi * x / lambda); };
  const HeightMap flat = makeMap(128, 16, dx, wave);
  const HeightMap tilted =
      makeMap(128, 16, dx, [&](double x, double y) { return 5e-6 + 1e-3 * x + 0.5e-3 * y + wave(x, y); });
  EXPECT_NEAR(arealSa_um(tilted), arealSa_um(flat), 1e-9);
  EXPECT_NEAR(arealSq_um(tilted), arealSq_um(flat), 1e-9);
  EXPECT_NEAR(arealSa_um(tilted), 0.4 * 2.0 / (N * std::sin(kPi / N)), 1e-9);
  // The residual has zero mean and no tilt left.
  const HeightMap r = removeLeastSquaresPlane(tilted);
  double mean = 0, ux = 0;
  for (int iy = 0; iy < r.ny; ++iy)
    for (int ix = 0; ix < r.nx; ++ix)
    {
      mean += r.at(ix, iy);
      ux += (ix - 63.5) * r.at(ix, iy);
    }
  EXPECT_NEAR(mean / (128 * 16), 0.0, 1e-18);
  EXPECT_NEAR(ux / (128 * 16), 0.0, 1e-15);
}

TEST(ArealSa, WhiteGaussianSurfaceWithinStatisticalBound)
{
  // n = 256^2 independent heights N(0, sigma^2), sigma = 0.2 um. E|z| = sigma sqrt(2/pi) = 0.159577;
  // Var|z| = sigma^2 (1 - 2/pi), so the mean of n has the standard error
  // sigma sqrt(1 - 2/pi) / sqrt(n) = 0.2 * 0.60281 / 256 = 4.71e-4 um. Sq: E ~ sigma, standard error
  // sigma / sqrt(2n) = 5.5e-4 um. Removing 3 plane parameters changes them by O(sigma / n), negligible.
  // Bound: 4 standard errors.
  std::mt19937_64 gen(20200101);
  std::normal_distribution<double> normal(0.0, 0.2e-6);
  const HeightMap m = makeMap(256, 256, 1e-6, [&](double, double) { return normal(gen); });
  const ArealParameters p = arealParameters(m);
  EXPECT_NEAR(p.sa_um, 0.2 * std::sqrt(2.0 / kPi), 4 * 4.71e-4);
  EXPECT_NEAR(p.sq_um, 0.2, 4 * 5.5e-4);
}

TEST(ArealSa, RefusesMalformedMaps)
{
  HeightMap m = makeMap(4, 4, 1e-6, [](double, double) { return 0.0; });
  HeightMap bad = m;
  bad.z_m.pop_back();
  EXPECT_HAS(errorOf([&] { arealSa_um(bad); }), "15 heights for 4 x 4");
  bad = m;
  bad.dx_m = 0;
  EXPECT_HAS(errorOf([&] { arealSa_um(bad); }), "dx_m");
  bad = m;
  bad.z_m[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_HAS(errorOf([&] { arealSa_um(bad); }), "height 5 is not finite");
  bad = makeMap(1, 4, 1e-6, [](double, double) { return 0.0; });
  EXPECT_HAS(errorOf([&] { arealSa_um(bad); }), "at least 2 x 2");
}

// ================================================================================================
// The surface generator
// ================================================================================================

TEST(SurfaceGenerator, HitsTheRequestedSa)
{
  for (double sa : {0.02, 0.3, 1.2})
  {
    const HeightMap m = synthesizeSurface(128, 10e-6, sa, 40.0, 11);
    EXPECT_NEAR(arealSa_um(m), sa, 1e-9 * sa) << sa;
    // Already plane-free: form removal changes nothing.
    const HeightMap r = removeLeastSquaresPlane(m);
    for (std::size_t i = 0; i < m.z_m.size(); i += 997)
      EXPECT_NEAR(r.z_m[i], m.z_m[i], 1e-18);
  }
  const HeightMap flat = synthesizeSurface(64, 10e-6, 0.0, 40.0, 11);
  for (double z : flat.z_m)
    ASSERT_EQ(z, 0.0);
}

TEST(SurfaceGenerator, GaussianHeightsAndAutocorrelationLength)
{
  // 512 x 512 points at 10 um with Sal = 40 um (4 samples). Gaussian heights: Sq / Sa = sqrt(pi/2)
  // = 1.2533. ISO 25178-2: the autocorrelation falls to 0.2 at Sal; for this Gaussian-correlated
  // texture it is exp(-ln 5 (r / Sal)^2), so 5^(-1/4) = 0.6687 at r = Sal / 2.
  // Statistical bounds: the correlation area ~pi Sal^2 ~ 50 samples gives ~5000 independent
  // samples, standard errors ~1/sqrt(5000) = 0.014 on the autocorrelation and ~0.6 % on Sq / Sa;
  // bounds 0.05 and 2.5 %.
  const HeightMap m = synthesizeSurface(512, 10e-6, 0.5, 40.0, 3);
  const ArealParameters p = arealParameters(m);
  EXPECT_NEAR(p.sq_um / p.sa_um, std::sqrt(kPi / 2), 0.025 * 1.2533);
  const auto acf = [&](int lag_x, int lag_y) {
    double sxy = 0, sxx = 0;
    for (int iy = 0; iy + lag_y < m.ny; ++iy)
      for (int ix = 0; ix + lag_x < m.nx; ++ix)
        sxy += m.at(ix, iy) * m.at(ix + lag_x, iy + lag_y);
    for (double z : m.z_m)
      sxx += z * z;
    const double n_pairs = static_cast<double>(m.nx - lag_x) * (m.ny - lag_y);
    return (sxy / n_pairs) / (sxx / m.z_m.size());
  };
  EXPECT_NEAR(acf(4, 0), 0.2, 0.05);
  EXPECT_NEAR(acf(0, 4), 0.2, 0.05);
  EXPECT_NEAR(acf(2, 0), std::pow(5.0, -0.25), 0.05);
  // Without a correlation length: white noise, uncorrelated at one sample (standard error 1/512).
  const HeightMap white = synthesizeSurface(512, 10e-6, 0.5, 0.0, 3);
  double s1 = 0, s0 = 0;
  for (int iy = 0; iy < 512; ++iy)
    for (int ix = 0; ix + 1 < 512; ++ix)
      s1 += white.at(ix, iy) * white.at(ix + 1, iy);
  for (double z : white.z_m)
    s0 += z * z;
  EXPECT_NEAR(s1 / s0, 0.0, 0.01);
}

TEST(SurfaceGenerator, DeterministicPerSeed)
{
  const HeightMap a = synthesizeSurface(64, 10e-6, 0.3, 40.0, 42);
  const HeightMap b = synthesizeSurface(64, 10e-6, 0.3, 40.0, 42);
  const HeightMap c = synthesizeSurface(64, 10e-6, 0.3, 40.0, 43);
  EXPECT_EQ(a.z_m, b.z_m);
  EXPECT_NE(a.z_m, c.z_m);
}

// ================================================================================================
// The part's surface state
// ================================================================================================

TEST(PartSurfaceState, InitialSaWithinTheVariation)
{
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartGeometry& g = t.part("mould_insert_A").geometry;
  SurfaceConfig cfg = uniformSurface(1.1);
  cfg.variation_rel = 0.15;
  cfg.variation_length_mm = 0.0;  // cell by cell
  const PartSurface s(g, cfg, 5);
  EXPECT_EQ(s.cellCols(), 800);  // 0.4 m / 0.5 mm
  EXPECT_EQ(s.cellRows(), 600);
  // Uniform in 1.1 * [0.85, 1.15]; mean 1.1 with standard error 1.1 * 0.15 / sqrt(3) / sqrt(480000)
  // = 1.4e-4 (bound 5 of them); the extremes of 480000 draws come within 1e-3 of the ends.
  const auto stats = [](const PartSurface& p) {
    double lo = 1e9, hi = -1e9, sum = 0, step = 0;
    for (int r = 0; r < p.cellRows(); ++r)
      for (int c = 0; c < p.cellCols(); ++c)
      {
        lo = std::min(lo, p.trueSa(r, c));
        hi = std::max(hi, p.trueSa(r, c));
        sum += p.trueSa(r, c);
        if (c > 0)
          step = std::max(step, std::fabs(p.trueSa(r, c) - p.trueSa(r, c - 1)));
        if (r > 0)
          step = std::max(step, std::fabs(p.trueSa(r, c) - p.trueSa(r - 1, c)));
      }
    return std::array<double, 4>{lo, hi, sum / (double(p.cellRows()) * p.cellCols()), step};
  };
  const auto [lo, hi, mean, step] = stats(s);
  (void)step;
  EXPECT_GE(lo, 0.935);
  EXPECT_LE(hi, 1.265);
  EXPECT_LT(lo, 0.936);
  EXPECT_GT(hi, 1.264);
  EXPECT_NEAR(mean, 1.1, 5 * 1.4e-4);
  // Deterministic per seed.
  const PartSurface same(g, cfg, 5), other(g, cfg, 6);
  EXPECT_EQ(same.trueSa(123, 456), s.trueSa(123, 456));
  EXPECT_NE(other.trueSa(123, 456), s.trueSa(123, 456));
  EXPECT_THROW(s.trueSa(600, 0), std::out_of_range);

  // Smooth over 50 mm: bilinear between 9 x 7 random nodes. Still within the bounds; neighbouring
  // cells differ by at most 1.1 * 0.15 * 2 * (0.5 mm / 50 mm) = 0.0033 (a bilinear's slope is at most
  // the node range over the spacing); the 63 nodes' range covers most of [-1, 1] (a range below 1.5
  // has probability ~63 * 0.75^62 ~ 1e-6), so hi - lo > 1.1 * 0.15 * 1.5 = 0.2475; and the patches
  // differ from each other.
  cfg.variation_length_mm = 50.0;
  const PartSurface smooth(g, cfg, 5);
  const auto st = stats(smooth);  // lo, hi, mean, largest step between neighbours
  EXPECT_GE(st[0], 0.935);
  EXPECT_LE(st[1], 1.265);
  EXPECT_GT(st[1] - st[0], 0.2475);
  EXPECT_LE(st[3], 0.0033 + 1e-12);
  EXPECT_NEAR(st[2], 1.1, 0.1);
  double plo = 1e9, phi = -1e9;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 8; ++c)
    {
      plo = std::min(plo, smooth.patchTrueSa(6, 8, r, c));
      phi = std::max(phi, smooth.patchTrueSa(6, 8, r, c));
    }
  EXPECT_GT(phi - plo, 0.05);
}

TEST(PartSurfaceState, PatchTrueSaIsTheAreaWeightedMean)
{
  // 0.1 m square, 1 mm cells (100 x 100), QA grid 2 x 2 (50 mm patches). The left half of patch
  // (0, 0) (x < 25 mm) at 0.2 um, the rest at 1.0: patch (0, 0) = (0.2 + 1.0) / 2 = 0.6.
  PartSurface s(squarePart(), uniformSurface(1.0, 1.0), 1);
  for (int r = 0; r < 50; ++r)
    for (int c = 0; c < 25; ++c)
      s.setTrueSa(r, c, 0.2);
  EXPECT_NEAR(s.patchTrueSa(2, 2, 0, 0), 0.6, 1e-12);
  EXPECT_NEAR(s.patchTrueSa(2, 2, 0, 1), 1.0, 1e-12);
  EXPECT_NEAR(s.patchTrueSa(2, 2, 1, 0), 1.0, 1e-12);
  // A rectangle over half of cell (0, 24) (0.2) and half of cell (0, 25) (1.0): 0.6; over a quarter
  // of the first and half of the second: (0.25 * 0.2 + 0.5 * 1.0) / 0.75 = 0.73333.
  EXPECT_NEAR(s.meanTrueSa(0.0245, 0.0, 0.0255, 0.001), 0.6, 1e-12);
  EXPECT_NEAR(s.meanTrueSa(0.02475, 0.0, 0.0255, 0.001), 0.55 / 0.75, 1e-12);
  EXPECT_NEAR(s.meanTrueSa(0.02475, 0.0, 0.0255, 0.0005), 0.55 / 0.75, 1e-12);
  // A whole-part patch: (1/8 * 0.2 + 7/8 * 1.0) = 0.9.
  EXPECT_NEAR(s.patchTrueSa(1, 1, 0, 0), 0.9, 1e-12);
}

// ================================================================================================
// The QA head's measurement
// ================================================================================================

TEST(Measurement, NoiseFloorMatchesTheConfiguredSigma)
{
  // A perfectly flat part (Sa 0): what the head reads is its own noise, white N(0, sigma^2) on
  // 128^2 = 16384 points, plus a random tilt that form removal must take away. Expected Sa =
  // sigma sqrt(2/pi) = 3 nm * 0.79788 = 2.3937 nm; per patch standard error
  // sigma sqrt(1 - 2/pi) / 128 = 3 * 0.60281 / 128 = 0.0141 nm; bound 5 of them per patch, and for
  // the mean of the 48 patches 5 / sqrt(48) of them.
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartSurface flat(t.part("mould_insert_A").geometry, uniformSurface(0.0), 9);
  SensorConfig sensor;
  sensor.noise_sigma_nm = 3.0;
  sensor.repeatability_rel = 0.01;
  sensor.tilt_sigma_mrad = 0.5;
  const QaMeasurement m = measure(flat, sensor, 77);
  ASSERT_EQ(m.patches.size(), 48u);
  const double expected_um = 3e-3 * std::sqrt(2 / kPi), se_um = 3e-3 * std::sqrt(1 - 2 / kPi) / 128;
  double sum = 0;
  for (const auto& p : m.patches)
  {
    EXPECT_NEAR(p.sa_um, expected_um, 5 * se_um) << p.row << "," << p.col;
    sum += p.sa_um;
  }
  EXPECT_NEAR(sum / 48, expected_um, 5 * se_um / std::sqrt(48.0));
}

TEST(Measurement, RepeatabilitySpreadMatchesTheConfiguredSigma)
{
  // A patch of true Sa 0.2 um measured 200 times without height noise: Sa_k = |g_k| * 0.2 with
  // gain g_k = 1 + 0.02 N(0, 1) (the plane removal is linear, the tilt goes). So the ratios have mean
  // 1 (standard error 0.02 / sqrt(200) = 0.0014, bound 4 of them) and standard deviation 0.02 (the
  // sample standard deviation of K normal values has relative standard error 1 / sqrt(2 (K - 1))
  // = 0.050; bound 4 of them: 20 %).
  const PartSurface s(squarePart(0.1, 2, 2), uniformSurface(0.2), 4);
  SensorConfig sensor;
  sensor.noise_sigma_nm = 0.0;
  sensor.repeatability_rel = 0.02;
  sensor.tilt_sigma_mrad = 0.5;
  const int K = 200;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < K; ++k)
  {
    const double ratio = measurePatch(s, sensor, 1000 + k, 2, 2, 1, 0).sa_um / 0.2;
    sum += ratio;
    sum2 += ratio * ratio;
  }
  const double mean = sum / K, sd = std::sqrt((sum2 - K * mean * mean) / (K - 1));
  EXPECT_NEAR(mean, 1.0, 4 * 0.02 / std::sqrt(double(K)));
  EXPECT_NEAR(sd, 0.02, 4 * 0.02 / std::sqrt(2.0 * (K - 1)));
}

TEST(Measurement, NoiselessHeadReadsTheTrueSa)
{
  // No noise, no gain error, but a tilt: every patch reads its true (area-weighted) Sa.
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  SurfaceConfig cfg = uniformSurface(1.1);
  cfg.variation_rel = 0.15;
  const PartSurface s(t.part("mould_insert_A").geometry, cfg, 21);
  SensorConfig sensor;
  sensor.noise_sigma_nm = 0.0;
  sensor.repeatability_rel = 0.0;
  sensor.tilt_sigma_mrad = 1.0;
  const QaMeasurement m = measure(s, sensor, 5);
  for (const auto& p : m.patches)
    EXPECT_NEAR(p.sa_um, s.patchTrueSa(6, 8, p.row, p.col), 1e-9) << p.row << "," << p.col;
}

TEST(Measurement, DeterministicPerSeed)
{
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartSurface s(t.part("mould_insert_A").geometry, uniformSurface(0.3), 8);
  const SensorConfig sensor;  // defaults: 3 nm, 1 %, 0.5 mrad
  const QaMeasurement a = measure(s, sensor, 100), b = measure(s, sensor, 100), c = measure(s, sensor, 101);
  int differ = 0;
  for (std::size_t i = 0; i < a.patches.size(); ++i)
  {
    EXPECT_EQ(a.patches[i].sa_um, b.patches[i].sa_um);
    differ += a.patches[i].sa_um != c.patches[i].sa_um;
  }
  EXPECT_EQ(differ, 48);
  // The texture belongs to the part (seed, patch): the same for every measurement, another part's
  // differs.
  EXPECT_EQ(patchTopography(s, sensor, 6, 8, 2, 3).z_m, patchTopography(s, sensor, 6, 8, 2, 3).z_m);
  const PartSurface other(t.part("mould_insert_A").geometry, uniformSurface(0.3), 9);
  EXPECT_NE(patchTopography(s, sensor, 6, 8, 2, 3).z_m, patchTopography(other, sensor, 6, 8, 2, 3).z_m);
}

TEST(Measurement, GridLayoutAndZones)
{
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartSurface s(t.part("mould_insert_A").geometry, uniformSurface(0.3), 8);
  const SensorConfig sensor;
  const QaMeasurement m = measure(s, sensor, 1);
  EXPECT_EQ(m.rows, 6);
  EXPECT_EQ(m.cols, 8);
  EXPECT_DOUBLE_EQ(m.patch_size_m, 0.05);
  int cavity = 0, rim = 0;
  for (std::size_t i = 0; i < m.patches.size(); ++i)
  {
    const auto& p = m.patches[i];
    EXPECT_EQ(p.row, int(i) / 8);
    EXPECT_EQ(p.col, int(i) % 8);
    EXPECT_NEAR(p.x_m, (p.col + 0.5) * 0.05, 1e-12);
    EXPECT_NEAR(p.y_m, (p.row + 0.5) * 0.05, 1e-12);
    // The cavity is cols 2..5, rows 1..4 (x 0.10..0.30, y 0.05..0.25).
    const bool in_cavity = p.col >= 2 && p.col <= 5 && p.row >= 1 && p.row <= 4;
    EXPECT_EQ(p.zone, in_cavity ? "cavity" : "rim") << p.row << "," << p.col;
    cavity += p.zone == "cavity";
    rim += p.zone == "rim";
  }
  EXPECT_EQ(cavity, 16);
  EXPECT_EQ(rim, 32);
  // Another grid (a QA step's grid_rows, grid_cols): 3 x 4 patches of 0.1 m.
  const QaMeasurement coarse = measure(s, sensor, 1, 3, 4);
  EXPECT_EQ(coarse.patches.size(), 12u);
  EXPECT_DOUBLE_EQ(coarse.patch_size_m, 0.1);
  // An evaluation area (1.28 mm) larger than a patch (0.4 mm at 1000 cols) is refused.
  EXPECT_HAS(errorOf([&] { measure(s, sensor, 1, 6, 1000); }), "evaluation area");
}

// ================================================================================================
// Abrasive finishing
// ================================================================================================

TEST(AbrasiveFinishing, MatchesPrestonsLawComputedByHand)
{
  // A 0.2 x 0.1 m part in 0.5 mm cells, all at Sa 1.0; one straight stroke along x at y = 50 mm,
  // beyond both ends. P400 (k_p 5e-12 m^2/N, floor 0.28 um, decay depth 2 um), r = 12.5 mm,
  // r_s = 8.3 mm; 6000 rpm, 20 mm/s, 20 N, 2 passes.
  //   p = 20 / (pi 0.0125^2)          = 40743.7 Pa
  //   v = 2 pi 6000 / 60 * 0.0083      = 5.21504 m/s
  //   dh/dt = 5e-12 * p * v            = 1.06240e-6 m/s = 1.06240 um/s
  // A cell 0.25 mm off the line: chord 2 sqrt(12.5^2 - 0.25^2) = 24.995 mm, t = 1.24975 s,
  //   h = 1.06240 * 1.24975 * 2 = 2.65547 um, Sa = 0.28 + 0.72 exp(-1.32773) = 0.47086 um.
  PartGeometry g = squarePart();
  g.size_x_m = 0.2;
  g.grid_cols = 4;
  g.zones[0].x1_m = 0.2;
  PartSurface s(g, uniformSurface(1.0), 1);
  const ProcessModelConfig model = literalModel();
  const Toolpath path{{-0.05, 0.05}, {0.25, 0.05}};
  const ProcessOutcome out = applyAF(s, path, afParams(6000, 20, 20, 400, 2), model);

  const auto expected = [](double d_m) {
    const double pressure = 20.0 / (kPi * 0.0125 * 0.0125);
    const double speed = 2 * kPi * 6000 / 60 * 0.0083;
    const double t = 2 * std::sqrt(0.0125 * 0.0125 - d_m * d_m) / 0.020;
    const double h_um = 5e-12 * pressure * speed * t * 2 * 1e6;
    return 0.28 + (1.0 - 0.28) * std::exp(-h_um / 2.0);
  };
  const auto [row, col] = s.cellAt(0.1, 0.0502);  // centre (0.10025, 0.05025): 0.25 mm off
  EXPECT_NEAR(s.trueSa(row, col), 0.47086, 2e-5);
  EXPECT_NEAR(s.trueSa(row, col), expected(0.00025), 1e-12);
  // 10.25 mm off: chord 2 sqrt(12.5^2 - 10.25^2) = 14.309 mm.
  const auto [r2, c2] = s.cellAt(0.1, 0.0602);
  EXPECT_NEAR(s.cellCentre(r2, c2).y(), 0.06025, 1e-12);
  EXPECT_NEAR(s.trueSa(r2, c2), expected(0.01025), 1e-12);
  // 12.75 mm off: outside the footprint.
  const auto [r3, c3] = s.cellAt(0.1, 0.0627);
  EXPECT_EQ(s.trueSa(r3, c3), 1.0);
  // 50 rows (centres within 12.25 mm) of 400 cells; 0.3 m at 20 mm/s twice = 30 s.
  EXPECT_EQ(out.cells_covered, 50 * 400);
  EXPECT_NEAR(out.covered_area_m2, 0.2 * 0.025, 1e-12);
  EXPECT_NEAR(out.duration_s, 30.0, 1e-9);
  EXPECT_NEAR(out.max_removal_um, 2.65547, 1e-4);
}

TEST(AbrasiveFinishing, OnlyCoveredCellsChange)
{
  SurfaceConfig cfg = uniformSurface(1.1);
  cfg.variation_rel = 0.15;
  const PartSurface before(squarePart(0.1, 2, 2), cfg, 3);
  PartSurface after = before;
  const Toolpath path{{0.01, 0.02}, {0.09, 0.07}, {0.03, 0.09}};
  applyAF(after, path, afParams(), literalModel());
  int covered = 0, untouched = 0;
  for (int r = 0; r < after.cellRows(); ++r)
    for (int c = 0; c < after.cellCols(); ++c)
    {
      const Eigen::Vector2d p = after.cellCentre(r, c);
      const double d = std::min(distanceToSegment(p, path[0], path[1]), distanceToSegment(p, path[1], path[2]));
      if (d >= 0.0125)
      {
        ASSERT_EQ(after.trueSa(r, c), before.trueSa(r, c)) << r << "," << c;
        ++untouched;
      }
      else if (d < 0.0124)
      {
        ASSERT_LT(after.trueSa(r, c), before.trueSa(r, c)) << r << "," << c;
        ASSERT_GE(after.trueSa(r, c), 0.28);
        ++covered;
      }
    }
  EXPECT_GT(covered, 1000);
  EXPECT_GT(untouched, 1000);
  // A patch away from the path keeps its Sa; one on it falls.
  PartSurface far = before;
  applyAF(far, Toolpath{{0.0, 0.01}, {0.04, 0.01}}, afParams(), literalModel());
  EXPECT_EQ(far.patchTrueSa(2, 2, 1, 1), before.patchTrueSa(2, 2, 1, 1));
  EXPECT_LT(far.patchTrueSa(2, 2, 0, 0), before.patchTrueSa(2, 2, 0, 0));
}

namespace
{
/// Sa of the cell 3 mm off a straight AF stroke, starting from 1.0.
double afCellSa(const ParameterValues& params)
{
  PartSurface s(squarePart(), uniformSurface(1.0), 1);
  applyAF(s, Toolpath{{-0.02, 0.05}, {0.12, 0.05}}, params, literalModel());
  const auto [r, c] = s.cellAt(0.05, 0.053);
  return s.trueSa(r, c);
}
}  // namespace

TEST(AbrasiveFinishing, MonotoneInForcePassesSpeedAndFeed)
{
  double last = 2.0;
  for (double force : {2.0, 5.0, 10.0, 20.0, 40.0, 60.0})
  {
    const double sa = afCellSa(afParams(6000, 20, force, 400, 1));
    EXPECT_LT(sa, last) << force;
    EXPECT_GT(sa, 0.28);
    last = sa;
  }
  last = 2.0;
  for (double passes : {1.0, 2.0, 4.0, 8.0})
  {
    const double sa = afCellSa(afParams(6000, 20, 10, 400, passes));
    EXPECT_LT(sa, last) << passes;
    last = sa;
  }
  last = 2.0;
  for (double rpm : {1000.0, 3000.0, 6000.0, 12000.0})
  {
    const double sa = afCellSa(afParams(rpm, 20, 10, 400, 1));
    EXPECT_LT(sa, last) << rpm;
    last = sa;
  }
  last = 0.0;
  for (double feed : {5.0, 20.0, 80.0, 200.0})
  {
    const double sa = afCellSa(afParams(6000, feed, 10, 400, 1));
    EXPECT_GT(sa, last) << feed;  // faster feed, shorter dwell, less removal
    last = sa;
  }
}

TEST(AbrasiveFinishing, NeverBelowTheFloor)
{
  // As hard as the limits allow: P1200 reaches its floor, 0.10 um, and not below.
  const double sa = afCellSa(afParams(12000, 1, 60, 1200, 20));
  EXPECT_GE(sa, 0.10);
  EXPECT_NEAR(sa, 0.10, 1e-9);
  // A coarser grit on a finer surface: P400 (floor 0.28) on 0.05 um roughens it towards 0.28,
  // never past it.
  PartSurface s(squarePart(), uniformSurface(0.05), 1);
  applyAF(s, Toolpath{{-0.02, 0.05}, {0.12, 0.05}}, afParams(6000, 20, 20, 400, 1), literalModel());
  const auto [r, c] = s.cellAt(0.05, 0.05);
  EXPECT_GT(s.trueSa(r, c), 0.05);
  EXPECT_LT(s.trueSa(r, c), 0.28);
  applyAF(s, Toolpath{{-0.02, 0.05}, {0.12, 0.05}}, afParams(12000, 1, 60, 400, 20), literalModel());
  EXPECT_LE(s.trueSa(r, c), 0.28);
  EXPECT_NEAR(s.trueSa(r, c), 0.28, 1e-9);
}

TEST(AbrasiveFinishing, PassesCompose)
{
  PartSurface twice(squarePart(), uniformSurface(1.0), 1), once(squarePart(), uniformSurface(1.0), 1);
  const Toolpath path{{-0.02, 0.05}, {0.12, 0.05}};
  applyAF(twice, path, afParams(6000, 20, 20, 400, 1), literalModel());
  applyAF(twice, path, afParams(6000, 20, 20, 400, 1), literalModel());
  applyAF(once, path, afParams(6000, 20, 20, 400, 2), literalModel());
  for (int r = 0; r < once.cellRows(); r += 7)
    for (int c = 0; c < once.cellCols(); c += 7)
      ASSERT_NEAR(twice.trueSa(r, c), once.trueSa(r, c), 1e-12);
  // Two strokes with the tool lifted between them: the gap between their ends is not polished.
  PartSurface strokes(squarePart(), uniformSurface(1.0), 1);
  applyAF(strokes, std::vector<Toolpath>{{{0.0, 0.02}, {0.03, 0.02}}, {{0.07, 0.08}, {0.1, 0.08}}}, afParams(),
          literalModel());
  const auto [r, c] = strokes.cellAt(0.05, 0.05);
  EXPECT_EQ(strokes.trueSa(r, c), 1.0);
}

TEST(AbrasiveFinishing, RefusesBadParameters)
{
  PartSurface s(squarePart(), uniformSurface(1.0), 1);
  const ProcessModelConfig model = literalModel();
  const Toolpath path{{0.0, 0.05}, {0.1, 0.05}};
  ParameterValues p = afParams();
  p.erase("feed_mm_s");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, p, model); }), "'feed_mm_s': missing");
  p = afParams();
  p["contact_force"] = 10;
  EXPECT_HAS(errorOf([&] { applyAF(s, path, p, model); }), "'contact_force': unknown");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(6000, 20, 100), model); }), "'contact_force_n' = 100: outside [1, 60]");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(20000), model); }), "'spindle_speed_rpm'");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(6000, 0), model); }), "'feed_mm_s'");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(6000, 20, 20, 800), model); }),
             "'abrasive_grade' = 800: no such grade");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(6000, 20, 20, 400, 1.5), model); }),
             "'passes' = 1.5: must be a whole number");
  EXPECT_HAS(errorOf([&] { applyAF(s, path, afParams(6000, 20, 20, 400, 0), model); }), "'passes' = 0: outside");
  EXPECT_HAS(errorOf([&] { applyAF(s, Toolpath{{0.0, 0.05}}, afParams(), model); }), "needs at least 2");
  EXPECT_HAS(errorOf([&] { applyAF(s, Toolpath{{0.0, 0.05}, {std::nan(""), 0.0}}, afParams(), model); }),
             "point 1 is not finite");
  // Cells coarser than half the footprint radius: refused, naming the key.
  PartSurface coarse(squarePart(), uniformSurface(1.0, 10.0), 1);
  EXPECT_HAS(errorOf([&] { applyAF(coarse, path, afParams(), model); }), "surface.cell_size_mm");
  // Nothing changed by the refused calls.
  EXPECT_EQ(s.trueSa(100, 100), 1.0);
}

// ================================================================================================
// Fluid-jet polishing
// ================================================================================================

TEST(FluidJetPolishing, MatchesTheModelComputedByHand)
{
  // Slurry f1200: R = 0.02 um/s/bar, floor 0.025 um, decay depth 0.15 um; r = 2 mm; start 0.2 um.
  // One toolpath point at (50, 50) mm, 6 bar, standoff 10 mm (coherent: g = 1), dwell 0.5 s, 1 pass:
  //   h = 0.02 * 6 * 0.5 = 0.06 um, Sa = 0.025 + 0.175 exp(-0.4) = 0.142306 um.
  PartSurface s(squarePart(), uniformSurface(0.2), 1);
  const ProcessModelConfig model = literalModel();
  const ProcessOutcome out = applyFP(s, Toolpath{{0.05, 0.05}}, fpParams(6, 10, 0.5, 1), model);
  const auto [r, c] = s.cellAt(0.0501, 0.0501);
  EXPECT_NEAR(s.trueSa(r, c), 0.142306, 1e-6);
  EXPECT_NEAR(s.trueSa(r, c), 0.025 + 0.175 * std::exp(-0.02 * 6 * 0.5 / 0.15), 1e-12);
  // Cells whose centre lies within 2 mm: per quadrant the centres at (0.25, 0.75, 1.25, 1.75 mm)^2
  // with x^2 + y^2 < 4 mm^2: all 16 but (1.25, 1.75), (1.75, 1.25), (1.75, 1.75): 13. So 52.
  EXPECT_EQ(out.cells_covered, 52);
  EXPECT_NEAR(out.duration_s, 0.5, 1e-12);
  const auto [rf, cf] = s.cellAt(0.0501 + 0.002, 0.0501);  // centre 2.25 mm away
  EXPECT_EQ(s.trueSa(rf, cf), 0.2);
  // Standoff 35 mm: 15 mm beyond the coherent length, g = exp(-1): h = 0.06 / e = 0.0220728 um,
  // Sa = 0.025 + 0.175 exp(-0.147152) = 0.176053 um.
  PartSurface far(squarePart(), uniformSurface(0.2), 1);
  applyFP(far, Toolpath{{0.05, 0.05}}, fpParams(6, 35, 0.5, 1), model);
  EXPECT_NEAR(far.trueSa(r, c), 0.176053, 1e-6);
  // Two points 1 mm apart: a cell within both footprints dwells twice as long.
  PartSurface two(squarePart(), uniformSurface(0.2), 1);
  applyFP(two, Toolpath{{0.05, 0.05}, {0.051, 0.05}}, fpParams(6, 10, 0.5, 1), model);
  EXPECT_NEAR(two.trueSa(r, c), 0.025 + 0.175 * std::exp(-2 * 0.06 / 0.15), 1e-12);
  const auto [rl, cl] = s.cellAt(0.0485, 0.0501);  // centre (48.75, 50.25) mm: 1.27 mm from the first, 2.27 from the second
  EXPECT_NEAR(two.trueSa(rl, cl), 0.142306, 1e-6);
}

namespace
{
double fpCellSa(const ParameterValues& params, const std::string& slurry = "")
{
  PartSurface s(squarePart(), uniformSurface(0.2), 1);
  applyFP(s, Toolpath{{0.05, 0.05}}, params, literalModel(), slurry);
  const auto [r, c] = s.cellAt(0.0501, 0.0501);
  return s.trueSa(r, c);
}
}  // namespace

TEST(FluidJetPolishing, MonotoneInPressureDwellPassesAndStandoff)
{
  double last = 1.0;
  for (double bar : {1.0, 3.0, 6.0, 12.0, 25.0})
  {
    const double sa = fpCellSa(fpParams(bar, 10, 0.2, 1));
    EXPECT_LT(sa, last) << bar;
    last = sa;
  }
  last = 1.0;
  for (double dwell : {0.05, 0.1, 0.3, 1.0})
  {
    const double sa = fpCellSa(fpParams(6, 10, dwell, 1));
    EXPECT_LT(sa, last) << dwell;
    last = sa;
  }
  last = 1.0;
  for (double passes : {1.0, 2.0, 3.0})
  {
    const double sa = fpCellSa(fpParams(6, 10, 0.1, passes));
    EXPECT_LT(sa, last) << passes;
    last = sa;
  }
  // Within the coherent length the standoff does not matter; beyond it, removal falls.
  EXPECT_EQ(fpCellSa(fpParams(6, 5, 0.2, 1)), fpCellSa(fpParams(6, 20, 0.2, 1)));
  last = fpCellSa(fpParams(6, 20, 0.2, 1));
  for (double standoff : {25.0, 35.0, 60.0})
  {
    const double sa = fpCellSa(fpParams(6, standoff, 0.2, 1));
    EXPECT_GT(sa, last) << standoff;
    last = sa;
  }
  // No dwell, no removal.
  EXPECT_EQ(fpCellSa(fpParams(6, 10, 0.0, 1)), 0.2);
}

TEST(FluidJetPolishing, FloorPerSlurry)
{
  const double fine = fpCellSa(fpParams(25, 2, 60, 20));
  EXPECT_GE(fine, 0.025);
  EXPECT_NEAR(fine, 0.025, 1e-9);
  const double coarse = fpCellSa(fpParams(25, 2, 60, 20), "f800");
  EXPECT_GE(coarse, 0.05);
  EXPECT_NEAR(coarse, 0.05, 1e-9);
}

TEST(FluidJetPolishing, SamplesBringTheirOwnDwell)
{
  const ProcessModelConfig model = literalModel();
  // Samples at toolpath points, each with the program's dwell: the same as applyFP.
  const Toolpath points{{0.05, 0.05}, {0.051, 0.05}, {0.06, 0.052}};
  PartSurface by_points(squarePart(), uniformSurface(0.2), 1), by_samples(squarePart(), uniformSurface(0.2), 1);
  applyFP(by_points, points, fpParams(6, 10, 0.5, 1), model);
  std::vector<JetSample> samples;
  for (const auto& q : points)
    samples.push_back({q, 0.5});
  const ProcessOutcome out = applyFPSamples(by_samples, samples, fpParams(6, 10, 0.5, 1), model);
  EXPECT_NEAR(out.duration_s, 1.5, 1e-12);
  for (int r = 0; r < by_points.cellRows(); r += 3)
    for (int c = 0; c < by_points.cellCols(); c += 3)
      ASSERT_EQ(by_points.trueSa(r, c), by_samples.trueSa(r, c)) << r << "," << c;

  // A lance moving at 10 mm/s along y = 50 mm, sampled every controller step with the step's
  // period: the cell centred 0.25 mm off the line is under the 2 mm jet for the chord
  // 2 sqrt(2^2 - 0.25^2) = 3.9686 mm / 10 mm/s = 0.39686 s, whatever the sampling rate (within
  // one period: 2.5 % at 100 Hz, 0.25 % at 1 kHz). h = 0.02 * 6 * 0.39686 = 0.047623 um.
  const auto moving = [&](double hz) {
    PartSurface s(squarePart(), uniformSurface(0.2), 1);
    std::vector<JetSample> trace;
    for (int k = 0; k * 10e-3 / hz <= 0.1; ++k)
      trace.push_back({Eigen::Vector2d(k * 10e-3 / hz, 0.05), 1.0 / hz});
    applyFPSamples(s, trace, fpParams(6, 10, 0.5, 1), model);
    const auto [r, c] = s.cellAt(0.0501, 0.0501);
    return -0.15 * std::log((s.trueSa(r, c) - 0.025) / 0.175);  // the removed depth back from Sa
  };
  EXPECT_NEAR(moving(100), 0.047623, 0.025 * 0.047623 + 1e-9);
  EXPECT_NEAR(moving(1000), 0.047623, 0.0025 * 0.047623 + 1e-9);

  PartSurface s(squarePart(), uniformSurface(0.2), 1);
  EXPECT_HAS(errorOf([&] { applyFPSamples(s, {}, fpParams(), model); }), "FP samples: none");
  EXPECT_HAS(errorOf([&] { applyFPSamples(s, {{Eigen::Vector2d(0.05, 0.05), -1.0}}, fpParams(), model); }),
             "FP sample 0");
  EXPECT_HAS(errorOf([&] { applyFPSamples(s, {{Eigen::Vector2d(std::nan(""), 0.05), 1.0}}, fpParams(), model); }),
             "FP sample 0");
  EXPECT_HAS(errorOf([&] { applyFPSamples(s, {{Eigen::Vector2d(0.05, 0.05), 1.0}}, fpParams(30), model); }),
             "'pressure_bar'");
}

TEST(FluidJetPolishing, RefusesBadParameters)
{
  PartSurface s(squarePart(), uniformSurface(0.2), 1);
  const ProcessModelConfig model = literalModel();
  const Toolpath path{{0.05, 0.05}};
  ParameterValues p = fpParams();
  p["speed_mm_s"] = 10;
  EXPECT_HAS(errorOf([&] { applyFP(s, path, p, model); }), "'speed_mm_s': unknown");
  p = fpParams();
  p.erase("dwell_s");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, p, model); }), "'dwell_s': missing");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, fpParams(30), model); }), "'pressure_bar' = 30: outside [1, 25]");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, fpParams(6, 70), model); }), "'standoff_mm'");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, fpParams(6, 10, -1), model); }), "'dwell_s'");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, fpParams(6, 10, 1, 0), model); }), "'passes'");
  EXPECT_HAS(errorOf([&] { applyFP(s, path, fpParams(), model, "ceria"); }), "slurry 'ceria'");
  EXPECT_HAS(errorOf([&] { applyFP(s, Toolpath{}, fpParams(), model); }), "needs at least 1");
  EXPECT_EQ(s.trueSa(100, 100), 0.2);
}

// ================================================================================================
// Thresholds and verdicts
// ================================================================================================

TEST(Thresholds, BandEdges)
{
  // Go at or below the go limit, Warn above it up to and including the warn limit, NoGo above.
  EXPECT_EQ(judge(0.0, 0.05, 0.08), Verdict::Go);
  EXPECT_EQ(judge(0.05, 0.05, 0.08), Verdict::Go);
  EXPECT_EQ(judge(std::nextafter(0.05, 1.0), 0.05, 0.08), Verdict::Warn);
  EXPECT_EQ(judge(0.08, 0.05, 0.08), Verdict::Warn);
  EXPECT_EQ(judge(std::nextafter(0.08, 1.0), 0.05, 0.08), Verdict::NoGo);
  EXPECT_EQ(judge(std::numeric_limits<double>::quiet_NaN(), 0.05, 0.08), Verdict::NoGo);
  EXPECT_EQ(worse(Verdict::Go, Verdict::Warn), Verdict::Warn);
  EXPECT_EQ(worse(Verdict::NoGo, Verdict::Warn), Verdict::NoGo);
  EXPECT_EQ(worse(Verdict::Go, Verdict::Go), Verdict::Go);
}

TEST(Thresholds, ZoneVerdictFromMeanAndWorstPatch)
{
  const ZoneBands b{0.05, 0.08, 0.12};
  EXPECT_EQ(judgeZone(0.05, 0.08, b), Verdict::Go);     // mean at target, worst at warn
  EXPECT_EQ(judgeZone(0.05, 0.081, b), Verdict::Warn);  // a patch in the worst-patch warn band
  EXPECT_EQ(judgeZone(0.051, 0.06, b), Verdict::Warn);  // mean in its warn band
  EXPECT_EQ(judgeZone(0.05, 0.12, b), Verdict::Warn);
  EXPECT_EQ(judgeZone(0.05, 0.121, b), Verdict::NoGo);  // one patch beyond fail
  EXPECT_EQ(judgeZone(0.081, 0.09, b), Verdict::NoGo);  // mean beyond warn

  // The shipped part, measured values set by hand: cavity patches 0.04 except one at 0.10
  // (mean (15 * 0.04 + 0.10) / 16 = 0.04375 <= 0.05, worst 0.10 in (0.08, 0.12]: Warn); rim all 0.2
  // (mean 0.2 in (0.15, 0.25]: Warn; worst 0.2 <= 0.25).
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartSurface s(t.part("mould_insert_A").geometry, uniformSurface(0.3), 8);
  SensorConfig sensor;
  sensor.points_per_side = 8;  // quick: the values are overwritten
  QaMeasurement m = measure(s, sensor, 1);
  bool first = true;
  for (auto& p : m.patches)
  {
    if (p.zone == "cavity")
    {
      p.sa_um = first ? 0.10 : 0.04;
      first = false;
    }
    else
      p.sa_um = 0.2;
  }
  std::vector<ZoneVerdict> v = judgeMeasurement(m, t, "mould_insert_A");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].zone, "cavity");
  EXPECT_EQ(v[0].patches, 16);
  EXPECT_NEAR(v[0].mean_sa_um, 0.04375, 1e-12);
  EXPECT_NEAR(v[0].max_sa_um, 0.10, 1e-12);
  EXPECT_EQ(v[0].verdict, Verdict::Warn);
  EXPECT_EQ(v[1].zone, "rim");
  EXPECT_EQ(v[1].patches, 32);
  EXPECT_EQ(v[1].verdict, Verdict::Warn);
  EXPECT_EQ(overallVerdict(v), Verdict::Warn);
  for (auto& p : m.patches)
    if (p.zone == "rim")
      p.sa_um = 0.1;
  v = judgeMeasurement(m, t, "mould_insert_A");
  EXPECT_EQ(v[1].verdict, Verdict::Go);
  // Per patch: the cavity's 0.10 is over its warn limit 0.08 (no-go), its 0.04 go; the rim's 0.1 go.
  {
    const std::vector<Verdict> pv = judgePatches(m, t.part("mould_insert_A"));
    ASSERT_EQ(pv.size(), m.patches.size());
    int go = 0, nogo = 0;
    for (std::size_t i = 0; i < pv.size(); ++i)
    {
      go += pv[i] == Verdict::Go;
      nogo += pv[i] == Verdict::NoGo;
      if (m.patches[i].zone == "cavity" && m.patches[i].sa_um == 0.10)
        EXPECT_EQ(pv[i], Verdict::NoGo);
    }
    EXPECT_EQ(go, 47);
    EXPECT_EQ(nogo, 1);
    QaMeasurement warn = m;
    for (auto& p : warn.patches)
      p.sa_um = p.zone == "rim" ? 0.2 : 0.04;  // rim: over its target 0.15, within warn 0.25
    int warns = 0;
    for (const Verdict x : judgePatches(warn, t.part("mould_insert_A")))
      warns += x == Verdict::Warn;
    EXPECT_EQ(warns, 32);
    warn.patches[0].zone = "nowhere";
    EXPECT_EQ(judgePatches(warn, t.part("mould_insert_A"))[0], Verdict::NoGo);
  }
  m.patches[0].sa_um = 0.41;  // a rim patch beyond its fail limit
  v = judgeMeasurement(m, t, "mould_insert_A");
  EXPECT_EQ(v[1].verdict, Verdict::NoGo);
  EXPECT_EQ(overallVerdict(v), Verdict::NoGo);
  // A zone with no patch measured (a 1 x 1 grid: its centre is in the cavity): the rim is NoGo.
  const QaMeasurement one = measure(s, sensor, 1, 1, 1);
  v = judgeMeasurement(one, t, "mould_insert_A");
  EXPECT_EQ(v[1].patches, 0);
  EXPECT_TRUE(std::isnan(v[1].mean_sa_um));
  EXPECT_EQ(v[1].verdict, Verdict::NoGo);
  EXPECT_EQ(overallVerdict({}), Verdict::NoGo);
}

TEST(Thresholds, ShippedPartLoads)
{
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartThresholds& p = t.part("mould_insert_A");
  EXPECT_EQ(p.geometry.material, "steel");
  EXPECT_DOUBLE_EQ(p.geometry.size_x_m, 0.4);
  EXPECT_DOUBLE_EQ(p.geometry.size_y_m, 0.3);
  EXPECT_EQ(p.geometry.grid_rows, 6);
  EXPECT_EQ(p.geometry.grid_cols, 8);
  ASSERT_EQ(p.geometry.zones.size(), 2u);
  EXPECT_EQ(p.geometry.zones[0].name, "cavity");
  EXPECT_EQ(p.geometry.zones[1].name, "rim");
  EXPECT_DOUBLE_EQ(p.bands.at("cavity").target_sa_um, 0.05);
  EXPECT_EQ(p.geometry.zoneAt(0.2, 0.15), "cavity");
  EXPECT_EQ(p.geometry.zoneAt(0.1, 0.05), "cavity");  // edges belong
  EXPECT_EQ(p.geometry.zoneAt(0.02, 0.15), "rim");
  EXPECT_EQ(p.geometry.zoneAt(0.5, 0.15), "");
  EXPECT_HAS(errorOf([&] { t.part("nope"); }), "part 'nope': not in the thresholds (mould_insert_A)");
}

TEST(Thresholds, StepTargetAndQaParameters)
{
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  const PartThresholds p = withTarget(t.part("mould_insert_A"), 0.3);
  // cavity 0.05 / 0.08 / 0.12 scaled by 6; rim 0.15 / 0.25 / 0.40 by 2.
  EXPECT_NEAR(p.bands.at("cavity").target_sa_um, 0.3, 1e-12);
  EXPECT_NEAR(p.bands.at("cavity").warn_sa_um, 0.48, 1e-12);
  EXPECT_NEAR(p.bands.at("cavity").fail_sa_um, 0.72, 1e-12);
  EXPECT_NEAR(p.bands.at("rim").warn_sa_um, 0.5, 1e-12);
  EXPECT_NEAR(p.bands.at("rim").fail_sa_um, 0.8, 1e-12);
  EXPECT_HAS(errorOf([&] { withTarget(t.part("mould_insert_A"), 0.0); }), "target_sa_um");

  const PartGeometry& g = t.part("mould_insert_A").geometry;
  QaStepSettings q = parseQaParameters({}, g);
  EXPECT_EQ(q.rows, 6);
  EXPECT_EQ(q.cols, 8);
  EXPECT_FALSE(q.target_sa_um.has_value());
  q = parseQaParameters({{"grid_rows", 3}, {"grid_cols", 4}, {"target_sa_um", 0.3}}, g);
  EXPECT_EQ(q.rows, 3);
  EXPECT_EQ(q.cols, 4);
  EXPECT_DOUBLE_EQ(*q.target_sa_um, 0.3);
  EXPECT_HAS(errorOf([&] { parseQaParameters({{"grid", 3}}, g); }), "'grid': unknown");
  EXPECT_HAS(errorOf([&] { parseQaParameters({{"grid_rows", 0}}, g); }), "'grid_rows'");
  EXPECT_HAS(errorOf([&] { parseQaParameters({{"grid_cols", 2.5}}, g); }), "'grid_cols'");
  EXPECT_HAS(errorOf([&] { parseQaParameters({{"target_sa_um", -1}}, g); }), "'target_sa_um'");
}

namespace
{
const char* kThresholds = R"(parts:
  p:
    material: steel
    size_m: [0.2, 0.1]
    grid: {rows: 2, cols: 4}
    zones:
      - {name: centre, rect_m: [0.05, 0.0, 0.15, 0.1], target_sa_um: 0.05, warn_sa_um: 0.08, fail_sa_um: 0.12}
      - {name: edge, rect_m: [0.0, 0.0, 0.2, 0.1], target_sa_um: 0.1, warn_sa_um: 0.2, fail_sa_um: 0.3}
)";
}  // namespace

TEST(Thresholds, YamlErrorsNameTheKey)
{
  const std::string base = kThresholds;
  ASSERT_EQ(parseThresholds(base).part("p").geometry.zones.size(), 2u);
  const auto error = [](const std::string& text) { return errorOf([&] { parseThresholds(text, "t.yaml"); }); };
  EXPECT_HAS(error(replaced(base, "material: steel", "material: steel\n    colour: red")),
             "t.yaml: parts.p.colour: unknown key");
  EXPECT_HAS(error(replaced(base, "target_sa_um: 0.05", "target: 0.05")), "parts.p.zones[0].target: unknown key");
  EXPECT_HAS(error(replaced(base, "target_sa_um: 0.05", "target_sa_um: -0.05")),
             "parts.p.zones.centre.target_sa_um: must be in (0, 100]");
  EXPECT_HAS(error(replaced(base, "warn_sa_um: 0.08", "warn_sa_um: 0.04")),
             "parts.p.zones.centre.warn_sa_um: must be >= target_sa_um");
  EXPECT_HAS(error(replaced(base, "fail_sa_um: 0.12", "fail_sa_um: 0.07")), "parts.p.zones.centre.fail_sa_um");
  EXPECT_HAS(error(replaced(base, ", fail_sa_um: 0.3", "")), "parts.p.zones[1].fail_sa_um: missing");
  EXPECT_HAS(error(replaced(base, "name: edge", "name: centre")), "parts.p.zones.centre: zone defined twice");
  // The edge zone shrunk to the right half: the left patches are in no zone.
  EXPECT_HAS(error(replaced(base, "rect_m: [0.0, 0.0, 0.2, 0.1]", "rect_m: [0.1, 0.0, 0.2, 0.1]")),
             "parts.p.zones: missing zone for patch (0, 0)");
  EXPECT_HAS(error(replaced(base, "rect_m: [0.0, 0.0, 0.2, 0.1]", "rect_m: [0.0, 0.0, 0.3, 0.1]")),
             "parts.p.zones.edge.rect_m: outside the part");
  EXPECT_HAS(error(replaced(base, "rect_m: [0.0, 0.0, 0.2, 0.1]", "rect_m: [0.0, 0.0, 0.2]")),
             "parts.p.zones[1].rect_m: must be a list of 4 numbers");
  EXPECT_HAS(error(replaced(base, "rows: 2", "rows: 0")), "parts.p.grid.rows: must be in 1..1000");
  EXPECT_HAS(error(replaced(base, "size_m: [0.2, 0.1]", "size_m: [0.2, x]")), "parts.p.size_m[1]: must be a number");
  EXPECT_HAS(error(replaced(base, "    material: steel\n", "")), "parts.p.material: missing");
  EXPECT_HAS(error(replaced(base, "material: steel", "material: steel\n    material: iron")),
             "parts.p.material: key given twice");
  EXPECT_HAS(error("parts: {p: [1, 2"), "t.yaml: not valid YAML");
  EXPECT_HAS(error("partz: {}"), "t.yaml: partz: unknown key");
}

TEST(Thresholds, JudgeMeasurementRefusesWhatItCannotJudge)
{
  const Thresholds t = parseThresholds(kThresholds);
  QaMeasurement m;
  m.rows = 1;
  m.cols = 1;
  m.patches.push_back(QaPatchResult{0, 0, 0.1, 0.05, 0.04, "centre"});
  EXPECT_EQ(judgeMeasurement(m, t, "p")[0].verdict, Verdict::Go);
  EXPECT_HAS(errorOf([&] { judgeMeasurement(m, t, "q"); }), "part 'q'");
  m.patches[0].zone = "";
  EXPECT_HAS(errorOf([&] { judgeMeasurement(m, t, "p"); }), "patch (0, 0) at (0.1, 0.05) m is in no zone");
  m.patches[0].zone = "other";
  EXPECT_HAS(errorOf([&] { judgeMeasurement(m, t, "p"); }), "zone 'other' is not a zone of part 'p'");
  m.patches[0].zone = "centre";
  m.patches[0].sa_um = std::numeric_limits<double>::infinity();
  EXPECT_HAS(errorOf([&] { judgeMeasurement(m, t, "p"); }), "Sa is not finite");
}

// ================================================================================================
// qa_model.yaml
// ================================================================================================

TEST(QaModelConfig, ShippedConfigIsPlausible)
{
  const QaModelConfig c = loadQaModelConfig(configDir() + "qa_model.yaml");
  // The figures of the trade the model is set up for (see the file's header).
  EXPECT_GE(c.surface.initial_sa_um, 0.8);
  EXPECT_LE(c.surface.initial_sa_um, 1.5);
  EXPECT_GE(c.sensor.noise_sigma_nm, 1.0);
  EXPECT_LE(c.sensor.noise_sigma_nm, 10.0);
  for (int grade : {240, 400, 800, 1200})
    ASSERT_TRUE(c.process.af.grades.count(grade)) << grade;
  for (int grade : {400, 800, 1200})
  {
    EXPECT_GE(c.process.af.grades.at(grade).floor_sa_um, 0.1) << grade;
    EXPECT_LE(c.process.af.grades.at(grade).floor_sa_um, 0.3) << grade;
  }
  double last = 1e9;
  for (const auto& [grade, g] : c.process.af.grades)
  {
    EXPECT_LT(g.floor_sa_um, last) << grade;  // finer grit, finer floor
    last = g.floor_sa_um;
  }
  for (const auto& [name, s] : c.process.fp.slurries)
  {
    EXPECT_GE(s.floor_sa_um, 0.02) << name;
    EXPECT_LE(s.floor_sa_um, 0.08) << name;
  }
  EXPECT_TRUE(c.process.fp.slurries.count(c.process.fp.slurry));
}

TEST(QaModelConfig, YamlErrorsNameTheKey)
{
  const std::string base = readText(configDir() + "qa_model.yaml");
  ASSERT_FALSE(base.empty());
  const auto error = [](const std::string& text) { return errorOf([&] { parseQaModelConfig(text, "m.yaml"); }); };
  EXPECT_HAS(error(replaced(base, "surface:\n", "surface:\n  bogus_key: 1\n")),
             "m.yaml: surface.bogus_key: unknown key (allowed here: initial_sa_um");
  EXPECT_HAS(error(replaced(base, "noise_sigma_nm: 3.0", "noise_sigma_nm: -1")),
             "m.yaml: sensor.noise_sigma_nm: must be in [0, 1000], got -1");
  EXPECT_HAS(error(replaced(base, "  tilt_sigma_mrad: 0.5", "")), "m.yaml: sensor.tilt_sigma_mrad: missing");
  EXPECT_HAS(error(replaced(base, "points_per_side: 128", "points_per_side: 100.5")),
             "sensor.points_per_side: must be a whole number");
  EXPECT_HAS(error(replaced(base, "    400:", "    P400:")), "af.grades.P400: a grade is a FEPA P-grade number");
  EXPECT_HAS(error(replaced(base, "floor_sa_um: 0.28", "floor_sa_um: 0")), "af.grades.400.floor_sa_um: must be in (0");
  EXPECT_HAS(error(replaced(base, "decay_depth_um: 2.0}", "decay_depth_um: 2.0, extra: 1}")),
             "af.grades.400.extra: unknown key");
  EXPECT_HAS(error(replaced(base, "feed_mm_s: [1, 200]", "feed_mm_s: [10, 5]")), "af.limits.feed_mm_s: [min, max]");
  EXPECT_HAS(error(replaced(base, "slurry: al2o3_f1200", "slurry: ceria")), "fp.slurry: 'ceria' is not one of");
  EXPECT_HAS(error(replaced(base, "coherent_length_mm: 20.0", "coherent_length_mm: -5")), "fp.coherent_length_mm");
  EXPECT_HAS(error(replaced(base, "cell_size_mm: 0.5", "cell_size_mm: 13")),
             "surface.cell_size_mm: must be at most half the smaller footprint radius");
  EXPECT_HAS(error(replaced(base, "variation_rel: 0.15", "variation_rel: 0.95")), "surface.variation_rel");
  EXPECT_HAS(error(replaced(base, "repeatability_rel: 0.01", "repeatability_rel: .nan")),
             "sensor.repeatability_rel: must be finite");
  EXPECT_HAS(errorOf([] { loadQaModelConfig("/nonexistent/qa_model.yaml"); }), "cannot be read");
}

// ================================================================================================
// The whole chain with the shipped data
// ================================================================================================

namespace
{
/// A zig-zag raster over [x0, x1] x [y0, y1] with lines along x, stepover apart, as one stroke.
Toolpath raster(double x0, double x1, double y0, double y1, double stepover)
{
  Toolpath path;
  bool forward = true;
  for (double y = y0; y <= y1 + 1e-12; y += stepover, forward = !forward)
  {
    path.emplace_back(forward ? x0 : x1, y);
    path.emplace_back(forward ? x1 : x0, y);
  }
  return path;
}

double zoneMean(const QaMeasurement& m, const std::string& zone)
{
  double sum = 0;
  int n = 0;
  for (const auto& p : m.patches)
    if (p.zone == zone)
    {
      sum += p.sa_um;
      ++n;
    }
  return sum / n;
}
}  // namespace

TEST(EndToEnd, ShippedModelGivesTheFiguresOfTheTrade)
{
  const QaModelConfig c = loadQaModelConfig(configDir() + "qa_model.yaml");
  const Thresholds t = loadThresholds(configDir() + "thresholds.yaml");
  PartSurface part(t.part("mould_insert_A").geometry, c.surface, 2020);

  // Ground part: Sa ~1.1, no-go.
  QaMeasurement m = measure(part, c.sensor, 1);
  EXPECT_NEAR(zoneMean(m, "cavity"), 1.1, 0.1);
  EXPECT_EQ(overallVerdict(judgeMeasurement(m, t, "mould_insert_A")), Verdict::NoGo);

  // AF over the whole part, P400, P800, P1200, 3 passes each: 0.1..0.3 um.
  const Toolpath af_path = raster(-0.02, 0.42, -0.005, 0.305, 0.010);
  for (double grade : {400.0, 800.0, 1200.0})
  {
    const ProcessOutcome out = applyAF(part, af_path, afParams(6000, 20, 20, grade, 3), c.process);
    EXPECT_GT(out.cells_covered, 0.99 * part.cellRows() * part.cellCols());
  }
  // The true patch Sa in 0.1..0.3; the measured within 5 repeatability sigmas (1 %) of it.
  m = measure(part, c.sensor, 2);
  for (const auto& p : m.patches)
  {
    const double truth = part.patchTrueSa(6, 8, p.row, p.col);
    EXPECT_GE(truth, 0.1) << p.row << "," << p.col;
    EXPECT_LE(truth, 0.3) << p.row << "," << p.col;
    EXPECT_NEAR(p.sa_um, truth, 5 * c.sensor.repeatability_rel * truth) << p.row << "," << p.col;
  }
  auto v = judgeMeasurement(m, t, "mould_insert_A");
  EXPECT_EQ(v[0].verdict, Verdict::NoGo);  // cavity: not yet
  EXPECT_EQ(v[1].verdict, Verdict::Go);    // rim: done

  // FP over the cavity, points 1 mm apart, 0.1 s each, 6 bar at 10 mm, 2 passes: 0.02..0.08 um, go.
  std::vector<Toolpath> fp_points(200);
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 200; ++i)
      fp_points[j].emplace_back(0.1005 + 0.001 * i, 0.0505 + 0.001 * j);
  const ProcessOutcome fp = applyFP(part, fp_points, fpParams(6, 10, 0.1, 2), c.process);
  EXPECT_NEAR(fp.duration_s, 200 * 200 * 0.1 * 2, 1e-6);
  m = measure(part, c.sensor, 3);
  for (const auto& p : m.patches)
    if (p.zone == "cavity")
    {
      const double truth = part.patchTrueSa(6, 8, p.row, p.col);
      EXPECT_GE(truth, 0.02) << p.row << "," << p.col;
      EXPECT_LE(truth, 0.08) << p.row << "," << p.col;
      EXPECT_NEAR(p.sa_um, truth, 5 * c.sensor.repeatability_rel * truth + 0.001) << p.row << "," << p.col;
    }
  v = judgeMeasurement(m, t, "mould_insert_A");
  EXPECT_EQ(v[0].verdict, Verdict::Go) << v[0].mean_sa_um << " " << v[0].max_sa_um;
  EXPECT_EQ(overallVerdict(v), Verdict::Go);
}
