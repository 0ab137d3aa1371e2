// The trained tip detector: trained on a few synthetic frames, it finds tips on frames it never
// saw; its model file round-trips and bad model files say where they are wrong. A small
// hand-written OpenCV cascade XML (Debian ships none) loads and detects through the factory.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"
#include "tracking/tools/tool_detector.h"
#include "tracking/tools/trained_detector.h"

namespace lapar {
namespace {

const cv::Size kFrame(384, 288);

// A frame with one or two tools (left, right) at seeded random poses, and their tips.
// zoom: the instruments drawn that much larger (the scope moved closer).
std::pair<cv::Mat, std::vector<TipLabel>> randomFrame(uint64_t seed, bool both_sides = true,
                                                      double zoom = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat frame = test::tissue(kFrame, seed);
  std::vector<TipLabel> tips;
  for (int side = 0; side < 1 + static_cast<int>(both_sides && seed % 2); ++side) {
    test::DrawnTool t;
    t.tip = {side ? 200 + 120 * u(rng) : 60 + 120 * u(rng), 60 + 170 * u(rng)};
    const double angle = (u(rng) - 0.5) * 1.2;
    const double dx = side ? 600 : -600;
    t.trocar = t.tip + cv::Point2d(dx * std::cos(angle), 600 * std::sin(angle));
    t.width_px *= zoom;
    t.jaw_px *= zoom;
    test::drawTool(frame, t);
    tips.push_back({side ? "right" : "left", t.tip});
  }
  return {frame, tips};
}

TipModelParams smallParams() {
  TipModelParams p;
  p.window_px = 48;
  p.positives_per_tip = 8;
  p.rotate_deg = 30;  // the test poses turn by up to +-35 degrees
  p.negatives_per_frame = 40;
  return p;
}

// On frames never trained on: each tool's best candidate finds its tip, and other confident
// candidates are rare.
void expectDetectsHeldOutTips(ToolDetector& detector) {
  int found = 0, total = 0, false_alarms = 0;
  for (uint64_t seed = 1000; seed < 1010; ++seed) {
    const auto [frame, tips] = randomFrame(seed);
    const auto candidates = detector.detect(frame);
    for (const TipLabel& tip : tips) {
      ++total;
      for (const auto& c : candidates)
        if (c.label == tip.tool) {  // the best of this tool's candidates
          found += cv::norm(c.tip_px - tip.tip_px) < 5;
          break;
        }
    }
    for (const auto& c : candidates) {
      bool near = false;
      for (const TipLabel& tip : tips) near = near || cv::norm(c.tip_px - tip.tip_px) < 10;
      false_alarms += !near && c.score >= 0.5;
    }
  }
  EXPECT_GE(found, total * 8 / 10) << found << " of " << total;
  EXPECT_LE(false_alarms, total / 5);
}

TipTrainingSet trainingSet() {
  TipTrainingSet set;
  for (uint64_t seed = 1; seed <= 24; ++seed) {
    auto [frame, tips] = randomFrame(seed);
    set.frames.push_back(frame);
    set.tips.push_back(tips);
  }
  return set;
}

// The shared block lattice scores every window as HOGDescriptor::detect does (same windows,
// same scores), for the model's window sizes, on frames of odd sizes too.
TEST(TrainedTipDetector, TheSharedBlockLatticeScoresWindowsAsHogDetectDoes) {
  const cv::HOGDescriptor block_hog = makeHogBlockDescriptor();
  std::mt19937 rng(5);
  for (const int window : {48, 64}) {
    for (const cv::Size size : {cv::Size(384, 288), cv::Size(203, 117)}) {
      cv::Mat grey;
      cv::cvtColor(randomFrame(7 + window).first, grey, cv::COLOR_BGR2GRAY);
      cv::resize(grey, grey, size, 0, 0, cv::INTER_AREA);
      cv::HOGDescriptor hog(cv::Size(window, window), cv::Size(16, 16), cv::Size(8, 8),
                            cv::Size(8, 8), 9);
      std::vector<float> linear(hog.getDescriptorSize() + 1);
      std::normal_distribution<float> weight(0.0f, 0.05f);
      for (float& w : linear) w = weight(rng);
      hog.setSVMDetector(linear);
      const cv::Size padding(window / 2 / 8 * 8, window / 2 / 8 * 8);
      std::vector<cv::Point> want, got;
      std::vector<double> want_scores, got_scores;
      hog.detect(grey, want, want_scores, -1e9, cv::Size(4, 4), padding);
      HogBlockLattice lattice;
      computeHogBlocks(block_hog, grey, window, lattice);
      scoreHogWindows(lattice, linear, window, -1e9, got, got_scores);
      ASSERT_EQ(got.size(), want.size()) << "window " << window << " size " << size;
      for (size_t i = 0; i < want.size(); ++i) {
        ASSERT_EQ(got[i], want[i]) << "window " << i;
        ASSERT_NEAR(got_scores[i], want_scores[i], 1e-4) << "window " << want[i];
      }
    }
  }
}

TEST(TrainedTipDetector, FindsHeldOutTipsOfBothInstrumentsAndRoundTrips) {
  const TipModel model = trainTipModel(trainingSet(), smallParams());
  ASSERT_EQ(model.parts.size(), 2u);
  EXPECT_EQ(model.parts[0].tool, "left");
  EXPECT_GT(model.negatives, model.parts[0].positives);
  TrainedTipDetector detector(model);
  EXPECT_EQ(detector.tools(), (std::vector<std::string>{"left", "right"}));
  expectDetectsHeldOutTips(detector);
  // The model file gives the same detector back.
  const auto dir = test::scratchDir("trained_svm");
  saveTipModel(dir / "model.yml", model);
  auto loaded = createToolDetector((dir / "model.yml").string());
  EXPECT_EQ(loaded->name(), "hog+svm");
  const auto [frame, tips] = randomFrame(1003);
  const auto a = detector.detect(frame), b = loaded->detect(frame);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(cv::norm(a[i].tip_px - b[i].tip_px), 0, 1e-3);
    EXPECT_EQ(a[i].label, b[i].label);
  }
}

// Held-out tips found within 5 px (each tool's best candidate), of those on frames 1000-1029.
int heldOutTipsFound(ToolDetector& detector, double zoom) {
  int found = 0;
  for (uint64_t seed = 1000; seed < 1030; ++seed) {
    const auto [frame, tips] = randomFrame(seed, true, zoom);
    const auto candidates = detector.detect(frame);
    for (const TipLabel& tip : tips)
      for (const auto& c : candidates)
        if (c.label == tip.tool) {
          found += cv::norm(c.tip_px - tip.tip_px) < 5;
          break;
        }
  }
  return found;
}

// The scope moves in and out during a procedure: trained at one zoom, instruments drawn a
// quarter smaller are found about as often (the positives are rescaled by up to +-25 %;
// rescaled by +-8 % only, 30 of 38 are found).
TEST(TrainedTipDetector, FindsInstrumentsAQuarterSmallerThanTrainedOn) {
  TrainedTipDetector detector(trainTipModel(trainingSet(), smallParams()));
  const int at_trained_zoom = heldOutTipsFound(detector, 1.0);
  const int zoomed_out = heldOutTipsFound(detector, 0.75);
  EXPECT_GE(zoomed_out * 10, at_trained_zoom * 9) << zoomed_out << " of " << at_trained_zoom;
}

TEST(TrainedTipDetector, RedetectLooksForOneToolBelowTheBarInsideTheRegion) {
  const TipModel model = trainTipModel(trainingSet(), smallParams());
  for (const TipModelPart& part : model.parts) {
    EXPECT_LT(part.weak_threshold, part.threshold);
    EXPECT_NEAR(part.weak_threshold, part.typical - 3 * part.score_scale, 1e-9);
  }
  TrainedTipDetector detector(model);
  // A low-contrast frame (a tip seen through smoke): the tip scores lower.
  auto [frame, tips] = randomFrame(1003);
  frame.convertTo(frame, -1, 0.35, 110);
  const TipLabel& tip = tips.front();
  const cv::Rect region(cvRound(tip.tip_px.x) - 15, cvRound(tip.tip_px.y) - 15, 30, 30);
  const auto strong = detector.detect(frame, region);
  const auto weak = detector.redetect(frame, region, tip.tool);
  ASSERT_FALSE(weak.empty());
  EXPECT_GE(weak.size(), std::count_if(strong.begin(), strong.end(), [&](const ToolCandidate& c) {
              return c.label == tip.tool;
            }));
  EXPECT_LT(weak.back().score, 0.5);
  for (const ToolCandidate& c : weak) EXPECT_EQ(c.label, tip.tool);
  EXPECT_LT(cv::norm(weak.front().tip_px - tip.tip_px), 5.0);
  // A model with no lower bar has nothing more to say.
  TipModel flat = model;
  for (TipModelPart& part : flat.parts) part.weak_threshold = part.threshold;
  EXPECT_TRUE(TrainedTipDetector(flat).redetect(frame, region, tip.tool).empty());
}

TEST(TrainedTipDetector, RefusesToTrainWithoutTips) {
  TipTrainingSet set;
  set.frames.push_back(test::tissue(kFrame, 1));
  set.tips.emplace_back();
  EXPECT_THROW(trainTipModel(set, {}), Error);
}

using test::errorOf;

TEST(TrainedTipDetector, BadModelFilesNameFileLineAndKey) {
  const auto dir = test::scratchDir("trained_bad");
  const auto path = dir / "model.yml";
  const std::string head = "%YAML:1.0\n---\ndetector: trained\nfeatures: hog\nclassifier: svm\n";
  std::ofstream(path) << head << "window_px: 64\nwork_width_px: 384\nscales: [ 1. ]\nparts:\n"
                      << "  - { tool: left, threshold: 0., typical: 1., score_scale: 1., linear: [ 1., 2. ] }\n";
  const std::string m = errorOf([&] { loadTipModel(path); });
  EXPECT_NE(m.find(path.string() + ":10: linear: parts: item 1: expected 1765 weights"),
            std::string::npos)
      << m;
  std::ofstream(path) << "%YAML:1.0\n---\ndetector: trained\nfeatures: hog\nclassifier: forest\n";
  const std::string c = errorOf([&] { loadTipModel(path); });
  EXPECT_NE(c.find(path.string() + ":5: classifier: expected \"svm\""), std::string::npos) << c;
  std::ofstream(path) << head << "window_px: 60\n";
  const std::string w = errorOf([&] { loadTipModel(path); });
  EXPECT_NE(w.find(":6: window_px: expected a multiple of 8"), std::string::npos) << w;
}

// One Haar stump in opencv_traincascade's format: bright left half, dark right half.
constexpr const char* kEdgeCascade = R"(<?xml version="1.0"?>
<opencv_storage>
<cascade>
  <stageType>BOOST</stageType>
  <featureType>HAAR</featureType>
  <height>24</height>
  <width>24</width>
  <stageParams>
    <boostType>GAB</boostType><minHitRate>0.995</minHitRate><maxFalseAlarm>0.5</maxFalseAlarm>
    <weightTrimRate>0.95</weightTrimRate><maxDepth>1</maxDepth><maxWeakCount>1</maxWeakCount>
  </stageParams>
  <featureParams><maxCatCount>0</maxCatCount><featSize>1</featSize><mode>BASIC</mode></featureParams>
  <stageNum>1</stageNum>
  <stages>
    <_>
      <maxWeakCount>1</maxWeakCount>
      <stageThreshold>0.5</stageThreshold>
      <weakClassifiers>
        <_><internalNodes>0 -1 0 0.3</internalNodes><leafValues>-1. 1.</leafValues></_>
      </weakClassifiers>
    </_>
  </stages>
  <features>
    <_><rects><_>0 0 24 24 -1.</_><_>0 0 12 24 2.</_></rects></_>
  </features>
</cascade>
</opencv_storage>
)";

TEST(CascadeTipDetector, LoadsAnOpenCvCascadeXml) {
  const auto dir = test::scratchDir("cascade");
  std::ofstream(dir / "edge.xml") << kEdgeCascade;
  auto detector = createToolDetector((dir / "edge.xml").string());
  EXPECT_EQ(detector->name(), "cascade");
  cv::Mat frame(kFrame, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Rect pattern(150, 100, 48, 48);
  frame(cv::Rect(150, 100, 24, 48)).setTo(cv::Scalar(230, 230, 230));
  frame(cv::Rect(174, 100, 24, 48)).setTo(cv::Scalar(20, 20, 20));
  const auto found = detector->detect(frame);
  ASSERT_FALSE(found.empty());
  for (const auto& c : found)
    EXPECT_TRUE(cv::Rect2d(pattern).contains(c.tip_px)) << c.tip_px;
  EXPECT_TRUE(detector->detect(cv::Mat(kFrame, CV_8UC3, cv::Scalar(120, 120, 120))).empty());
}

TEST(CascadeTipDetector, ABrokenCascadeSaysWhichFile) {
  const auto dir = test::scratchDir("cascade_bad");
  std::ofstream(dir / "bad.xml") << "<?xml version=\"1.0\"?>\n<opencv_storage>\n<cascade>\n"
                                    "<stageType>BOOST</stageType>\n</cascade>\n</opencv_storage>\n";
  const std::string m = errorOf([&] { createToolDetector((dir / "bad.xml").string()); });
  EXPECT_NE(m.find("bad.xml"), std::string::npos) << m;
  EXPECT_NE(m.find("cascade"), std::string::npos) << m;
}

}  // namespace
}  // namespace lapar
