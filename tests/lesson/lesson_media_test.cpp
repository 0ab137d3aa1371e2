// Media that exist but do not decode are reported before anything plays: a text file named .png,
// a truncated or garbage .mp4, a .glb without its header, an empty detector model.
#include <gtest/gtest.h>

#include "lesson/format/lesson_loader.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

// The problems of the example after `damage` has been done to its folder.
std::vector<LessonProblem> problemsAfter(const std::string& name,
                                         const std::function<void(const fs::path&)>& damage) {
  const fs::path dir = test::writeExampleLesson(name);
  damage(dir);
  return loadLesson(dir).problems;
}

std::string all(const std::vector<LessonProblem>& problems) {
  std::string text;
  for (const auto& p : problems) text += p.toString() + "\n";
  return text;
}

TEST(LessonMedia, TextFileNamedPngIsNotAnImage) {
  const auto problems = problemsAfter("LessonMedia.TextPng", [](const fs::path& dir) {
    test::writeText(dir / "images" / "scissors.png", "this is not a picture\n");
  });
  ASSERT_EQ(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].json_path, "/steps/2/overlays/1/src");
  EXPECT_EQ(problems[0].message.rfind("\"images/scissors.png\" cannot be decoded as an image (", 0),
            0u)
      << problems[0].message;
}

TEST(LessonMedia, UndecodableReferenceImage) {
  const auto problems = problemsAfter("LessonMedia.BadReference", [](const fs::path& dir) {
    test::writeText(dir / "reference.png", "\x89PNG\r\n\x1a\n but then nothing");
  });
  ASSERT_GE(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].json_path, "/reference_image");
  EXPECT_NE(problems[0].message.find("cannot be decoded as an image"), std::string::npos);
}

TEST(LessonMedia, TruncatedMp4IsReported) {
  const auto problems = problemsAfter("LessonMedia.TruncatedMp4", [](const fs::path& dir) {
    const fs::path clip = dir / "clips" / "demo.mp4";
    test::writeTestClip(clip, {64, 36}, 40);
    fs::resize_file(clip, fs::file_size(clip) * 6 / 10);
  });
  ASSERT_EQ(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].json_path, "/steps/0/overlays/0/src");
  EXPECT_EQ(problems[0].message.rfind("\"clips/demo.mp4\" is ", 0), 0u) << problems[0].message;
  EXPECT_NE(problems[0].message.find("truncated"), std::string::npos) << problems[0].message;
}

TEST(LessonMedia, GarbageMp4IsNotAVideo) {
  const auto problems = problemsAfter("LessonMedia.GarbageMp4", [](const fs::path& dir) {
    test::writeText(dir / "clips" / "demo.mp4", std::string(4000, 'x'));
  });
  ASSERT_EQ(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].message.rfind("\"clips/demo.mp4\" cannot be decoded as a video (", 0), 0u)
      << problems[0].message;
}

TEST(LessonMedia, ModelsNeedTheirHeader) {
  const auto problems = problemsAfter("LessonMedia.BadGlb", [](const fs::path& dir) {
    test::writeText(dir / "models" / "scissors.glb", "glTx0000");
  });
  ASSERT_EQ(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].toString(),
            "lesson.json:/steps/2/overlays/2/src: \"models/scissors.glb\" is not a binary glTF "
            "model (no \"glTF\" header)");
}

TEST(LessonMedia, GltfJsonAndDetectorModels) {
  auto lesson = test::exampleJson();
  lesson["steps"][2]["overlays"][2]["src"] = "models/cube.gltf";
  lesson["instruments"][1]["detector"] = {{"type", "model"}, {"src", "models/tips.xml"}};
  const fs::path dir = test::writeExampleLesson("LessonMedia.Gltf", lesson);
  test::writeText(dir / "models" / "cube.gltf", R"({"asset": {"version": "2.0"}})");
  test::writeText(dir / "models" / "tips.xml", "<opencv_storage/>");
  const LessonLoadResult ok = loadLesson(dir);
  ASSERT_TRUE(ok.ok()) << all(ok.problems);
  EXPECT_EQ(std::get<ModelDetectorSettings>(*ok.lesson->instruments[1].detector).model.src,
            "models/tips.xml");
  EXPECT_EQ(ok.lesson->mediaFiles().size(), 5u);

  test::writeText(dir / "models" / "cube.gltf", R"({"meshes": []})");
  test::writeText(dir / "models" / "tips.xml", "");
  const auto problems = loadLesson(dir).problems;
  ASSERT_EQ(problems.size(), 2u) << all(problems);
  EXPECT_EQ(problems[0].toString(),
            "lesson.json:/instruments/1/detector/src: \"models/tips.xml\" is empty");
  EXPECT_EQ(problems[1].toString(),
            "lesson.json:/steps/2/overlays/2/src: \"models/cube.gltf\" is not a glTF model (a "
            "JSON object with \"asset\")");
}

TEST(LessonMedia, ClipStartPastItsEnd) {
  auto lesson = test::exampleJson();
  lesson["steps"][0]["overlays"][0]["start_s"] = 5;  // the clip lasts 1 s
  const auto problems =
      loadLesson(test::writeExampleLesson("LessonMedia.StartPastEnd", lesson)).problems;
  ASSERT_EQ(problems.size(), 1u) << all(problems);
  EXPECT_EQ(problems[0].toString(),
            "lesson.json:/steps/0/overlays/0/start_s: is past the end of \"clips/demo.mp4\" "
            "(1.00 s long)");
}

TEST(LessonMedia, EachFileIsProbedOnce) {
  class CountingProbe final : public MediaProbe {
   public:
    MediaInfo probe(const fs::path& path, MediaKind kind) const override {
      ++calls[path.filename().string()];
      return test::FakeProbe().probe(path, kind);
    }
    mutable std::map<std::string, int> calls;
  } probe;
  auto lesson = test::exampleJson();
  lesson["steps"][1]["overlays"].push_back(lesson["steps"][0]["overlays"][0]);
  lesson["steps"][1]["overlays"].back().erase("id");
  const auto dir = test::writeEmptyExampleMedia("LessonMedia.ProbedOnce");
  const LessonLoadResult r = parseLesson(lesson.dump(), dir, probe);
  ASSERT_TRUE(r.ok()) << all(r.problems);
  EXPECT_EQ(probe.calls["demo.mp4"], 1);
  EXPECT_EQ(probe.calls["reference.png"], 1);
}

}  // namespace
}  // namespace lapar
