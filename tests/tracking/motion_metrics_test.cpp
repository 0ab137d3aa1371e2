// Motion metrics against trajectories with known answers (docs/METRICS.md): a circle at
// constant speed, a straight line, a still tip, two hands in step and in opposition, dropped
// and resampled samples, gaps, very short runs, 2D tracks.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/tracking/motion_test_tracks.h"
#include "tracking/motion/motion_analyzer.h"

namespace lapar {
namespace {

using test::circle;
using test::sampleTrack;
using test::Sampling;
using test::trackSet;

constexpr double kPi = 3.14159265358979323846;

double value(const ToolMetrics& m, Metric metric) {
  EXPECT_TRUE(m[metric].has_value()) << metricKey(metric) << " is missing: " << m.note;
  return m[metric].value_or(NAN);
}

const ToolMetrics& toolOf(const RunMetrics& run, const std::string& id = "right") {
  const ToolMetrics* m = run.task.tool(id);
  EXPECT_NE(m, nullptr);
  return *m;
}

RunMetrics analyze(std::vector<ToolTrack> tools, bool depth = true,
                   const std::vector<StepSpan>& steps = {}) {
  return analyzeRun(trackSet(std::move(tools), depth), steps, MotionSettings{}, HandAssignment{});
}

TEST(MotionMetrics, CircleAtConstantSpeed) {
  const double r = 30, w = 2 * kPi * 0.2;  // two turns in 10 s
  const RunMetrics run = analyze({sampleTrack("right", circle(r, w), {})});
  const ToolMetrics& m = toolOf(run);
  EXPECT_NEAR(value(m, Metric::kTime), 10.0, 1e-9);
  EXPECT_NEAR(value(m, Metric::kPathLength), 2 * 2 * kPi * r, 0.005 * 4 * kPi * r);
  EXPECT_NEAR(value(m, Metric::kMeanSpeed), r * w, 0.01 * r * w);
  EXPECT_NEAR(value(m, Metric::kMeanAcceleration), r * w * w, 0.02 * r * w * w);
  EXPECT_NEAR(value(m, Metric::kMeanJerk), r * w * w * w, 0.03 * r * w * w * w);
  const double jerk = r * w * w * w;
  EXPECT_NEAR(value(m, Metric::kMotionSmoothness), std::sqrt(0.5 * jerk * jerk * 10),
              0.03 * jerk * std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(value(m, Metric::kIdleTimePct), 0.0);
  EXPECT_DOUBLE_EQ(value(m, Metric::kOutOfViewPct), 0.0);
  EXPECT_EQ(value(m, Metric::kNumberOfMovements), 1.0);
  EXPECT_NEAR(value(m, Metric::kDistanceEfficiency), 0.0, 0.01);
  EXPECT_NEAR(value(m, Metric::kEconomyOfArea), 2 * r / (4 * kPi * r), 0.01);
  EXPECT_NEAR(value(m, Metric::kDepth), 0.0, 1e-6);           // a flat circle: no depth
  EXPECT_NEAR(value(m, Metric::kWorkingVolume), 0.0, 1e-3);   // and no volume
  // The dimensionless jerks follow from the others.
  const double T = 10, pl = value(m, Metric::kPathLength);
  EXPECT_NEAR(value(m, Metric::kNormalisedJerk), std::sqrt(std::pow(T, 5) / (2 * pl * pl) * jerk * jerk * T),
              0.04 * std::sqrt(std::pow(T, 5) / (2 * pl * pl) * jerk * jerk * T));
  EXPECT_NEAR(value(m, Metric::kLogDimensionlessJerk),
              -std::log(std::pow(T, 3) / (r * w * r * w) * jerk * jerk * T), 0.08);
}

TEST(MotionMetrics, StraightLineIsFullyEfficient) {
  const auto line = [](double t) { return cv::Point3d(10 + 20 * t, 5 + 10 * t, 40 + 5 * t); };
  const RunMetrics run = analyze({sampleTrack("right", line, {.t1_s = 5})});
  const ToolMetrics& m = toolOf(run);
  const double length = 5 * std::sqrt(20 * 20 + 10 * 10 + 5 * 5);
  EXPECT_NEAR(value(m, Metric::kPathLength), length, 1e-6 * length);
  EXPECT_NEAR(value(m, Metric::kDistanceEfficiency), 1.0, 1e-9);
  EXPECT_NEAR(value(m, Metric::kMeanSpeed), length / 5, 1e-6 * length);
  EXPECT_NEAR(value(m, Metric::kMeanAcceleration), 0.0, 1e-3);
  EXPECT_NEAR(value(m, Metric::kDepth), 25.0, 1e-6);  // 5 mm/s along z for 5 s
  EXPECT_EQ(value(m, Metric::kNumberOfMovements), 1.0);
}

TEST(MotionMetrics, StillTipIsIdle) {
  const auto still = [](double) { return cv::Point3d(12, -4, 60); };
  for (const double noise : {0.0, 0.14}) {  // 0.14 mm: the thesis tracker's jitter
    const RunMetrics run = analyze({sampleTrack("right", still, {.noise = noise, .seed = 4})});
    const ToolMetrics& m = toolOf(run);
    EXPECT_NEAR(value(m, Metric::kIdleTimePct), 100.0, noise > 0 ? 1.0 : 1e-9) << "noise " << noise;
    EXPECT_EQ(value(m, Metric::kNumberOfMovements), 0.0) << "noise " << noise;
    EXPECT_LT(value(m, Metric::kMeanSpeed), 2.0) << "noise " << noise;
  }
}

// Speeds that rise and fall together (+1) or against each other (-1), moving in different
// directions: the correlation is of speeds, not of positions or velocity vectors.
ToolTrack pulsingTool(const std::string& id, double phase, cv::Point3d direction) {
  const auto f = [=](double t) {
    // s(t) = 20 t - (10 / w) cos(w t + phase): speed 20 + 10 sin(w t + phase) mm/s.
    const double w = 2 * kPi * 0.5;
    const double s = 20 * t - 10 / w * std::cos(w * t + phase);
    return direction * s;
  };
  return sampleTrack(id, f, {.t1_s = 8});
}

TEST(MotionMetrics, BimanualDexterityInStepAndInOpposition) {
  const RunMetrics in_step = analyze({pulsingTool("left", 0, {1, 0, 0}),
                                      pulsingTool("right", 0, {0, 0.6, 0.8})});
  ASSERT_TRUE(in_step.task.bimanual_dexterity) << in_step.task.bimanual_note;
  EXPECT_GT(*in_step.task.bimanual_dexterity, 0.999);
  const RunMetrics opposed = analyze({pulsingTool("left", 0, {1, 0, 0}),
                                      pulsingTool("right", kPi, {0, 1, 0})});
  ASSERT_TRUE(opposed.task.bimanual_dexterity);
  EXPECT_LT(*opposed.task.bimanual_dexterity, -0.999);  // sum(ab)/sum|ab| would say +1
  EXPECT_GT(opposed.task.bimanual_pairs, 400);
}

TEST(MotionMetrics, HandsAndTheirAverage) {
  HandAssignment hands;
  hands.right_dominant = false;
  const RunMetrics run = analyzeRun(
      trackSet({sampleTrack("left", circle(20, 1.0), {}), sampleTrack("right", circle(40, 1.0), {})}),
      {}, MotionSettings{}, hands);
  ASSERT_TRUE(run.task.dominant && run.task.non_dominant && run.task.average);
  EXPECT_NEAR(value(*run.task.dominant, Metric::kMeanSpeed), 20.0, 0.2);  // left is dominant
  EXPECT_NEAR(value(*run.task.non_dominant, Metric::kMeanSpeed), 40.0, 0.4);
  EXPECT_NEAR(value(*run.task.average, Metric::kMeanSpeed), 30.0, 0.3);
}

// Jerk is a third derivative: where samples are missing the smoother's 10 um bias on a curve
// changes by a few um, which moves the jerk by tens of mm/s^3 (real tracker jitter moves it by
// hundreds). So jerk gets a looser bound than the first two derivatives.
void expectClose(const ToolMetrics& a, const ToolMetrics& b, double tolerance,
                 double jerk_tolerance) {
  for (const Metric metric : {Metric::kPathLength, Metric::kMeanSpeed, Metric::kMeanAcceleration,
                              Metric::kMeanJerk, Metric::kDepth, Metric::kEconomyOfVolume,
                              Metric::kWorkingVolume}) {
    const double x = value(a, metric), y = value(b, metric);
    const double t = metric == Metric::kMeanJerk ? jerk_tolerance : tolerance;
    EXPECT_NEAR(y, x, t * std::abs(x) + 1e-9) << metricKey(metric);
  }
}

TEST(MotionMetrics, DroppedSamplesChangeLittle) {
  const auto f = [](double t) { return circle(30, 1.2)(t) + cv::Point3d(0, 0, 5 * std::sin(t)); };
  const RunMetrics full = analyze({sampleTrack("right", f, {})});
  const RunMetrics dropped = analyze({sampleTrack("right", f, {.drop_fraction = 0.2, .seed = 9})});
  expectClose(toolOf(full), toolOf(dropped), 0.02, 0.7);
  EXPECT_DOUBLE_EQ(value(toolOf(dropped), Metric::kOutOfViewPct), 0.0);  // short drops: seen
  EXPECT_EQ(dropped.quality[0].gaps, 0);
}

TEST(MotionMetrics, ResamplingGivesTheSameMetrics) {
  const auto f = [](double t) {
    return cv::Point3d(25 * std::sin(0.9 * t), 15 * std::sin(1.7 * t + 1), 40 + 5 * std::cos(t));
  };
  const RunMetrics at60 = analyze({sampleTrack("right", f, {.rate_hz = 60})});
  const RunMetrics at25 = analyze({sampleTrack("right", f, {.rate_hz = 25})});
  const RunMetrics jittered = analyze({sampleTrack("right", f, {.rate_hz = 40, .jitter = 0.3})});
  expectClose(toolOf(at60), toolOf(at25), 0.03, 0.1);
  expectClose(toolOf(at60), toolOf(jittered), 0.03, 0.5);
  EXPECT_GT(jittered.quality[0].irregular_intervals, 100);
}

TEST(MotionMetrics, GapsCountAsOutOfViewAndRestartTheFilters) {
  ToolTrack track = sampleTrack("right", circle(30, 1.0), {.t1_s = 10});
  std::erase_if(track.samples, [](const TipSample& s) { return s.t_s > 4 && s.t_s < 6; });
  const RunMetrics run = analyze({track});
  const ToolMetrics& m = toolOf(run);
  EXPECT_NEAR(value(m, Metric::kOutOfViewPct), 20.0, 0.5);
  EXPECT_EQ(run.quality[0].gaps, 1);
  EXPECT_EQ(run.quality[0].segments, 2);
  // Path: 8 s of arc plus the chord across the gap.
  const double chord = cv::norm(circle(30, 1.0)(6.0) - circle(30, 1.0)(4.0));
  EXPECT_NEAR(value(m, Metric::kPathLength), 30 * 8 + chord, 0.01 * 30 * 8);
  EXPECT_NEAR(value(m, Metric::kMeanSpeed), 30.0, 0.3);  // over the time it was seen
}

TEST(MotionMetrics, DuplicatedAndOutOfOrderTimestampsAreMergedAndSorted) {
  ToolTrack track = sampleTrack("right", circle(30, 1.0), {.t1_s = 4});
  const ToolTrack clean = track;
  track.samples.insert(track.samples.begin() + 50, track.samples[50]);  // a repeated row
  std::swap(track.samples[100], track.samples[101]);                    // one row late
  const RunMetrics run = analyze({track});
  EXPECT_EQ(run.quality[0].duplicates_merged, 1);
  EXPECT_EQ(run.quality[0].out_of_order, 1);
  const RunMetrics reference = analyze({clean});
  EXPECT_NEAR(value(toolOf(run), Metric::kMeanJerk), value(toolOf(reference), Metric::kMeanJerk),
              1e-9);
}

TEST(MotionMetrics, VeryShortRunsSayNotEnoughData) {
  const RunMetrics run =
      analyze({sampleTrack("right", circle(30, 1.0), {.rate_hz = 60, .t1_s = 2.0 / 60})});
  const ToolMetrics& m = toolOf(run);  // 3 samples: fewer than a cubic needs
  EXPECT_FALSE(m[Metric::kMeanSpeed]);
  EXPECT_FALSE(m[Metric::kMeanJerk]);
  EXPECT_FALSE(m[Metric::kIdleTimePct]);
  EXPECT_NE(m.note.find("not enough data"), std::string::npos) << m.note;
  EXPECT_TRUE(m[Metric::kPathLength]);  // lengths need only two samples
  EXPECT_FALSE(run.hasMotion());

  const RunMetrics single = analyze({sampleTrack("right", circle(30, 1.0), {.t1_s = 0})});
  EXPECT_FALSE(toolOf(single)[Metric::kPathLength]);
  EXPECT_NE(toolOf(single).note.find("not enough data"), std::string::npos);
}

TEST(MotionMetrics, TwoDimensionalTracksHaveNoDepth) {
  const RunMetrics run = analyzeRun(
      trackSet({sampleTrack("right", circle(100, 1.0), {}, false)}, false, LengthUnit::kPixel), {},
      MotionSettings{.image_size = cv::Size(1920, 1080)}, HandAssignment{});
  const ToolMetrics& m = toolOf(run);
  EXPECT_FALSE(m[Metric::kDepth]);
  EXPECT_FALSE(m[Metric::kEconomyOfVolume]);
  EXPECT_NEAR(value(m, Metric::kWorkingVolume), kPi * 100 * 100, 0.01 * kPi * 1e4);  // an area
  EXPECT_NEAR(run.idle_speed, 0.005 * std::hypot(1920, 1080), 1e-9);
  EXPECT_EQ(metricUnit(Metric::kWorkingVolume, run.unit, run.has_depth), "px^2");
}

TEST(MotionMetrics, StepsCutTheRunExactly) {
  const RunMetrics run = analyze({sampleTrack("right", circle(30, 1.0), {.t1_s = 10})}, true,
                                 {{"first", 0, 4}, {"second", 4, 10}, {"inside", 2.5, 3.25}});
  ASSERT_EQ(run.steps.size(), 3u);
  const double whole = value(toolOf(run), Metric::kPathLength);
  const double first = value(*run.steps[0].tool("right"), Metric::kPathLength);
  const double second = value(*run.steps[1].tool("right"), Metric::kPathLength);
  EXPECT_NEAR(first + second, whole, 1e-6 * whole);
  EXPECT_NEAR(first, 120.0, 1.0);
  EXPECT_NEAR(value(*run.steps[2].tool("right"), Metric::kPathLength), 30 * 0.75, 0.3);
  EXPECT_NEAR(value(*run.steps[2].tool("right"), Metric::kTime), 0.75, 1e-12);
}

TEST(MotionMetrics, MovementsAreSpeedPeaks) {
  // Three reaches (speed bells of 0.6 s each, from 0.5 s on) with rests between them.
  const auto f = [](double t) {
    const double phase = std::fmod(t + 1.5, 2.0);
    const double n = std::floor((t + 1.5) / 2.0);
    const double u = std::clamp(phase / 0.6, 0.0, 1.0);
    const double s = 30 * (n + u - std::sin(2 * kPi * u) / (2 * kPi));  // 30 mm per reach
    return cv::Point3d(s, 0, 0);
  };
  const RunMetrics run = analyze({sampleTrack("right", f, {.t1_s = 6.4})});
  EXPECT_EQ(value(toolOf(run), Metric::kNumberOfMovements), 3.0);
  EXPECT_NEAR(value(toolOf(run), Metric::kIdleTimePct), 100 * (6.4 - 3 * 0.6) / 6.4, 4.0);
}

TEST(MotionMetrics, TrocarDepthIsAlongTheInstrument) {
  // Straight in and out along the line through the trocar: depth = path length.
  const cv::Point3d trocar(0, 0, 0), axis(0.6, 0, 0.8);
  const auto f = [&](double t) { return axis * (100 + 20 * std::sin(t)); };
  MotionSettings settings;
  settings.trocar["right"] = trocar;
  const RunMetrics run =
      analyzeRun(trackSet({sampleTrack("right", f, {})}), {}, settings, HandAssignment{});
  EXPECT_NEAR(value(toolOf(run), Metric::kDepth), value(toolOf(run), Metric::kPathLength), 1e-6);
}

}  // namespace
}  // namespace lapar
