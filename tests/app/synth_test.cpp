// `lapar synth`: the scene model's geometry, and the rendered video against its own truth.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/synth/synth_scene.h"
#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "media/geometry.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

using test::readCsv;

cv::Matx33d homographyOfRow(const std::vector<std::string>& row) {
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) h.val[i] = std::stod(row[2 + i]);
  return h;
}

TEST(SynthScene, HomographyAgreesWithProjectingThePlate) {
  SynthOptions o;
  o.width = 640;
  o.height = 360;
  const SynthScene scene(o);
  for (const double t : {0.0, 1.7, 4.2}) {
    const SceneSample s = scene.sample(t);
    const cv::Matx33d h = scene.plateToFrame(s.camera);
    const PlateSpec& plate = scene.plate();
    // The plate pixel (u, v)'s centre is the world point ((u + 0.5) s - W/2, (v + 0.5) s - H/2).
    for (const cv::Point2d uv : {cv::Point2d(1200, 900), cv::Point2d(300, 1500)}) {
      const cv::Vec3d world((uv.x + 0.5) * plate.mmPerPx() - plate.width_mm / 2,
                            (uv.y + 0.5) * plate.mmPerPx() - plate.height_mm / 2, 0);
      const auto projected = scene.project(s.camera, world);
      ASSERT_TRUE(projected);
      EXPECT_NEAR(cv::norm(applyHomography(h, uv) - *projected), 0.0, 1e-6);
    }
  }
}

TEST(SynthScene, CameraLooksAtThePlateAndMovesSmoothly) {
  SynthOptions o;
  o.motion = CameraMotion::kMixed;
  const SynthScene scene(o);
  const cv::Point2d centre(o.width / 2.0, o.height / 2.0);
  cv::Point2d previous;
  for (int64_t f = 0; f < scene.frameCount(); ++f) {
    const cv::Matx33d h = scene.truth(f).plate_to_frame;
    const cv::Point2d on_plate = applyHomography(h.inv(), centre);
    // The view centre stays on the plate (2400 x 1800 reference pixels).
    EXPECT_GT(on_plate.x, 0);
    EXPECT_LT(on_plate.x, 2400);
    EXPECT_GT(on_plate.y, 0);
    EXPECT_LT(on_plate.y, 1800);
    // No jumps: under 40 px of image motion between frames.
    if (f > 0) {
      EXPECT_LT(cv::norm(applyHomography(h, previous) - centre), 40.0) << "frame " << f;
    }
    previous = on_plate;
  }
}

TEST(SynthScene, EveryMotionIsDeterministicPerSeed) {
  for (const char* name : {"pan", "tilt", "diagonal", "zoom", "roll", "shake", "mixed"}) {
    SynthOptions o;
    o.motion = parseCameraMotion(name);
    o.seed = 5;
    const FrameTruth a = SynthScene(o).truth(77), b = SynthScene(o).truth(77);
    EXPECT_EQ(cv::norm(a.plate_to_frame - b.plate_to_frame), 0.0) << name;
    ASSERT_EQ(a.tools.size(), 2u);
    EXPECT_EQ(a.tools[1].tip_px, b.tools[1].tip_px);
  }
  EXPECT_THROW(parseCameraMotion("spin"), UsageError);
}

TEST(SynthScene, ToolsAreWithdrawnOutOfViewNowAndThen) {
  SynthOptions o;
  o.seconds = 12;
  const SynthScene scene(o);
  int visible = 0, hidden = 0;
  for (int64_t f = 0; f < scene.frameCount(); ++f) {
    const ToolTruth left = scene.truth(f).tools[0];
    (left.visible ? visible : hidden)++;
  }
  EXPECT_GT(visible, scene.frameCount() / 2);
  EXPECT_GT(hidden, 10);
}

TEST(SynthCommand, VideoMatchesItsGroundTruth) {
  const auto dir = test::scratchDir("synth_truth");
  const auto video = dir / "synth.mp4", truth = dir / "truth.csv", plate = dir / "plate.png";
  // A clean rendering (no noise, blur, glints or vignetting) so pixels can be compared.
  const auto result = test::runCommand(
      {test::laparBinary().string(), "synth", "--output", video.string(), "--truth",
       truth.string(), "--reference", plate.string(), "--seconds", "1", "--size", "320x240",
       "--tools", "0", "--noise", "0", "--vignetting", "0", "--specular", "0", "--no-blur",
       "--crf", "12", "--motion", "diagonal"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto rows = readCsv(truth);
  ASSERT_EQ(rows.size(), 31u);  // header + 30 frames
  EXPECT_EQ(rows[0].size(), 11u);
  const cv::Mat reference = cv::imread(plate.string());
  ASSERT_EQ(reference.size(), cv::Size(2400, 1800));

  auto reader = VideoReader::open(video);
  int64_t frames = 0;
  while (auto frame = reader->read()) {
    const cv::Matx33d h = homographyOfRow(rows[1 + frame->index]);
    auto error = [&](const cv::Matx33d& m) {
      cv::Mat warped;
      cv::warpPerspective(reference, warped, cv::Mat(m), frame->image.size(), cv::INTER_AREA);
      cv::Mat a, b;
      cv::GaussianBlur(warped, a, cv::Size(0, 0), 1.0);
      cv::GaussianBlur(frame->image, b, cv::Size(0, 0), 1.0);
      return cv::norm(a, b, cv::NORM_L1) / a.total() / 3;
    };
    const double exact = error(h);
    const cv::Matx33d shifted = cv::Matx33d(1, 0, 1.5, 0, 1, 0, 0, 0, 1) * h;
    EXPECT_LT(exact, 6.0) << "frame " << frame->index;
    EXPECT_GT(error(shifted), exact * 1.5) << "a 1.5 px shift must be visible";
    ++frames;
  }
  EXPECT_EQ(frames, 30);
}

TEST(SynthCommand, RejectsBadOptions) {
  const auto dir = test::scratchDir("synth_usage");
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = {test::laparBinary().string(), "synth", "--output",
                                     (dir / "x.mp4").string(), "--truth",
                                     (dir / "x.csv").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return test::runCommand(argv);
  };
  auto r = run({"--motion", "spin"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown --motion 'spin'"), std::string::npos) << r.output;
  r = run({"--size", "641x360"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("even"), std::string::npos) << r.output;
  r = run({"--tools", "3"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace lapar
