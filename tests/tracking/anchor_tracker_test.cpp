// AnchorTracker on synthetic sequences with exact truth: accuracy under camera motion, never
// "tracking" while covered, re-acquisition, acquisition on another view, and the baselines.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "tests/tracking/anchor_test_scenes.h"
#include "tracking/anchor/anchor_geometry.h"
#include "tracking/anchor/anchor_tracker.h"

namespace lapar {
namespace {

using test::pointError;
using test::renderSequence;
using test::SceneFrame;
using test::viewOf;

const cv::Size kFrame(480, 360);

const cv::Mat& texture() {
  static const cv::Mat t = test::proceduralTexture({1000, 800}, 7);
  return t;
}

AnchorSpec pointAnchor(const std::string& id, cv::Point2d p, double r = 40) {
  return {id, pointRegion(p, r)};
}

// Pan, zoom, roll and tilt together, smooth, up to ~6 px per frame.
cv::Matx33d wanderingView(int k) {
  const double t = k / 30.0;
  return viewOf(kFrame, {500 + 60 * std::sin(t * 2.1), 400 + 35 * std::sin(t * 1.3)},
                1.0 + 0.2 * std::sin(t * 1.7), 0.35 * std::sin(t * 1.1),
                {0.08 * std::sin(t), 0.05});
}

// Registered from the background's prediction, and (the rule off) from the anchor's own flow.
class LaparAnchorsFollowing : public ::testing::TestWithParam<bool> {};

TEST_P(LaparAnchorsFollowing, StayWithinAPixelUnderCameraMotion) {
  const auto frames = renderSequence(texture(), kFrame, 60, wanderingView);
  LaparTrackerParams params;
  params.register_from_background = GetParam();
  auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
  const std::vector<AnchorSpec> anchors = {
      pointAnchor("a", {170, 130}), pointAnchor("b", {320, 230}),
      {"c", polygonRegion({{200, 100}, {290, 110}, {250, 180}})}};
  for (const auto& a : anchors) tracker->addAnchor(a, frames[0].frame.image);
  std::vector<double> errors;
  for (const SceneFrame& f : frames) {
    const auto states = tracker->update(f.frame);
    ASSERT_EQ(states.size(), anchors.size());
    for (size_t i = 0; i < states.size(); ++i) {
      const double inside =
          fractionInside(mapPoints(f.truth, anchors[i].region.outline), kFrame);
      if (inside < 0.98) continue;  // partly out of the picture: either answer is fine
      ASSERT_TRUE(hasPose(states[i].status)) << "frame " << f.frame.index << " " << states[i].id;
      errors.push_back(pointError(states[i].reference_to_frame, f.truth, anchors[i].region.point));
      EXPECT_GT(states[i].inliers, 10);
      EXPECT_GT(states[i].confidence, 0.3);
      EXPECT_EQ(states[i].time_since_good_s, 0.0);
    }
  }
  std::sort(errors.begin(), errors.end());
  ASSERT_GT(errors.size(), 150u);
  EXPECT_LT(errors[errors.size() / 2], 0.3);
  EXPECT_LT(errors.back(), 1.5);
}

INSTANTIATE_TEST_SUITE_P(FromBackgroundAndFromFlow, LaparAnchorsFollowing, ::testing::Bool());

TEST(LaparAnchors, FastShakeOfThirtyPixelsPerFrame) {
  // Alternating jumps: the worst case for a constant-velocity prediction.
  auto view = [](int k) {
    const double dx = (k % 2 ? 15.0 : -15.0) + 40 * std::sin(k * 0.3);
    return viewOf(kFrame, {500 + dx, 400 + 0.5 * dx});
  };
  const auto frames = renderSequence(texture(), kFrame, 30, view);
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  const AnchorSpec a = pointAnchor("a", {240, 180});
  tracker->addAnchor(a, frames[0].frame.image);
  for (const SceneFrame& f : frames) {
    const AnchorState s = tracker->update(f.frame)[0];
    ASSERT_TRUE(hasPose(s.status)) << "frame " << f.frame.index;
    EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 1.0);
  }
}

// A textured patch (another part of the texture) slides over the anchor, covers it fully for
// frames 12..23, and leaves; the camera keeps panning.
void paintOccluder(int k, cv::Mat& image, const cv::Matx33d& truth, cv::Point2d anchor) {
  const double cover = k < 8 ? 0 : k < 12 ? (k - 8) / 4.0 : k < 24 ? 1 : k < 28 ? (28 - k) / 4.0 : 0;
  if (cover <= 0) return;
  const cv::Point2d p = applyHomography(truth, anchor);
  const int w = 110, h = 110;
  const cv::Rect box(cvRound(p.x - w / 2.0), cvRound(p.y - h / 2.0 - (1 - cover) * 120), w, h);
  const cv::Rect clipped = box & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.empty()) return;
  texture()(cv::Rect(20, 20, w, h))(clipped - box.tl()).copyTo(image(clipped));
}

// Frames 12..23 of a panning view with the anchor fully covered by a textured patch.
std::vector<SceneFrame> coveredAnchorFrames(const AnchorSpec& a) {
  auto view = [](int k) { return viewOf(kFrame, {500 + 2.0 * k, 400 + 1.0 * k}); };
  std::vector<SceneFrame> frames = renderSequence(texture(), kFrame, 40, view);
  for (auto& f : frames) {
    cv::Mat image = f.frame.image;
    paintOccluder(static_cast<int>(f.frame.index), image, f.truth, a.region.point);
  }
  return frames;
}

// Per frame of coveredAnchorFrames: the anchor's state, and its error when it has a pose.
struct CoveredRun {
  std::vector<AnchorState> states;
  std::vector<double> errors;
};

CoveredRun trackCovered(const LaparTrackerParams& params) {
  const AnchorSpec a = pointAnchor("a", {240, 180});
  const std::vector<SceneFrame> frames = coveredAnchorFrames(a);
  auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
  tracker->addAnchor(a, frames[0].frame.image);
  CoveredRun run;
  for (const SceneFrame& f : frames) {
    run.states.push_back(tracker->update(f.frame)[0]);
    run.errors.push_back(pointError(run.states.back().reference_to_frame, f.truth,
                                    a.region.point));
  }
  return run;
}

TEST(LaparAnchors, FullyCoveredIsCarriedByTheBackgroundAndVerifiedAgain) {
  const CoveredRun run = trackCovered({});
  for (int k = 0; k < static_cast<int>(run.states.size()); ++k) {
    const AnchorState& s = run.states[k];
    ASSERT_TRUE(hasPose(s.status)) << "frame " << k;
    EXPECT_LT(run.errors[k], 2.0) << "frame " << k;
    if (k >= 12 && k < 24) {
      EXPECT_LT(s.confidence, 0.5) << "carried, frame " << k;
      EXPECT_EQ(s.inliers, 0) << "frame " << k;
    }
  }
  // Verified again (full confidence) soon after the region is clear.
  int verified_after = -1;
  for (int k = 28; k < static_cast<int>(run.states.size()) && verified_after < 0; ++k)
    if (run.states[k].inliers > 0) verified_after = k;
  ASSERT_GE(verified_after, 0) << "never verified again";
  EXPECT_LE(verified_after - 28, 5);
}

TEST(LaparAnchors, FullyCoveredIsNeverTrackingWithoutCarrying) {
  LaparTrackerParams params;
  params.carry_max_frames = 0;
  const CoveredRun run = trackCovered(params);
  int first_good_after = -1, lost_frames = 0;
  for (int k = 0; k < static_cast<int>(run.states.size()); ++k) {
    const AnchorState& s = run.states[k];
    if (hasPose(s.status)) {
      EXPECT_LT(run.errors[k], 2.0) << "tracking but wrong at frame " << k;
    }
    if (k >= 12 && k < 24) {
      EXPECT_EQ(s.status, AnchorStatus::kLost) << "frame " << k;
      EXPECT_EQ(s.confidence, 0.0);
      ++lost_frames;
    }
    if (k == 23) {
      EXPECT_GT(s.time_since_good_s, 0.3);
    }
    if (k >= 28 && first_good_after < 0 && hasPose(s.status)) first_good_after = k;
  }
  EXPECT_EQ(lost_frames, 12);
  ASSERT_GE(first_good_after, 0) << "never re-acquired";
  EXPECT_LE(first_good_after - 28, 5);
}

TEST(LaparAnchors, CarryingEndsAtItsLimit) {
  LaparTrackerParams params;
  params.carry_max_frames = 4;
  const CoveredRun run = trackCovered(params);
  // Covered from frame 12 on (half covered from 10): carried for at most 4 frames, then lost.
  for (int k = 17; k < 24; ++k) EXPECT_EQ(run.states[k].status, AnchorStatus::kLost) << k;
  for (int k = 0; k < static_cast<int>(run.states.size()); ++k)
    if (hasPose(run.states[k].status)) {
      EXPECT_LT(run.errors[k], 2.0) << "frame " << k;
    }
}

// From frame 1 on, a dense grid of tiny saturated glints (over-exposure on wet tissue) is fixed
// over anchor "a": no corner of it can be followed, but its picture between them still matches.
std::vector<AnchorState> trackUnderGlints(const LaparTrackerParams& params,
                                          std::vector<double>& errors) {
  const AnchorSpec a = pointAnchor("a", {240, 180}), b = pointAnchor("b", {120, 110});
  auto view = [](int k) { return viewOf(kFrame, {500 + 2.0 * k, 400 + 1.0 * k}); };
  auto paint = [](int k, cv::Mat& image) {
    if (k == 0) return;
    for (int y = 130; y <= 230; y += 12)
      for (int x = 190; x <= 290; x += 12) cv::circle(image, {x, y}, 1, 255, cv::FILLED);
  };
  const auto frames = renderSequence(texture(), kFrame, 30, view, paint);
  auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
  tracker->addAnchor(a, frames[0].frame.image);
  tracker->addAnchor(b, frames[0].frame.image);
  std::vector<AnchorState> states;
  for (const SceneFrame& f : frames) {
    states.push_back(tracker->update(f.frame)[0]);
    errors.push_back(pointError(states.back().reference_to_frame, f.truth, a.region.point));
  }
  return states;
}

TEST(LaparAnchors, CarriedWhileItLooksRightBeyondTheCarryLimit) {
  LaparTrackerParams params;
  params.carry_max_frames = 4;
  std::vector<double> errors;
  const auto with = trackUnderGlints(params, errors);
  for (size_t k = 0; k < with.size(); ++k) {
    ASSERT_TRUE(hasPose(with[k].status)) << "frame " << k;
    EXPECT_LT(errors[k], 2.0) << "frame " << k;
  }
  params.carry_by_appearance = false;
  errors.clear();
  const auto without = trackUnderGlints(params, errors);
  const auto lost = std::count_if(without.begin(), without.end(),
                                  [](const AnchorState& s) { return !hasPose(s.status); });
  EXPECT_GT(lost, 10) << "the scene does not test the rule: its features could be followed";
}

TEST(LaparAnchors, GlareThatStaysWithTheLightDoesNotPullTheAnchor) {
  // Saturated, flickering highlights with soft rims fixed in the picture (the light travels
  // with the camera) over the anchors from the first frame on, while low-contrast tissue pans
  // under them.
  cv::Mat tissue;
  texture().convertTo(tissue, -1, 0.35, 0.65 * cv::mean(texture())[0]);
  const std::vector<cv::Point> glints = {{226, 170}, {252, 194}, {236, 204}, {118, 118},
                                         {142, 140}, {126, 150}};
  auto view = [](int k) { return viewOf(kFrame, {500 + 2.5 * k, 400 + 1.0 * k}); };
  auto paint = [&](int k, cv::Mat& image) {
    cv::Mat light = cv::Mat::zeros(image.size(), CV_8U);
    for (size_t i = 0; i < glints.size(); ++i)
      if ((k + static_cast<int>(i)) % 3 != 0)
        cv::ellipse(light, glints[i], {20, 11}, 30.0 * i, 0, 360, 255, cv::FILLED);
    cv::Mat rim;
    cv::GaussianBlur(light, rim, {0, 0}, 3);
    cv::max(image, rim, image);
    image.setTo(255, light);
  };
  const auto frames = renderSequence(tissue, kFrame, 40, view, paint);
  // Anchor-frames reported within 3 px, and those reported further off.
  auto run = [&](const LaparTrackerParams& params) {
    auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
    const AnchorSpec a = pointAnchor("a", {240, 180}), b = pointAnchor("b", {130, 130});
    tracker->addAnchor(a, frames[0].frame.image);
    tracker->addAnchor(b, frames[0].frame.image);
    std::pair<int, int> good_bad{0, 0};
    for (const SceneFrame& f : frames) {
      const auto states = tracker->update(f.frame);
      for (size_t i = 0; i < 2; ++i) {
        if (!hasPose(states[i].status)) continue;
        const double e = pointError(states[i].reference_to_frame, f.truth,
                                    (i ? b : a).region.point);
        (e < 3.0 ? good_bad.first : good_bad.second)++;
      }
    }
    return good_bad;
  };
  LaparTrackerParams without;
  without.templ.glare_level = without.background.glare_level = 256;
  without.carry_max_frames = 0;
  LaparTrackerParams with;
  with.carry_max_frames = 0;  // each anchor on its own
  const auto [good_with, bad_with] = run(with);
  const auto [good_without, bad_without] = run(without);
  EXPECT_EQ(bad_with, 0);
  EXPECT_GE(good_with, 76);  // of 80 anchor-frames
  EXPECT_LT(good_without + 10, good_with) << "the scene does not test the rule";
  EXPECT_GT(bad_without, 0) << "without the rule glare pulls anchors off";
}

TEST(LaparAnchors, AnchorsMarkedOnABlurredFrameTrackFromThatFrame) {
  // A fast camera: every frame, the reference included, is smeared; the anchor's cells are all
  // flatter than the absolute texture floor.
  cv::Mat tissue;
  texture().convertTo(tissue, -1, 0.08, 0.92 * cv::mean(texture())[0]);
  auto view = [](int k) { return viewOf(kFrame, {500 + 3.0 * k, 400}); };
  auto smear = [](int, cv::Mat& image) { cv::GaussianBlur(image, image, {0, 0}, 5); };
  const auto frames = renderSequence(tissue, kFrame, 10, view, smear, 0.5);
  auto first_tracked = [&](const LaparTrackerParams& params) {
    auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
    const AnchorSpec a = pointAnchor("a", {240, 180});
    tracker->addAnchor(a, frames[0].frame.image);
    for (const SceneFrame& f : frames) {
      const AnchorState s = tracker->update(f.frame)[0];
      if (hasPose(s.status)) {
        EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 2.0);
        return static_cast<int>(f.frame.index);
      }
    }
    return -1;
  };
  LaparTrackerParams without;
  without.templ.relative_texture = 0;
  EXPECT_EQ(first_tracked({}), 0);
  EXPECT_NE(first_tracked(without), 0) << "the scene does not test the rule";
}

TEST(LaparAnchors, BackgroundMotionPredictsThroughASuddenReversal) {
  // The camera pans right, then jerks back at 36 px a frame: the anchor's own constant velocity
  // predicts it 48 px the wrong way; the picture as a whole says where it went.
  auto x = [](int k) { return k <= 10 ? 12.0 * k : 120.0 - 36.0 * (k - 10); };
  auto view = [&](int k) { return viewOf(kFrame, {500 + x(k), 400}); };
  // Smeared along the motion, as a fast camera's frames are.
  auto smear = [&](int k, cv::Mat& image) {
    const int length = static_cast<int>(std::abs(x(k) - x(k - 1)) / 2) | 1;
    cv::blur(image, image, {length, 1});
  };
  const auto frames = renderSequence(texture(), kFrame, 16, view, smear);
  auto lost_frames = [&](const LaparTrackerParams& params) {
    auto tracker = createAnchorTracker(TrackerMethod::kLapar, params);
    const AnchorSpec a = pointAnchor("a", {240, 180}, 30);
    tracker->addAnchor(a, frames[0].frame.image);
    int lost = 0;
    for (const SceneFrame& f : frames) {
      const AnchorState s = tracker->update(f.frame)[0];
      if (!hasPose(s.status)) {
        ++lost;
      } else {
        EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 2.0);
      }
    }
    return lost;
  };
  LaparTrackerParams own_velocity;
  own_velocity.background_prediction = false;
  EXPECT_EQ(lost_frames({}), 0);
  EXPECT_GT(lost_frames(own_velocity), 2) << "the scene does not test the rule";
}

TEST(LaparAnchors, LeavesTheViewAndIsFoundWhenItReturns) {
  // The camera pans 300 px away and back; anchor "a" leaves the frame, "b" stays in view.
  auto view = [](int k) {
    return viewOf(kFrame, {500 + 300 * std::sin(CV_PI * k / 50.0), 400});
  };
  const auto frames = renderSequence(texture(), kFrame, 50, view);
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  const AnchorSpec a = pointAnchor("a", {120, 180}, 35), b = pointAnchor("b", {400, 180}, 35);
  tracker->addAnchor(a, frames[0].frame.image);
  tracker->addAnchor(b, frames[0].frame.image);
  bool was_lost = false, back = false;
  for (const SceneFrame& f : frames) {
    const AnchorState s = tracker->update(f.frame)[0];
    const cv::Point2d p = applyHomography(f.truth, a.region.point);
    if (p.x < -40) {
      EXPECT_FALSE(hasPose(s.status)) << "frame " << f.frame.index;
      was_lost = true;
    }
    if (hasPose(s.status)) {
      EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 2.0);
      if (was_lost) back = true;
    }
  }
  EXPECT_TRUE(was_lost);
  EXPECT_TRUE(back);
}

TEST(LaparAnchors, AcquiresOnAnotherViewOfTheScene) {
  // The reference is one picture of the scene; the video starts elsewhere, rotated and zoomed.
  cv::Mat reference;
  const cv::Matx33d ref_view = viewOf(kFrame, {450, 380});
  cv::warpPerspective(texture(), reference, ref_view, kFrame);
  auto view = [](int k) { return viewOf(kFrame, {530.0 + k, 430}, 1.3, 0.5, {0.1, 0.0}); };
  const auto frames = renderSequence(texture(), kFrame, 8, view);
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  const AnchorSpec a = {"a", rectRegion({180, 120, 120, 100})};
  tracker->addAnchor(a, reference);
  for (const SceneFrame& f : frames) {
    const AnchorState s = tracker->update(f.frame)[0];
    ASSERT_TRUE(hasPose(s.status)) << "frame " << f.frame.index << ": " << toString(s.status);
    const cv::Matx33d truth = view(static_cast<int>(f.frame.index)) * ref_view.inv();
    EXPECT_LT(pointError(s.reference_to_frame, truth, a.region.point), 1.0);
  }
}

TEST(LaparAnchors, NeverFindsAnAnchorThatIsNotThere) {
  cv::Mat reference;
  cv::warpPerspective(texture(), reference, viewOf(kFrame, {450, 380}), kFrame);
  // A different texture entirely.
  const cv::Mat other = test::proceduralTexture({1000, 800}, 123);
  const auto frames = renderSequence(other, kFrame, 10, [](int) {
    return viewOf(kFrame, {500, 400});
  });
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  tracker->addAnchor(pointAnchor("a", {240, 180}), reference);
  for (const SceneFrame& f : frames)
    EXPECT_EQ(tracker->update(f.frame)[0].status, AnchorStatus::kAcquiring);
}

TEST(LaparAnchors, InstrumentMaskKeepsFeaturesOffTheInstrument) {
  const AnchorSpec a = pointAnchor("a", {240, 180});
  const auto frames = renderSequence(texture(), kFrame, 20, [](int k) {
    return viewOf(kFrame, {500 + 2.0 * k, 400});
  });
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  tracker->addAnchor(a, frames[0].frame.image);
  cv::Mat mask = cv::Mat::zeros(kFrame, CV_8U);
  cv::rectangle(mask, cv::Rect(240, 0, 240, 360), 255, cv::FILLED);  // the right half
  for (const SceneFrame& f : frames) {
    const AnchorState s = tracker->update(f.frame, mask)[0];
    ASSERT_TRUE(hasPose(s.status));
    EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 1.0);
  }
  const std::vector<AnchorDebug> debug = tracker->debug();
  ASSERT_GT(debug[0].features.size(), 10u);
  for (const auto& p : debug[0].features) EXPECT_LT(p.x, 241.0);
}

TEST(LaparAnchors, RejectsUntrackableAndDuplicateAnchors) {
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  const cv::Mat flat(kFrame, CV_8UC1, cv::Scalar(90));
  try {
    tracker->addAnchor(pointAnchor("flat", {240, 180}), flat);
    FAIL() << "a flat region was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too little texture"), std::string::npos) << e.what();
  }
  cv::Mat image;
  cv::warpPerspective(texture(), image, viewOf(kFrame, {500, 400}), kFrame);
  tracker->addAnchor(pointAnchor("a", {240, 180}), image);
  EXPECT_THROW(tracker->addAnchor(pointAnchor("a", {100, 100}), image), UsageError);
  tracker->removeAnchor("a");
  Frame f;
  f.image = image;
  EXPECT_TRUE(tracker->update(f).empty());
}

// A grey reference is used without a copy; building the coarser template scales once blurred
// it in place, so every anchor added after the first saw (and left) a more blurred frame.
TEST(LaparAnchors, AddingAnchorsLeavesTheReferenceImageUntouched) {
  cv::Mat grey;
  cv::warpPerspective(texture(), grey, viewOf(kFrame, {500, 400}), kFrame);
  const cv::Mat original = grey.clone();
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  tracker->addAnchor(pointAnchor("a", {240, 180}, 60), grey);
  tracker->addAnchor(pointAnchor("b", {120, 100}, 50), grey);
  EXPECT_EQ(cv::norm(grey, original, cv::NORM_INF), 0.0);
}

TEST(LaparAnchors, TracksOnTheYPlaneWhenTheFrameHasOne) {
  const auto frames = renderSequence(texture(), kFrame, 5, [](int k) {
    return viewOf(kFrame, {500 + 3.0 * k, 400});
  });
  auto tracker = createAnchorTracker(TrackerMethod::kLapar);
  tracker->addAnchor(pointAnchor("a", {240, 180}), frames[0].frame.image);
  for (const SceneFrame& f : frames) {
    Frame yuv_only;
    yuv_only.yuv.y = f.frame.image;  // as `lapar render` decodes: planes, no BGR image
    yuv_only.pts_us = f.frame.pts_us;
    ASSERT_TRUE(hasPose(tracker->update(yuv_only)[0].status));
  }
}

TEST(Baselines, ThesisFollowsAPointAndCannotRecover) {
  const AnchorSpec a = pointAnchor("a", {240, 180});
  const auto frames = renderSequence(texture(), kFrame, 20, [](int k) {
    return viewOf(kFrame, {500 + 4.0 * k, 400 - 2.0 * k});
  });
  auto tracker = createAnchorTracker(TrackerMethod::kThesis);
  EXPECT_EQ(tracker->name(), "thesis");
  tracker->addAnchor(a, frames[0].frame.image);
  for (const SceneFrame& f : frames) {
    const AnchorState s = tracker->update(f.frame)[0];
    ASSERT_EQ(s.status, AnchorStatus::kTracking);
    EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 1.0);
    EXPECT_EQ(s.reference_to_frame(0, 0), 1.0);  // no model: a shift only
  }
  // Out of the picture: lost, and it stays lost.
  Frame black;
  black.image = cv::Mat::zeros(kFrame, CV_8UC1);
  for (int i = 0; i < 3; ++i) tracker->update(black);
  EXPECT_EQ(tracker->update(frames[0].frame)[0].status, AnchorStatus::kLost);
}

TEST(Baselines, CsrtAndKcfRunBehindTheSameInterface) {
  const AnchorSpec a = pointAnchor("a", {240, 180});
  const auto frames = renderSequence(texture(), kFrame, 10, [](int k) {
    return viewOf(kFrame, {500 + 3.0 * k, 400});
  });
  for (TrackerMethod m : {TrackerMethod::kCsrt, TrackerMethod::kKcf}) {
    auto tracker = createAnchorTracker(m);
    EXPECT_EQ(tracker->name(), toString(m));
    tracker->addAnchor(a, frames[0].frame.image);
    for (const SceneFrame& f : frames) {
      const AnchorState s = tracker->update(f.frame)[0];
      ASSERT_TRUE(hasPose(s.status)) << toString(m) << " frame " << f.frame.index;
      EXPECT_LT(pointError(s.reference_to_frame, f.truth, a.region.point), 4.0) << toString(m);
    }
    EXPECT_EQ(tracker->debug()[0].region.size(), a.region.outline.size());
  }
  EXPECT_EQ(parseTrackerMethod("kcf"), TrackerMethod::kKcf);
  EXPECT_THROW(parseTrackerMethod("sift"), UsageError);
}

}  // namespace
}  // namespace lapar
