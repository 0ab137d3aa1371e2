// AuthorVideo (the editor's video: seek, step, play at the file's pace) and AuthorTracking (the
// lesson's anchors followed through it, started again after a jump), on lapar synth's scene.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/editor/author_video.h"
#include "lesson/format/lesson_document.h"
#include "media/ffmpeg/image_io.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

fs::path synthVideo(const std::string& name) {
  const fs::path dir = test::scratchDir(name);
  const auto r = test::runLapar({"synth", "--output", (dir / "in.mp4").string(), "--truth",
                                 (dir / "truth.csv").string(), "--size", "320x180", "--fps", "10",
                                 "--seed", "1", "--motion", "pan", "--tools", "0", "--seconds", "3",
                                 "--preset", "ultrafast"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

TEST(AuthorVideo, SeeksStepsAndPlaysAtTheFilesPace) {
  const fs::path dir = synthVideo("AuthorVideo.Seek");
  AuthorVideo video((dir / "in.mp4").string(), false);
  EXPECT_EQ(video.size(), cv::Size(320, 180));
  EXPECT_EQ(video.frame().pts_us, 0);
  EXPECT_NEAR(video.durationUs(), 3'000'000, 100'001);
  video.seek(1'250'000);
  EXPECT_EQ(video.frame().pts_us, 1'300'000);  // the first frame at or after the target
  EXPECT_EQ(video.seeks(), 1);
  video.step(1);
  EXPECT_EQ(video.frame().pts_us, 1'400'000);
  EXPECT_EQ(video.seeks(), 1);  // in order: the trackers go on
  video.step(-1);
  EXPECT_EQ(video.frame().pts_us, 1'300'000);
  EXPECT_EQ(video.seeks(), 2);
  video.seek(60'000'000);  // past the end: the last frame
  EXPECT_EQ(video.frame().pts_us, 2'900'000);
  video.seek(0);
  video.play(true);
  const auto start = std::chrono::steady_clock::now();
  int changed = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(550)) {
    changed += video.tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(changed, 4);  // 10 fps for 0.55 s: about 5 frames, never all at once
  EXPECT_LE(changed, 7);
}

TEST(AuthorVideo, MissingFileSaysWhich) {
  const std::string error = test::errorOf([] { AuthorVideo("/nonexistent/x.mp4", false); });
  EXPECT_NE(error.find("/nonexistent/x.mp4"), std::string::npos) << error;
}

TEST(AuthorTracking, FollowsTheAnchorsAndStartsAgainAfterAJump) {
  const fs::path dir = synthVideo("AuthorTracking.Follow");
  AuthorVideo video((dir / "in.mp4").string(), false);
  fs::create_directories(dir / "lesson");
  writePng(dir / "lesson" / "reference.png", video.frame().image);
  const test::FakeProbe probe;
  LessonDocument doc = LessonDocument::create(dir / "lesson", "reference.png", video.size(), probe);
  doc.edit("Anchor", [](Lesson& l) {
    l.anchors.push_back({"plate", rectRegion({60, 30, 200, 120}), MotionModel::kHomography});
  });
  AuthorTracking tracking;
  const SceneState& first = tracking.update(doc.lesson(), "k1", video);
  ASSERT_EQ(first.anchors.size(), 1u);
  EXPECT_TRUE(hasPose(first.anchors[0].status)) << toString(first.anchors[0].status);
  for (int i = 0; i < 8; ++i) {
    video.step(1);
    tracking.update(doc.lesson(), "k1", video);
  }
  ASSERT_EQ(tracking.scene().anchors.size(), 1u);
  EXPECT_TRUE(hasPose(tracking.scene().anchors[0].status));
  // The camera pans: the plate's point has moved in the frame.
  const cv::Matx33d h = tracking.scene().anchors[0].reference_to_frame;
  EXPECT_GT(std::abs(h(0, 2)) + std::abs(h(1, 2)), 2.0);
  // A jump and a new anchor set: rebuilt, and found again on the new frame.
  video.seek(2'000'000);
  doc.edit("Second", [](Lesson& l) { l.anchors.push_back({"b", pointRegion({160, 90}, 30), {}}); });
  const SceneState& after = tracking.update(doc.lesson(), "k2", video);
  EXPECT_EQ(after.anchors.size(), 2u);
  EXPECT_EQ(after.pts_us, 2'000'000);
  EXPECT_TRUE(tracking.problem().empty()) << tracking.problem();
}

}  // namespace
}  // namespace lapar
