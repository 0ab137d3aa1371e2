// TipKalman on an analytic trajectory, and ToolTracker on synthetic sequences: identities
// through a crossing, a short occlusion carried by optical flow, leaving and re-entering the view.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/tracking/tool_test_scenes.h"
#include "tracking/tools/shaft_detector.h"
#include "tracking/tools/tip_kalman.h"
#include "tracking/tools/tool_tracker.h"

namespace lapar {
namespace {

const cv::Size kFrame(384, 288);
constexpr double kFps = 25;

TEST(TipKalman, FollowsAConstantVelocityTipBetterThanItsMeasurements) {
  const double px_per_mm = 3.2, sigma = std::sqrt(0.49) * px_per_mm;
  TipKalman k({}, px_per_mm);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, sigma);
  const cv::Point2d p0(50, 200), v(40, -25);  // px, px/s
  double raw2 = 0, filtered2 = 0;
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const double t = i / kFps;
    const cv::Point2d truth = p0 + v * t;
    const cv::Point2d z = truth + cv::Point2d(noise(rng), noise(rng));
    if (i == 0) {
      k.init(z);
      continue;
    }
    k.predict(1 / kFps);
    k.update(z);
    if (i < 50) continue;  // converged after two seconds
    raw2 += std::pow(cv::norm(z - truth), 2);
    filtered2 += std::pow(cv::norm(k.position() - truth), 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(filtered2 / n), 0.8 * std::sqrt(raw2 / n));
  EXPECT_NEAR(k.velocityPxS()[0], v.x, 8);
  EXPECT_NEAR(k.velocityPxS()[1], v.y, 8);
}

TEST(TipKalman, PredictionCarriesTheVelocityAndGrowsTheGate) {
  TipKalman k({}, 1.0);
  k.init({0, 0});
  for (int i = 1; i <= 30; ++i) {
    k.predict(1 / kFps);
    k.update({10.0 * i / kFps * kFps, 0});  // 10 px per frame
  }
  const double before = k.innovationCovariance()(0, 0);
  k.predict(1 / kFps);
  EXPECT_NEAR(k.position().x, 310, 1.0);
  EXPECT_GT(k.innovationCovariance()(0, 0), before);
  // A far measurement is far in Mahalanobis terms; a near one is near.
  EXPECT_GT(k.mahalanobis2({330, 0}), 13.8);
  EXPECT_LT(k.mahalanobis2({310.5, 0}), 1.0);
}

// Renders frame i of a sequence whose tools are given per frame; `paint` may add occluders.
cv::Mat render(int i, const std::vector<test::DrawnTool>& tools,
               const std::function<void(cv::Mat&)>& paint = {}) {
  cv::Mat frame = test::tissue(kFrame, 1);  // a static scene: the camera does not move
  cv::Mat noise(kFrame, CV_8UC3);
  cv::theRNG().state = 100 + i;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(1.5));
  cv::add(frame, noise, frame, cv::noArray(), CV_8UC3);
  for (const auto& t : tools) test::drawTool(frame, t);
  if (paint) paint(frame);
  return frame;
}

const ToolState& stateOf(const std::vector<ToolState>& states, const std::string& id) {
  for (const auto& s : states)
    if (s.id == id) return s;
  throw std::runtime_error("no state for " + id);
}

int64_t pts(int i) { return static_cast<int64_t>(i * 1e6 / kFps); }

TEST(ToolTracker, IdentitiesSurviveACrossing) {
  // Two horizontal instruments whose tips pass each other 30 px apart vertically.
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  int visible_both = 0;
  for (int i = 0; i < 40; ++i) {
    test::DrawnTool left, right;
    left.tip = {110.0 + 4.5 * i, 128};
    left.trocar = {-400, 118};
    right.tip = {280.0 - 4.5 * i, 158};
    right.trocar = {800, 170};
    const auto states = tracker.update(render(i, {left, right}), pts(i));
    const ToolState& l = stateOf(states, "left");
    const ToolState& r = stateOf(states, "right");
    if (i < 2) continue;  // tracks confirm on their second detection
    ASSERT_NE(l.visibility, ToolVisibility::kOutOfView) << "frame " << i;
    ASSERT_NE(r.visibility, ToolVisibility::kOutOfView) << "frame " << i;
    visible_both += l.visibility == ToolVisibility::kVisible &&
                    r.visibility == ToolVisibility::kVisible;
    EXPECT_LT(cv::norm(l.tip_px - left.tip), 3.0) << "frame " << i << ": left at " << l.tip_px;
    EXPECT_LT(cv::norm(r.tip_px - right.tip), 3.0) << "frame " << i << ": right at " << r.tip_px;
  }
  EXPECT_GE(visible_both, 36);
}

// Worst tip error in frames 12..17, where tissue covers the jaws (the shaft behind them stays in
// view) while the tool turns back: a constant-velocity prediction alone goes the wrong way.
double worstCoveredError(bool optical_flow, int& occluded, int flow_width_px = 640) {
  ToolTrackerParams params;
  params.tools = {"left"};
  params.optical_flow = optical_flow;
  params.flow_width_px = flow_width_px;
  // Without flow the filter soon grows unsure and would stop reporting the tip; report it
  // anyway, to compare where each way carries it.
  if (!optical_flow) params.max_carried_sigma_px = 0;
  ToolTracker tracker(std::make_unique<ShaftDetector>(), params);
  double worst = 0;
  occluded = 0;
  for (int i = 0; i < 24; ++i) {
    const double y = i < 12 ? 80.0 + 4 * i : 124.0 - 4 * (i - 12);  // across its own axis
    test::DrawnTool tool;
    tool.tip = {190, y};
    tool.trocar = {-400, y};
    const bool covered = i >= 12 && i < 18;
    auto cover = [&](cv::Mat& frame) {
      if (!covered) return;
      const cv::Rect patch(cvRound(tool.tip.x) - 36, 0, 56, kFrame.height);
      test::tissue(kFrame, 9)(patch).copyTo(frame(patch));
    };
    const ToolState s = stateOf(tracker.update(render(i, {tool}, cover), pts(i)), "left");
    if (i < 2) continue;
    EXPECT_EQ(s.visibility, covered ? ToolVisibility::kOccluded : ToolVisibility::kVisible)
        << "frame " << i;
    occluded += s.visibility == ToolVisibility::kOccluded;
    if (covered) {
      worst = std::max(worst, cv::norm(s.tip_px - tool.tip));
    } else if (i < 12) {
      EXPECT_LT(cv::norm(s.tip_px - tool.tip), 2.5) << "frame " << i;
    }
  }
  return worst;
}

TEST(ToolTracker, OpticalFlowCarriesATipThroughAShortOcclusion) {
  int occluded = 0;
  // The flow sees 3.2-3.6 of the 4 px a frame the jaws move under the cover; the last
  // detection before it was up to 1 px off.
  EXPECT_LT(worstCoveredError(true, occluded), 4.5);
  EXPECT_EQ(occluded, 6);
  // The flow on the frame halved (as on 720p footage): its motion is mapped back.
  EXPECT_LT(worstCoveredError(true, occluded, kFrame.width / 2), 4.5);
  EXPECT_EQ(occluded, 6);
  // Without the flow the same sequence goes wrong: the test can tell.
  EXPECT_GT(worstCoveredError(false, occluded), 10.0);
}

TEST(ToolTracker, ALeavingToolIsOutOfViewThenComesBackUnderItsName) {
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  std::vector<ToolVisibility> seen;
  for (int i = 0; i < 60; ++i) {
    // The right tool withdraws through the right border from frame 10 and returns at 40.
    const double x = i < 10 ? 250 : i < 40 ? 250 + 25.0 * (i - 10) : 250;
    test::DrawnTool right;
    right.tip = {x, 150};
    right.trocar = {x + 600, 140};
    const auto states = tracker.update(render(i, {right}), pts(i));
    EXPECT_EQ(stateOf(states, "left").visibility, ToolVisibility::kOutOfView);
    seen.push_back(stateOf(states, "right").visibility);
  }
  EXPECT_EQ(seen[5], ToolVisibility::kVisible);
  EXPECT_EQ(seen[25], ToolVisibility::kOutOfView);  // long gone
  EXPECT_EQ(seen[39], ToolVisibility::kOutOfView);
  EXPECT_EQ(seen[45], ToolVisibility::kVisible);
}

// A detector that finds the tip only in its first frames and then only on a second look
// (redetect), as a trained detector does with a still instrument just under its bar.
class FadingDetector : public ToolDetector {
 public:
  cv::Point2d tip{150, 140};
  cv::Point2d weak_offset;  // where the second look finds it, relative to the tip
  int strong_frames = 5, frame = 0;
  std::vector<cv::Rect> asked;
  std::vector<ToolCandidate> detect(const cv::Mat&, const cv::Rect&) override {
    if (frame++ >= strong_frames) return {};
    return {candidate(tip, 0.9)};
  }
  std::vector<ToolCandidate> redetect(const cv::Mat&, const cv::Rect& search_px,
                                      const std::string&) override {
    asked.push_back(search_px);
    return {candidate({-500, -500}, 0.3), candidate(tip + weak_offset, 0.05)};  // best first
  }
  std::string name() const override { return "fading"; }
  std::vector<std::string> tools() const override { return {"left"}; }

 private:
  static ToolCandidate candidate(cv::Point2d p, double score) {
    ToolCandidate c;
    c.tip_px = p;
    c.score = score;
    c.label = "left";
    return c;
  }
};

TEST(ToolTracker, ASecondLookInsideTheGateKeepsAStillTipVisible) {
  auto owned = std::make_unique<FadingDetector>();
  FadingDetector* detector = owned.get();
  ToolTracker tracker(std::move(owned));
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 30; ++i) {
    const ToolState s = stateOf(tracker.update(frame, pts(i)), "left");
    if (i < 2) continue;
    EXPECT_EQ(s.visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(s.tip_px - detector->tip), 0.5) << "frame " << i;
  }
  // It asked only once the detector fell silent, and only around the track.
  ASSERT_EQ(detector->asked.size(), 25u);
  EXPECT_TRUE(detector->asked.back().contains(cv::Point(150, 140)));
  EXPECT_LT(detector->asked.back().width, 60);
}

TEST(ToolTracker, ASecondLookOutsideTheGateIsIgnored) {
  auto owned = std::make_unique<FadingDetector>();
  owned->weak_offset = {40, 0};  // far outside a still track's gate
  ToolTrackerParams params;
  params.max_occluded_s = 3 / kFps;
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  std::vector<ToolVisibility> seen;
  for (int i = 0; i < 12; ++i) seen.push_back(stateOf(tracker.update(frame, pts(i)), "left").visibility);
  EXPECT_EQ(seen[4], ToolVisibility::kVisible);
  EXPECT_EQ(seen[6], ToolVisibility::kOccluded);
  EXPECT_EQ(seen[11], ToolVisibility::kOutOfView);
}

TEST(TipKalman, AMeasurementThatKnowsOneDirectionMovesTheTipOnlyThatWay) {
  TipKalman k({}, 1.0);
  k.init({100, 100});
  k.predict(1 / kFps);
  // x is known to 0.1 px, y to 100 px: a measurement 5 px off in both moves x, hardly y.
  k.update({105, 105}, cv::Matx22d(0.01, 0, 0, 1e4));
  EXPECT_NEAR(k.position().x, 105, 0.1);
  EXPECT_NEAR(k.position().y, 100, 0.1);
}

// Candidates scripted per frame (unlabelled, like the shaft detector's), pointing left to the
// trocar.
class ScriptedDetector : public ToolDetector {
 public:
  std::vector<std::vector<cv::Point2d>> tips;  // per frame
  std::vector<double> scores;                  // per frame (0.8 past its end)
  std::vector<cv::Vec2d> dirs;                 // per frame ({-1, 0} past its end)
  std::vector<char> one_blade;                 // per frame (false past its end)
  std::vector<char> thin_blade;                // per frame (false past its end)
  std::vector<double> jaw_lengths;             // per frame (0 past its end)
  std::vector<ToolCandidate> detect(const cv::Mat&, const cv::Rect&) override {
    std::vector<ToolCandidate> out;
    if (frame_ < tips.size())
      for (const cv::Point2d& p : tips[frame_]) {
        ToolCandidate c;
        c.tip_px = p;
        c.shaft_dir = frame_ < dirs.size() ? dirs[frame_] : cv::Vec2d(-1, 0);
        c.width_px = 10;
        c.score = frame_ < scores.size() ? scores[frame_] : 0.8;
        c.one_blade = frame_ < one_blade.size() && one_blade[frame_];
        c.thin_blade = frame_ < thin_blade.size() && thin_blade[frame_];
        c.jaw_length_px = frame_ < jaw_lengths.size() ? jaw_lengths[frame_] : 0.0;
        out.push_back(c);
      }
    ++frame_;
    return out;
  }
  std::string name() const override { return "scripted"; }

 private:
  size_t frame_ = 0;
};

TEST(ToolTracker, ADetectedTipIsReportedWhereItWasDetected) {
  // An accelerating tip: a constant-velocity filter lags behind it, the detections do not.
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 20; ++i) owned->tips.push_back({{100 + 0.4 * i * i, 140 + 0.3 * (i % 2)}});
  const auto truth = owned->tips;
  ToolTrackerParams params;
  params.max_shown_axial_speed_mm_s = 0;  // it ends sliding along its axis at 125 mm/s
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 20; ++i) {
    const ToolState s = stateOf(tracker.update(frame, pts(i)), "left");
    if (i < 2) continue;
    EXPECT_LT(cv::norm(s.tip_px - truth[i][0]), 1e-9) << "frame " << i;
  }
}

TEST(ToolTracker, AFastWithdrawalPastTheGateIsFollowedAfterOneMiss) {
  // Still, then one missed frame, then 25 px further along its own axis per frame (pulled back
  // through the trocar): past its gate but near enough to look like a second copy of it.
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 10; ++i) owned->tips.push_back({{200, 140}});
  owned->tips.push_back({});
  for (int i = 0; i < 5; ++i) owned->tips.push_back({{175.0 - 25 * i, 140}});
  // Followed, and shown (a tip sliding this fast is not shown by default: the jaws blur).
  ToolTrackerParams params;
  params.max_shown_axial_speed_mm_s = 0;
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 15; ++i) {
    const auto states = tracker.update(frame, pts(i));
    if (i < 11) continue;
    const ToolState& s = stateOf(states, "left");
    EXPECT_EQ(s.visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(s.tip_px - cv::Point2d(175.0 - 25 * (i - 11), 140)), 1e-9) << "frame " << i;
    EXPECT_EQ(stateOf(states, "right").visibility, ToolVisibility::kOutOfView) << "frame " << i;
  }
}

// The frames of a withdrawal past the gate (as above) in which the tip is reported where it
// was detected, when the jaws alone are seen from the miss on (their shaft has left the view:
// a weak score) and point `dir_deg` off the track's shaft. step_px > 0: pushed in instead.
int withdrawalFramesFollowed(double dir_deg, double step_px = -25) {
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 10; ++i) owned->tips.push_back({{200, 140}});
  owned->tips.push_back({});
  for (int i = 0; i < 4; ++i) owned->tips.push_back({{200 + step_px * (i + 1), 140}});
  owned->scores.assign(10, 0.8);
  owned->scores.resize(owned->tips.size(), 0.3);
  const double a = dir_deg * CV_PI / 180;
  owned->dirs.assign(11, cv::Vec2d(-1, 0));
  owned->dirs.resize(owned->tips.size(), cv::Vec2d(-std::cos(a), std::sin(a)));
  const auto truth = owned->tips;
  ToolTrackerParams params;
  params.max_shown_axial_speed_mm_s = 0;  // followed, and shown
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  int followed = 0;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    const ToolState s = stateOf(tracker.update(frame, pts(i)), "left");
    followed += i > 10 && s.visibility == ToolVisibility::kVisible &&
                cv::norm(s.tip_px - truth[i][0]) < 1e-9;
  }
  return followed;
}

TEST(ToolTracker, WeakJawsBackAlongTheAxisPointingTheSameWayTakeAWithdrawalOver) {
  EXPECT_EQ(withdrawalFramesFollowed(5), 4);
  EXPECT_EQ(withdrawalFramesFollowed(40), 0);  // another instrument further along the axis
  // Pushed in as fast: more likely a crossing shaft's end ahead of the tip than the tip.
  EXPECT_EQ(withdrawalFramesFollowed(5, 25), 0);
}

// Candidates scripted per frame, whole.
class CandidateScript : public ToolDetector {
 public:
  std::vector<std::vector<ToolCandidate>> frames;
  std::vector<ToolCandidate> detect(const cv::Mat&, const cv::Rect&) override {
    return frame_ < frames.size() ? frames[frame_++] : std::vector<ToolCandidate>{};
  }
  std::string name() const override { return "script"; }

 private:
  size_t frame_ = 0;
};

ToolCandidate candidateAt(cv::Point2d tip, cv::Vec2d dir) {
  ToolCandidate c;
  c.tip_px = tip;
  c.shaft_dir = dir;
  c.width_px = 10;
  c.score = 0.8;
  return c;
}

// Runs a scripted tracker without flow (the prediction carries a missed tip) and returns the
// left tool's states.
std::vector<ToolState> runScripted(std::unique_ptr<ToolDetector> detector, int frames,
                                   ToolTrackerParams params = {}) {
  params.optical_flow = false;
  ToolTracker tracker(std::move(detector), params);
  const cv::Mat frame = test::tissue(kFrame, 6);
  std::vector<ToolState> out;
  for (int i = 0; i < frames; ++i) out.push_back(stateOf(tracker.update(frame, pts(i)), "left"));
  return out;
}

// A withdrawal past the gate (as above) at step_px a frame: whether each frame from the miss on
// shows the tip, with the default max_shown_axial_speed_mm_s.
std::vector<bool> withdrawalShown(double step_px) {
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 10; ++i) owned->tips.push_back({{300, 140}});
  owned->tips.push_back({});
  for (int i = 0; i < 3; ++i) owned->tips.push_back({{300 - step_px * (i + 2), 140}});
  const auto states = runScripted(std::move(owned), 14);
  std::vector<bool> shown;
  for (int i = 11; i < 14; ++i) shown.push_back(states[i].visibility == ToolVisibility::kVisible);
  return shown;
}

// The detection that takes a withdrawal over has moved as fast as the jaws blur: not shown
// (the frame after a miss it can be 34 px off). At 94 mm/s it is.
TEST(ToolTracker, AWithdrawalTakenOverPastTheGateIsNotShownWhileItsJawsBlur) {
  EXPECT_EQ(withdrawalShown(40), std::vector<bool>({false, false, false}));  // 312 mm/s
  EXPECT_EQ(withdrawalShown(12), std::vector<bool>({true, true, true}));
}

// Two tips meet 12 px apart; for two frames the detector sees only their merged shafts' ends,
// 16 px ahead of each tip, inside a gate widened by a large process noise. Returns the largest
// error of a reported tip in those frames.
double worstErrorWhileCrossing() {
  auto owned = std::make_unique<CandidateScript>();
  auto left = [](int i) { return cv::Point2d(150.0 + 4 * i, 140); };
  auto right = [](int i) { return cv::Point2d(222.0 - 4 * i, 152); };
  for (int i = 0; i < 10; ++i) {
    const bool merged = i == 8 || i == 9;
    const cv::Point2d ahead(merged ? 16 : 0, 0);
    owned->frames.push_back({candidateAt(left(i) + ahead, {-1, 0}),
                             candidateAt(right(i) - ahead, {1, 0})});
  }
  ToolTrackerParams params;
  params.kalman.q = 2.0;
  params.optical_flow = false;
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  double worst = 0;
  for (int i = 0; i < 10; ++i) {
    const auto states = tracker.update(frame, pts(i));
    if (i < 8) continue;
    for (const auto& [id, truth] : {std::pair{"left", left(i)}, std::pair{"right", right(i)}}) {
      const ToolState& s = stateOf(states, id);
      if (s.visibility != ToolVisibility::kOutOfView)
        worst = std::max(worst, cv::norm(s.tip_px - truth));
    }
  }
  return worst;
}

TEST(ToolTracker, WhileTipsCrossTheMergedShaftsEndsAreNotTaken) {
  EXPECT_LT(worstErrorWhileCrossing(), 6.0);
}

// A tool stopping short beside the other one's still tip (30 px away): its prediction runs on
// to within the other's two widths, 20 px past it, but the detector still sees the two shafts
// apart, each pointing its own way and one where it was predicted: the stopped tip is followed,
// not carried on past the other tip and lost.
TEST(ToolTracker, ATipStoppingBesideAnotherToolSeenApartIsFollowed) {
  auto owned = std::make_unique<CandidateScript>();
  auto left = [](int i) { return cv::Point2d(100.0 + 20 * std::min(i, 6), 145); };
  const cv::Point2d right(250, 150);
  for (int i = 0; i < 16; ++i)
    owned->frames.push_back({candidateAt(left(i), {-1, 0}), candidateAt(right, {1, 0})});
  ToolTrackerParams params;
  params.kalman.q = 2.0;  // a gate as wide as after a takeover at speed
  params.optical_flow = false;
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 16; ++i) {
    const auto states = tracker.update(frame, pts(i));
    if (i < 7) continue;
    EXPECT_EQ(stateOf(states, "left").visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(stateOf(states, "left").tip_px - left(i)), 1e-9) << "frame " << i;
    EXPECT_LT(cv::norm(stateOf(states, "right").tip_px - right), 1e-9) << "frame " << i;
  }
}

// A tool entering right beside the other one's tip (20 px away) is a second instrument when
// its shaft points the other way, not a second detection of the first.
TEST(ToolTracker, ADetectionBesideAnotherToolPointingTheOtherWayIsItsOwnTrack) {
  auto owned = std::make_unique<CandidateScript>();
  for (int i = 0; i < 16; ++i) {
    owned->frames.push_back({candidateAt({200, 140}, {1, 0})});
    if (i >= 8) owned->frames.back().push_back(candidateAt({182, 150}, {-1, 0}));
  }
  ToolTracker tracker(std::move(owned));
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 16; ++i) {
    const auto states = tracker.update(frame, pts(i));
    if (i < 10) continue;  // the left track confirms on its second detection
    EXPECT_EQ(stateOf(states, "left").visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(stateOf(states, "left").tip_px - cv::Point2d(182, 150)), 1e-9);
    EXPECT_LT(cv::norm(stateOf(states, "right").tip_px - cv::Point2d(200, 140)), 1e-9);
  }
}

// Candidates scripted per frame, labelled by a detector that names its instruments "0" and "1"
// (a trained detector: no shaft direction).
class LabelledScript : public CandidateScript {
 public:
  std::vector<std::string> tools() const override { return {"0", "1"}; }
};

ToolCandidate labelledAt(cv::Point2d tip, const std::string& label, double score) {
  ToolCandidate c = candidateAt(tip, {0, 0});
  c.label = label;
  c.score = score;
  return c;
}

// Tool "0" leaves the spot where the flow carries its lost track and is detected (more weakly)
// far away, while tool "1" is detected on that spot: the carried track has followed tool 1's
// instrument, and neither detection may be held off by it until it times out.
TEST(ToolTracker, ATrackCarriedOntoAnotherInstrumentYieldsToItsDetection) {
  auto owned = std::make_unique<LabelledScript>();
  for (int i = 0; i < 20; ++i)
    owned->frames.push_back(
        i < 8 ? std::vector{labelledAt({100, 140}, "0", 0.8)}
              : std::vector{labelledAt({104, 146}, "1", 0.8), labelledAt({250, 200}, "0", 0.5)});
  ToolTracker tracker(std::move(owned));
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 20; ++i) {
    const auto states = tracker.update(frame, pts(i));
    if (i < 10) continue;  // each new track confirms on its second detection
    for (const auto& [id, tip] :
         {std::pair{"1", cv::Point2d(104, 146)}, std::pair{"0", cv::Point2d(250, 200)}}) {
      EXPECT_EQ(stateOf(states, id).visibility, ToolVisibility::kVisible) << id << " frame " << i;
      EXPECT_LT(cv::norm(stateOf(states, id).tip_px - tip), 1e-9) << id << " frame " << i;
    }
  }
}

// Tool "0" still, then detected 22 px away from one frame to the next (a jerk of the hand:
// past its gate, within two widths of its track): the detection labelled "0" is that tool,
// and takes its lagging track over once the track is stale, instead of being held off as a
// second copy of it until the carry times out (which lags the tool by tens of pixels).
TEST(ToolTracker, ATrackLeftBehindIsTakenOverByItsOwnInstrumentsDetection) {
  auto owned = std::make_unique<LabelledScript>();
  for (int i = 0; i < 20; ++i)
    owned->frames.push_back(
        {labelledAt(i < 10 ? cv::Point2d(100, 140) : cv::Point2d(118, 153), "0", 0.8)});
  ToolTracker tracker(std::move(owned));
  const cv::Mat frame = test::tissue(kFrame, 3);
  for (int i = 0; i < 20; ++i) {
    const ToolState s = stateOf(tracker.update(frame, pts(i)), "0");
    if (i < 11) continue;  // frame 10 is its first miss; stale after reacquire_after_frames
    EXPECT_EQ(s.visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(s.tip_px - cv::Point2d(118, 153)), 1e-9) << "frame " << i;
  }
}

// The frames in which a tip moving px_per_frame (6: 47 mm/s at 384 px and 25 fps), detected
// for 10 frames and then never again (no flow to carry it), is reported occluded.
int framesReportedOccluded(double max_carried_sigma_px, double px_per_frame = 6,
                           double max_carried_speed_mm_s = 100) {
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 10; ++i) owned->tips.push_back({{50.0 + px_per_frame * i, 140}});
  ToolTrackerParams params;
  params.optical_flow = false;
  params.max_carried_sigma_px = max_carried_sigma_px;
  params.max_carried_speed_mm_s = max_carried_speed_mm_s;
  if (max_carried_speed_mm_s == 0) params.max_carried_axial_speed_mm_s = 0;  // any speed
  ToolTracker tracker(std::move(owned), params);
  const cv::Mat frame = test::tissue(kFrame, 3);
  int occluded = 0;
  for (int i = 0; i < 40; ++i)
    occluded += stateOf(tracker.update(frame, pts(i)), "left").visibility == ToolVisibility::kOccluded;
  return occluded;
}

TEST(ToolTracker, ACarriedTipIsNotReportedOnceTheFilterIsUnsure) {
  EXPECT_EQ(framesReportedOccluded(0), 25);  // max_occluded_s at 25 fps
  const int shown = framesReportedOccluded(8);
  EXPECT_GE(shown, 2);
  EXPECT_LT(shown, 12);
}

// 20 px per frame at 384 px and 25 fps is 156 mm/s: the image is smeared and a withdrawal
// outruns any prediction, so the lost tip is not carried on.
TEST(ToolTracker, ATipLostAtSpeedIsNotCarried) {
  EXPECT_EQ(framesReportedOccluded(0, 20, 100), 0);
  EXPECT_GT(framesReportedOccluded(0, 20, 0), 2);
  EXPECT_EQ(framesReportedOccluded(0, 6, 100), 25);  // 47 mm/s: carried
}

// 4:3 footage pillarboxed in a 16:9 frame (bars 80 px wide at 640x360): a tip lost as it moves
// out of the picture at 8 px a frame (37 mm/s, carried) has left the view once its prediction
// enters the black bar, not only once it leaves the frame 10 frames later.
TEST(ToolTracker, ATipCarriedIntoALetterboxBarIsOutOfView) {
  const cv::Size size(640, 360);
  cv::Mat frame = test::tissue(size, 4);
  cv::Mat noise(size, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(6));  // compressed black is not 0
  for (const cv::Rect bar : {cv::Rect(0, 0, 80, 360), cv::Rect(560, 0, 80, 360)})
    noise(bar).copyTo(frame(bar));
  auto owned = std::make_unique<ScriptedDetector>();
  for (int i = 0; i < 10; ++i) owned->tips.push_back({{480.0 + 8 * i, 180}});  // to x = 552
  owned->dirs.assign(10, cv::Vec2d(1, 0));  // the right hand's, withdrawn towards its trocar
  ToolTrackerParams params;
  params.optical_flow = false;  // the prediction alone carries it
  ToolTracker tracker(std::move(owned), params);
  int in_bar = 0, carried = 0;
  for (int i = 0; i < 25; ++i) {
    const ToolState s = stateOf(tracker.update(frame, pts(i)), "right");
    if (i < 10 || s.visibility == ToolVisibility::kOutOfView) continue;
    ++carried;
    in_bar += s.tip_px.x > 562;
  }
  EXPECT_EQ(in_bar, 0);
  EXPECT_GE(carried, 1);  // carried while its prediction is still in the picture
}

// Open jaws at the image border, from frame 10 on seen as one blade (its partner past the
// border, the shaft out of view): that blade's end lies 9 px off the tip and points 15 degrees
// off the axis. The tip keeps the offset from the blade's end that it had when the blade was
// first seen alone, so it moves with the blade. Closed jaws seen as one blade point along the
// axis and are taken where they are.
TEST(ToolTracker, OneBladeOfOpenJawsAtTheBorderIsNotTheTip) {
  for (const bool open : {true, false}) {
    auto owned = std::make_unique<ScriptedDetector>();
    const cv::Point2d offset = open ? cv::Point2d(2, 9) : cv::Point2d(0, 0);
    const double turn = (open ? 15 : 2) * CV_PI / 180;
    const cv::Vec2d axis(-1, 0), blade(-std::cos(turn), std::sin(turn));
    for (int i = 0; i < 24; ++i) {
      const bool one = i >= 10;
      owned->tips.push_back(
          {cv::Point2d(200.0 - 3 * i, 100.0 - 2 * i) + (one ? offset : cv::Point2d())});
      owned->dirs.push_back(one ? blade : axis);
      owned->one_blade.push_back(one);
    }
    const auto states = runScripted(std::move(owned), 24);
    for (int i = 10; i < 24; ++i) {
      const ToolState& s = states[i];
      EXPECT_EQ(s.visibility, ToolVisibility::kVisible) << "frame " << i;
      EXPECT_LT(cv::norm(s.tip_px - cv::Point2d(200.0 - 3 * i, 100.0 - 2 * i)), open ? 1.5 : 0.1)
          << (open ? "open" : "closed") << " jaws, frame " << i << ": " << s.tip_px;
    }
  }
}

// Jaws `jaw_px` long pivoting at `neck`, pointing right (the trocar on the left), scripted as
// the shaft detector reports them: whole (the closed-jaw tip, the axis and the jaw length), as
// one blade `half_deg` off the axis whose partner is past the border (that blade's far end and
// its direction, measured `bias_deg` off its true one, as off a blob's edge), or not at all.
struct ScriptedJaws {
  ScriptedDetector* detector;
  double jaw_px = 60;
  static cv::Point2d tipOf(cv::Point2d neck, double jaw_px) {
    return neck + cv::Point2d(jaw_px, 0);
  }
  void whole(cv::Point2d neck) { add(tipOf(neck, jaw_px), {-1, 0}, false, jaw_px); }
  // One blade `half_deg` off the axis, its direction measured `bias_deg` further; `thin`: the
  // detector saw it thinner than closed jaws.
  void blade(cv::Point2d neck, double half_deg, double bias_deg = 0, bool thin = false) {
    const double h = half_deg * CV_PI / 180, m = (half_deg + bias_deg) * CV_PI / 180;
    add(neck + jaw_px * cv::Point2d(std::cos(h), std::sin(h)), {-std::cos(m), -std::sin(m)}, true,
        0, true, thin);
  }
  void none() { add({}, {-1, 0}, false, 0, false); }
  void add(cv::Point2d tip, cv::Vec2d dir, bool one, double length, bool seen = true,
           bool thin = false) {
    detector->tips.push_back(seen ? std::vector<cv::Point2d>{tip} : std::vector<cv::Point2d>{});
    detector->dirs.push_back(dir);
    detector->one_blade.push_back(one);
    detector->thin_blade.push_back(thin);
    detector->jaw_lengths.push_back(length);
  }
};

cv::Point2d neckAt(int i, cv::Point2d velocity = {2, 1}) {
  return cv::Point2d(120, 140) + velocity * static_cast<double>(i);
}

// Frames [from, to) of runScripted's states show the tip within max_px of the scripted jaws'
// closed-jaw tip (60 px jaws at neckAt(i)).
void expectShownAtTheTip(const std::vector<ToolState>& states, int from, int to, double max_px) {
  for (int i = from; i < to; ++i) {
    EXPECT_EQ(states[i].visibility, ToolVisibility::kVisible) << "frame " << i;
    EXPECT_LT(cv::norm(states[i].tip_px - ScriptedJaws::tipOf(neckAt(i), 60)), max_px)
        << "frame " << i << ": " << states[i].tip_px;
  }
}

// One blade 15 degrees off the axis lies 16 px from the tip, past the gate: the jaw length
// says it is this instrument's, and as the jaws open on (to 28 degrees, 14 px more) the tip
// turns with the blade. The blade's direction is measured 4 degrees off: only its turn counts
// (not left to a second track, and no kept offset drifting 14 px).
TEST(ToolTracker, TheTipOfJawsOpeningWhileOneBladeIsSeenTurnsWithTheBlade) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i));
  for (int i = 10; i < 24; ++i) jaws.blade(neckAt(i), 15 + (i - 10), 4);
  const auto states = runScripted(std::move(owned), 24);
  expectShownAtTheTip(states, 10, 24, 1.5);
}

// Five frames unseen (carried), then one blade 20 degrees off: its track's axis, from before
// the gap, still tells it from the tip (the blade's end taking the track over would be 21 px
// off).
TEST(ToolTracker, OneBladeAfterAFewMissedFramesIsJudgedAgainstTheAxisBeforeThem) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i));
  for (int i = 10; i < 15; ++i) jaws.none();
  for (int i = 15; i < 25; ++i) jaws.blade(neckAt(i), 20);
  const auto states = runScripted(std::move(owned), 25);
  expectShownAtTheTip(states, 15, 25, 1.5);
}

// Ten frames unseen (0.4 s), then closed jaws seen as one blade, 12 degrees off the axis from
// before the gap (the instrument turned meanwhile): the axis is too old to tell them from one
// blade of open jaws, and their end is the tip (not held where the carried prediction was,
// 12 px off).
TEST(ToolTracker, OneBladeAfterALongGapIsNotJudgedAgainstTheOldAxis) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i));
  for (int i = 10; i < 20; ++i) jaws.none();
  const double turn = 12 * CV_PI / 180;
  const cv::Point2d along(std::cos(turn), std::sin(turn));
  for (int i = 20; i < 30; ++i) jaws.add(neckAt(i) + 60 * along, {-along.x, -along.y}, true, 0);
  const auto states = runScripted(std::move(owned), 30);
  for (int i = 21; i < 30; ++i)
    EXPECT_LT(cv::norm(states[i].tip_px - (neckAt(i) + 60 * along)), 1.5)
        << "frame " << i << ": " << states[i].tip_px;
}

// Jaws opening a degree a frame while one blade is seen: each frame's blade lies within 6
// degrees of the last, and the axis is not turned by them, so once the blade lies 6 degrees off
// the axis it is not the tip (an axis following the blade would reach 19 degrees, 20 px).
// What is left, about 7 px, is the blade taken as closed jaws up to 6 degrees.
TEST(ToolTracker, JawsOpeningALittleAtATimeDoNotTurnTheAxis) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i));
  for (int i = 10; i < 30; ++i) jaws.blade(neckAt(i), i - 10);
  const auto states = runScripted(std::move(owned), 30);
  for (int i = 10; i < 30; ++i)
    EXPECT_LT(cv::norm(states[i].tip_px - ScriptedJaws::tipOf(neckAt(i), 60)), 8.0)
        << "frame " << i << ": " << states[i].tip_px;
}

// Open jaws moving out through the bottom border, their upper blade seen alone: the tip held
// off it is shown while it is in the frame, and not once it lies past the border (where it
// would be paired with the other tool).
TEST(ToolTracker, ATipHeldOffOneBladeIsNotShownPastTheBorder) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  const cv::Point2d down(0, 7);
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i, down));
  for (int i = 10; i < 30; ++i) jaws.blade(neckAt(i, down), -15);
  const auto states = runScripted(std::move(owned), 30);
  for (int i = 10; i < 30; ++i) {
    const cv::Point2d tip = ScriptedJaws::tipOf(neckAt(i, down), 60);
    const bool in_frame = tip.y < kFrame.height;  // past it by 6 px and more, or inside
    EXPECT_EQ(states[i].visibility,
              in_frame ? ToolVisibility::kVisible : ToolVisibility::kOutOfView)
        << "frame " << i << ", tip at " << tip;
    if (in_frame) {
      EXPECT_LT(cv::norm(states[i].tip_px - tip), 1.5) << "frame " << i;
    }
  }
}

// Jaws closing back towards the axis while one blade too thin to be the whole jaws is seen:
// the tip stays held off it as the blade turns, within 6 degrees of the axis too (the blade's
// end taken as the tip would be up to 6 px off, and 22 px where the axis is stale).
TEST(ToolTracker, AThinBladeTurningBackTowardsTheAxisStaysHeld) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 10; ++i) jaws.whole(neckAt(i));
  for (int i = 10; i < 15; ++i) jaws.blade(neckAt(i), 20, 0, true);
  for (int i = 15; i < 25; ++i) jaws.blade(neckAt(i), 20 - 2 * (i - 14), 0, true);
  const auto states = runScripted(std::move(owned), 25);
  expectShownAtTheTip(states, 10, 25, 1.5);
}

// A track started from one blade alone (open jaws entering with the other blade past the
// border) has that blade's end as its tip and its direction as its axis; once the whole jaws
// are seen, 20 px away, they take it over (not a second copy of it, ignored).
TEST(ToolTracker, ATrackStartedFromOneBladeIsTakenOverByTheWholeJaws) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  for (int i = 0; i < 6; ++i) jaws.blade(neckAt(i), 19);
  for (int i = 6; i < 16; ++i) jaws.whole(neckAt(i));
  const auto states = runScripted(std::move(owned), 16);
  expectShownAtTheTip(states, 6, 16, 1e-6);
}

// A tip placed from one blade (held off it, the first frame at the prediction; or the blade's
// end on a track started from it) on a tool moving at 140 mm/s, past max_carried_speed_mm_s,
// is as unsure as a carried tip, and not reported; at 14 mm/s it is.
TEST(ToolTracker, OneBladeOnAFastToolIsNotReported) {
  const cv::Point2d fast(18, 0), slow(1.8, 0);  // px a frame: 450 / 45 px/s at 3.2 px/mm
  for (const cv::Point2d v : {fast, slow}) {
    auto owned = std::make_unique<ScriptedDetector>();
    ScriptedJaws jaws{owned.get()};
    for (int i = 0; i < 8; ++i) jaws.whole(neckAt(i, v) - cv::Point2d(60, 0));
    for (int i = 8; i < 11; ++i) jaws.blade(neckAt(i, v) - cv::Point2d(60, 0), 20);
    // Along its own axis: shown at any axial speed here, to see the held blade's own rule.
    ToolTrackerParams params;
    params.max_shown_axial_speed_mm_s = 0;
    const auto states = runScripted(std::move(owned), 11, params);
    const bool hidden = v == fast;
    EXPECT_EQ(states[7].visibility, ToolVisibility::kVisible);
    for (int i = 8; i < 11; ++i)
      EXPECT_EQ(states[i].visibility,
                hidden ? ToolVisibility::kOutOfView : ToolVisibility::kVisible)
          << "held, frame " << i << ", " << v.x << " px a frame";
  }
}

// An instrument lost while sliding along its own axis faster than max_carried_axial_speed_mm_s
// (90 mm/s; 70 by default) is not shown carried: the flow cannot see that motion, and a
// withdrawal accelerates past the prediction. One lost while sliding at 40 mm/s is.
TEST(ToolTracker, ATipLostWhileSlidingAlongItsAxisIsNotCarried) {
  for (const double mm_s : {90.0, 40.0}) {
    auto owned = std::make_unique<CandidateScript>();
    const double px_frame = mm_s * kFrame.width / 120.0 / kFps;  // view_width_mm 120
    for (int i = 0; i < 10; ++i)
      owned->frames.push_back({candidateAt({200.0 - px_frame * i, 140}, {-1, 0})});
    const auto states = runScripted(std::move(owned), 13);
    for (int i = 2; i < 13; ++i) {
      const ToolVisibility carried =
          mm_s > 70 ? ToolVisibility::kOutOfView : ToolVisibility::kOccluded;
      EXPECT_EQ(states[i].visibility, i < 10 ? ToolVisibility::kVisible : carried)
          << mm_s << " mm/s, frame " << i;
    }
  }
}

// The shaft detector until frame `from`, then nothing (the jaws blurred beyond recognition).
class BlindFrom : public ToolDetector {
 public:
  explicit BlindFrom(int from) : from_(from) {}
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px) override {
    return frame_++ < from_ ? shaft_.detect(bgr, search_px) : std::vector<ToolCandidate>{};
  }
  std::string name() const override { return "blind"; }

 private:
  ShaftDetector shaft_;
  int from_, frame_ = 0;
};

// An instrument held still, then withdrawn along its axis at `mm_s` from the frame its
// detection is lost: the states of the 5 frames after that.
std::vector<ToolState> withdrawnUnseen(double mm_s) {
  ToolTrackerParams params;
  params.tools = {"left"};
  ToolTracker tracker(std::make_unique<BlindFrom>(10), params);
  const double px_frame = mm_s * kFrame.width / 120.0 / kFps;  // view_width_mm 120
  std::vector<ToolState> out;
  for (int i = 0; i < 15; ++i) {
    test::DrawnTool tool;
    tool.tip = {250.0 - px_frame * std::max(0, i - 9), 140};
    tool.trocar = {-400, 150};
    tool.band = cv::Scalar(200, 200, 200);  // something on the shaft the flow can see slide
    const ToolState s = stateOf(tracker.update(render(i, {tool}), pts(i)), "left");
    if (i >= 10) out.push_back(s);
  }
  return out;
}

// Lost as it starts to slide back along its axis, an instrument is not shown carried once the
// flow sees it slide faster than max_carried_axial_speed_mm_s (70 mm/s): the prediction lags
// the withdrawal by tens of pixels. At 30 mm/s it is carried and shown.
TEST(ToolTracker, ATipTheFlowSeesSlidingAlongItsAxisIsNotShownCarried) {
  const auto fast = withdrawnUnseen(150), slow = withdrawnUnseen(30);
  for (size_t i = 0; i < fast.size(); ++i) {
    EXPECT_EQ(fast[i].visibility, ToolVisibility::kOutOfView) << "150 mm/s, frame " << i + 10;
    EXPECT_EQ(slow[i].visibility, ToolVisibility::kOccluded) << "30 mm/s, frame " << i + 10;
  }
}

// Detected while it slides along its own axis faster than max_shown_axial_speed_mm_s (105 mm/s),
// an instrument's tip is not shown (its jaws blur along the axis: a withdrawal); at 60 mm/s,
// or at 150 mm/s across its axis, it is.
TEST(ToolTracker, ATipDetectedWhileSlidingFastAlongItsAxisIsNotShown) {
  for (const auto& [mm_s, along] : {std::pair{150.0, true}, {60.0, true}, {150.0, false}}) {
    auto owned = std::make_unique<CandidateScript>();
    const double px_frame = mm_s * kFrame.width / 120.0 / kFps;  // view_width_mm 120
    const cv::Point2d step = along ? cv::Point2d(-px_frame, 0) : cv::Point2d(0, px_frame);
    for (int i = 0; i < 8; ++i) owned->frames.push_back({candidateAt({250, 60}, {-1, 0})});
    for (int i = 0; i < 5; ++i)
      owned->frames.push_back({candidateAt(cv::Point2d(250, 60) + step * (i + 1.0), {-1, 0})});
    ToolTrackerParams params;
    params.max_carried_speed_mm_s = 0;
    params.gate_chi2 = 1e6;  // the jumps are not what is tested
    const auto states = runScripted(std::move(owned), 13, params);
    for (int i = 2; i < 13; ++i) {
      const bool hidden = along && mm_s > 105 && i >= 8;
      EXPECT_EQ(states[i].visibility,
                hidden ? ToolVisibility::kOutOfView : ToolVisibility::kVisible)
          << mm_s << " mm/s " << (along ? "along" : "across") << ", frame " << i;
    }
  }
}

// A track that has seen only one blade of its instrument does not know where the tip is (open
// jaws, the other blade past the border: up to 2 L sin(opening / 2) from the blade's end), and
// is not shown, however slowly it moves, until the whole jaws are seen; then it is.
TEST(ToolTracker, ATrackThatHasSeenOnlyOneBladeIsNotShown) {
  auto owned = std::make_unique<ScriptedDetector>();
  ScriptedJaws jaws{owned.get()};
  const cv::Point2d slow(1.8, 0);
  for (int i = 0; i < 8; ++i) jaws.blade(neckAt(i, slow) - cv::Point2d(60, 0), 20);
  for (int i = 8; i < 12; ++i) jaws.whole(neckAt(i, slow) - cv::Point2d(60, 0));
  const auto states = runScripted(std::move(owned), 12);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(states[i].visibility, ToolVisibility::kOutOfView) << "one blade, frame " << i;
  for (int i = 8; i < 12; ++i) {
    EXPECT_EQ(states[i].visibility, ToolVisibility::kVisible) << "whole jaws, frame " << i;
    EXPECT_LT(
        cv::norm(states[i].tip_px - ScriptedJaws::tipOf(neckAt(i, slow) - cv::Point2d(60, 0), 60)),
        1e-9)
        << "frame " << i;
  }
}

TEST(ToolTracker, EveryConfiguredToolHasAStateStampedInOrder) {
  ToolTrackerParams params;
  params.tools = {"right", "left", "third"};
  ToolTracker tracker(std::make_unique<ShaftDetector>(), params);
  const auto states = tracker.update(test::tissue(kFrame, 2), 0);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_EQ(states[0].id, "right");
  EXPECT_EQ(states[2].id, "third");
  for (const auto& s : states) EXPECT_EQ(s.visibility, ToolVisibility::kOutOfView);
}

}  // namespace
}  // namespace lapar
