// The parts of the motion-metric chain: the Kalman/RTS smoother, the local-cubic derivatives,
// convex hulls, the correlation and the speed pairing, the live analyser.
#include <gtest/gtest.h>

#include <cmath>

#include "media/error.h"
#include "tests/tracking/motion_test_tracks.h"
#include "tracking/motion/motion_analyzer.h"
#include "tracking/motion/motion_filter.h"
#include "tracking/motion/motion_hull.h"

namespace lapar {
namespace {

TEST(MotionFilter, RtsSmoothingRemovesMostJitter) {
  cv::RNG rng(3);
  std::vector<double> t;
  std::vector<cv::Point3d> z, truth;
  for (int i = 0; i < 600; ++i) {
    t.push_back(i / 60.0);
    truth.emplace_back(20 * std::sin(t.back()), 10 * std::cos(0.7 * t.back()), 3 * t.back());
    z.push_back(truth.back() + cv::Point3d(rng.gaussian(0.7), rng.gaussian(0.7), rng.gaussian(0.7)));
  }
  const auto smoothed = smoothSegment(t, z, 0.1, 0.49);
  KalmanCv forward(0.1, 0.49);
  forward.reset(z[0]);
  double raw = 0, rts = 0, fwd = 0;
  for (size_t i = 1; i < z.size(); ++i) {
    const cv::Point3d f = forward.update(t[i] - t[i - 1], z[i]);
    raw += cv::norm(z[i] - truth[i]);
    rts += cv::norm(smoothed[i] - truth[i]);
    fwd += cv::norm(f - truth[i]);
  }
  EXPECT_LT(rts, 0.5 * raw);
  EXPECT_LT(rts, fwd);  // the backward pass helps
  EXPECT_LT(fwd, raw);
}

TEST(MotionDerivatives, ExactOnACubicWithIrregularTimes) {
  const auto f = [](double t) { return cv::Point3d(1 + 2 * t - 3 * t * t + 0.5 * t * t * t, 4 * t, -t * t); };
  DerivativeWindow window(0.2);
  std::vector<MotionSample> out;
  cv::RNG rng(5);
  double t = 0;
  for (int i = 0; i < 200; ++i, t += rng.uniform(0.01, 0.04)) window.push(t, f(t), 0, out);
  window.finish(out);
  ASSERT_EQ(out.size(), 200u);
  for (const MotionSample& s : out) {
    ASSERT_TRUE(s.has_derivatives);
    const double u = s.t_s;
    EXPECT_NEAR(s.v.x, 2 - 6 * u + 1.5 * u * u, 1e-6);
    EXPECT_NEAR(s.a.x, -6 + 3 * u, 1e-6);
    EXPECT_NEAR(s.j.x, 3, 1e-5);
    EXPECT_NEAR(s.v.y, 4, 1e-6);
    EXPECT_NEAR(s.a.z, -2, 1e-6);
  }
}

TEST(MotionDerivatives, ShortSegmentsHaveNoDerivatives) {
  DerivativeWindow window(0.2);
  std::vector<MotionSample> out;
  for (int i = 0; i < 3; ++i) window.push(i * 0.02, {double(i), 0, 0}, 7, out);
  EXPECT_TRUE(out.empty());  // waiting for the window to fill
  window.finish(out);
  ASSERT_EQ(out.size(), 3u);
  for (const MotionSample& s : out) {
    EXPECT_FALSE(s.has_derivatives);
    EXPECT_EQ(s.segment, 7);
  }
}

TEST(MotionHull, VolumesAndAreas) {
  std::vector<cv::Point3d> cube;
  cv::RNG rng(2);
  for (int i = 0; i < 5000; ++i)
    cube.emplace_back(rng.uniform(0.0, 2.0), rng.uniform(0.0, 3.0), rng.uniform(0.0, 4.0));
  for (int c = 0; c < 8; ++c) cube.emplace_back(2.0 * (c & 1), 3.0 * ((c >> 1) & 1), 4.0 * (c >> 2));
  EXPECT_NEAR(convexHullVolume(cube), 24.0, 1e-9);
  const std::vector<cv::Point3d> tetra = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.1, 0.1, 0.1}};
  EXPECT_NEAR(convexHullVolume(tetra), 1.0 / 6, 1e-12);
  const std::vector<cv::Point3d> flat = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}, {0.5, 0.2, 1}};
  EXPECT_EQ(convexHullVolume(flat), 0.0);
  // A sphere sampled densely approaches 4/3 pi r^3 from below.
  std::vector<cv::Point3d> sphere;
  for (int i = 0; i < 4000; ++i) {
    cv::Point3d p(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    sphere.push_back(p * (10 / cv::norm(p)));
  }
  const double v = convexHullVolume(sphere);
  EXPECT_LT(v, 4.0 / 3 * CV_PI * 1000);
  EXPECT_GT(v, 0.98 * 4.0 / 3 * CV_PI * 1000);
  const std::vector<cv::Point2d> square = {{0, 0}, {3, 0}, {3, 2}, {0, 2}, {1, 1}, {2, 1.5}};
  EXPECT_DOUBLE_EQ(convexHullArea(square), 6.0);
}

TEST(MotionAccumulators, PearsonIsACorrelation) {
  PearsonAccumulator same, opposite, shifted;
  for (int i = 0; i < 100; ++i) {
    const double a = 10 + std::sin(i * 0.3);
    same.add(a, 3 * a + 7);
    opposite.add(a, 50 - 2 * a);  // all positive: sum(ab)/sum|ab| would be +1
    shifted.add(a, 10 + std::cos(i * 0.3));
  }
  EXPECT_NEAR(*same.correlation(), 1.0, 1e-12);
  EXPECT_NEAR(*opposite.correlation(), -1.0, 1e-12);
  EXPECT_LT(std::abs(*shifted.correlation()), 0.1);
  PearsonAccumulator constant;
  for (int i = 0; i < 10; ++i) constant.add(5, i);
  EXPECT_FALSE(constant.correlation());
}

MotionSample speedSample(double t, double speed, int segment = 0) {
  MotionSample s;
  s.t_s = t;
  s.speed = speed;
  s.segment = segment;
  s.has_derivatives = true;
  return s;
}

TEST(MotionAccumulators, SpeedPairerInterpolatesOnTheLeftTimestamps) {
  SpeedPairer pairer;
  std::vector<SpeedPairer::Pair> pairs;
  // Right ahead of left; right sampled at 0, 0.1, ...; left at 0.05, 0.15, ...
  for (int i = 0; i < 10; ++i) pairer.addRight(speedSample(i * 0.1, i), pairs);
  for (int i = 0; i < 9; ++i) pairer.addLeft(speedSample(0.05 + i * 0.1, 100), pairs);
  ASSERT_EQ(pairs.size(), 9u);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(pairs[i].right, i + 0.5, 1e-12);
  // Never across a right-hand gap.
  SpeedPairer gapped;
  pairs.clear();
  gapped.addRight(speedSample(0, 1, 0), pairs);
  gapped.addRight(speedSample(1, 1, 1), pairs);
  gapped.addLeft(speedSample(0.5, 1), pairs);
  EXPECT_TRUE(pairs.empty());
}

TEST(MotionAccumulators, VisibilityCountsRowsGapsAndLeadIn) {
  VisibilityAccumulator vis(0, 10, 0.25);
  vis.add(1, true);     // 0..1 before the first row: out of view
  vis.add(2, true);     // gap (1 s): out of view
  vis.add(2.1, false);  // 2..2.1 seen
  vis.add(2.2, true);   // 2.1..2.2 occluded
  vis.add(2.3, true);   // seen
  EXPECT_NEAR(vis.seenS(), 0.2, 1e-12);
  EXPECT_NEAR(vis.outOfViewS(2.3), 2.1, 1e-12);
}

TEST(MotionLive, AgreesWithTheFinalValuesOnACleanRun) {
  const ToolTrack left = test::sampleTrack("left", test::circle(30, 1.0), {.t1_s = 20});
  const ToolTrack right = test::sampleTrack("right", test::circle(20, 1.5), {.t1_s = 20});
  MotionAnalyzer live(LengthUnit::kMillimetre, true, MotionSettings{}, HandAssignment{}, true);
  for (size_t i = 0; i < left.samples.size(); ++i) {
    live.add("left", left.samples[i]);
    live.add("right", right.samples[i]);
  }
  const LiveMetrics now = live.live();
  const RunMetrics final = live.finish();
  ASSERT_EQ(now.tools.size(), 2u);
  EXPECT_NEAR(now.elapsed_s, 20.0, 1e-9);
  for (const LiveToolMetrics& t : now.tools) {
    const ToolMetrics& f = *final.task.tool(t.tool);
    for (const Metric m : {Metric::kPathLength, Metric::kMeanSpeed, Metric::kMeanAcceleration})
      EXPECT_NEAR(*t.task[m], *f[m], 0.02 * *f[m]) << t.tool << " " << metricKey(m);
    EXPECT_DOUBLE_EQ(*t.task[Metric::kIdleTimePct], 0.0);
    EXPECT_FALSE(t.task[Metric::kWorkingVolume]);  // final values only
    EXPECT_TRUE(t.visible);
    EXPECT_NEAR(t.speed, t.tool == "left" ? 30.0 : 30.0, 0.5);
    // The sparkline ends with the current speed, at most the lag (0.1 s + a sample) early.
    int last = SpeedHistory::kBins - 1;
    while (last > 0 && std::isnan(t.speed_history[last])) --last;
    EXPECT_GE(last, SpeedHistory::kBins - 3);
    EXPECT_NEAR(t.speed_history[last], 30.0, 0.5);
    EXPECT_NEAR(t.speed_history[0], 30.0, 0.5);
  }
}

TEST(MotionLive, StepsRestartTheStepValues) {
  MotionAnalyzer live(LengthUnit::kMillimetre, true, MotionSettings{});
  const ToolTrack track = test::sampleTrack("right", test::circle(30, 1.0), {.t1_s = 10});
  for (const TipSample& s : track.samples) {
    if (std::abs(s.t_s - 6.0) < 1e-9) live.beginStep("suture", 6.0);
    live.add("right", s);
  }
  const LiveMetrics now = live.live();
  EXPECT_EQ(now.step, "suture");
  EXPECT_NEAR(now.step_elapsed_s, 4.0, 1e-9);
  const LiveToolMetrics& t = *now.tool("right");
  EXPECT_NEAR(*t.step[Metric::kPathLength], 30 * 3.9, 3.0);  // lags by about 0.1 s
  EXPECT_NEAR(*t.task[Metric::kPathLength], 30 * 9.9, 3.0);
  EXPECT_THROW(live.finish(), Error);  // not recording
}

TEST(MotionLive, OutOfViewAndOutOfOrderSamples) {
  MotionAnalyzer live(LengthUnit::kPixel, false, MotionSettings{.image_size = cv::Size(1280, 720)});
  for (int i = 0; i < 60; ++i) live.add("left", {i / 30.0, {100.0 + i, 200, 0}, true});
  for (int i = 60; i < 90; ++i) live.add("left", {i / 30.0, {}, false});
  live.add("left", {1.0, {0, 0, 0}, true});  // back in time
  const LiveMetrics now = live.live();
  const LiveToolMetrics& t = *now.tool("left");
  EXPECT_FALSE(t.visible);
  EXPECT_NEAR(t.unseen_for_s, 29 / 30.0 - 1 / 30.0 + 1 / 30.0, 0.04);
  EXPECT_EQ(live.droppedOutOfOrder(), 1);
  EXPECT_FALSE(t.task[Metric::kDepth]);
}

TEST(MotionLive, MemoryStaysBoundedWhenAHandIsAbsent) {
  // Only the left hand for a long time: the pairer must not keep every sample.
  SpeedPairer pairer;
  std::vector<SpeedPairer::Pair> pairs;
  for (int i = 0; i < 100000; ++i) pairer.addLeft(speedSample(i / 60.0, 1), pairs);
  EXPECT_TRUE(pairs.empty());
  pairer.addRight(speedSample(100000 / 60.0, 1), pairs);
  pairer.addRight(speedSample(100001 / 60.0, 1), pairs);
  EXPECT_LE(pairs.size(), SpeedPairer::kMaxPending);
}

}  // namespace
}  // namespace lapar
