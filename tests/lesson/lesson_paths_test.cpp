// Media paths stay inside the lesson folder: absolute paths, `..` that climbs out and symbolic
// links that point out are refused; `..` that stays inside and links within the folder are fine.
#include "lesson/format/lesson_paths.h"

#include <gtest/gtest.h>

#include "lesson/format/lesson_loader.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

class LessonPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = test::scratchDir(std::string("LessonPaths.") + info->name());
    dir_ = root_ / "lesson";
    test::writeText(dir_ / "clips" / "demo.mp4", "");
    test::writeText(root_ / "outside.png", "");
    dir_ = fs::canonical(dir_);
  }
  std::string errorOf(const std::string& src) const { return resolveLessonPath(dir_, src).error; }

  fs::path root_, dir_;
};

TEST_F(LessonPaths, InsideIsResolved) {
  const ResolvedPath r = resolveLessonPath(dir_, "clips/demo.mp4");
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.path, dir_ / "clips" / "demo.mp4");
  EXPECT_EQ(resolveLessonPath(dir_, "clips/../clips/./demo.mp4").path, dir_ / "clips" / "demo.mp4");
}

TEST_F(LessonPaths, AbsolutePathsAreRefused) {
  EXPECT_EQ(errorOf((dir_ / "clips" / "demo.mp4").string()),
            "\"" + (dir_ / "clips" / "demo.mp4").string() +
                "\" is an absolute path; media paths are relative to the lesson folder");
  EXPECT_EQ(errorOf("/etc/passwd"),
            "\"/etc/passwd\" is an absolute path; media paths are relative to the lesson folder");
}

TEST_F(LessonPaths, DotDotOutIsRefused) {
  EXPECT_EQ(errorOf("../outside.png"), "\"../outside.png\" leaves the lesson folder");
  EXPECT_EQ(errorOf("clips/../../outside.png"),
            "\"clips/../../outside.png\" leaves the lesson folder");
  // A sibling folder whose name starts like the lesson's is still outside.
  test::writeText(root_ / "lesson2" / "x.png", "");
  EXPECT_EQ(errorOf("../lesson2/x.png"), "\"../lesson2/x.png\" leaves the lesson folder");
}

TEST_F(LessonPaths, SymlinksOutAreRefusedAndInsideAccepted) {
  fs::create_symlink(root_ / "outside.png", dir_ / "link.png");
  fs::create_directory_symlink(root_, dir_ / "up");
  fs::create_symlink(dir_ / "clips" / "demo.mp4", dir_ / "inner.mp4");
  EXPECT_EQ(errorOf("link.png"),
            "\"link.png\" leaves the lesson folder through a symbolic link "
            "(to " +
                fs::canonical(root_ / "outside.png").string() + ")");
  EXPECT_NE(errorOf("up/outside.png").find("leaves the lesson folder through a symbolic link"),
            std::string::npos);
  // A dangling link out is refused for where it points, not for being missing.
  fs::create_symlink("/nonexistent/lapar.png", dir_ / "dangling.png");
  EXPECT_NE(errorOf("dangling.png").find("through a symbolic link"), std::string::npos);
  const ResolvedPath inner = resolveLessonPath(dir_, "inner.mp4");
  EXPECT_EQ(inner.error, "");
  EXPECT_EQ(inner.path, dir_ / "clips" / "demo.mp4");
}

TEST_F(LessonPaths, MissingFoldersAndOddNames) {
  EXPECT_EQ(errorOf("clips/x.mp4"), "file \"clips/x.mp4\" does not exist");
  EXPECT_EQ(errorOf("clips"), "\"clips\" is a folder, not a file");
  EXPECT_EQ(errorOf("."), "\".\" is a folder, not a file");
  EXPECT_EQ(errorOf(""), "must name a file in the lesson folder, not \"\"");
  EXPECT_EQ(errorOf(std::string("a\0b", 3)), "must not contain a NUL character");
}

TEST_F(LessonPaths, InsideComparesWholeComponents) {
  EXPECT_TRUE(isInside("/a/lesson/x.png", "/a/lesson"));
  EXPECT_TRUE(isInside("/a/lesson", "/a/lesson"));
  EXPECT_FALSE(isInside("/a/lesson2/x.png", "/a/lesson"));
  EXPECT_FALSE(isInside("/a", "/a/lesson"));
}

// Through the loader: every escaping path is one problem at its JSON Pointer.
TEST_F(LessonPaths, LessonReportsEachEscape) {
  auto lesson = test::exampleJson();
  lesson["reference_image"] = "/etc/hostname";
  lesson["steps"][0]["overlays"][0]["src"] = "../outside.mp4";
  lesson["steps"][2]["overlays"][1]["src"] = "link.png";
  lesson["reference_bands"] = "../bands.json";
  const fs::path dir = test::writeExampleLesson("LessonPaths.Loader", lesson);
  fs::create_symlink("/etc/hostname", dir / "link.png");
  const auto problems = loadLesson(dir).problems;
  ASSERT_EQ(problems.size(), 4u);
  EXPECT_EQ(problems[0].toString(),
            "lesson.json:/reference_image: \"/etc/hostname\" is an absolute path; media paths "
            "are relative to the lesson folder");
  EXPECT_EQ(problems[1].toString(),
            "lesson.json:/steps/0/overlays/0/src: \"../outside.mp4\" leaves the lesson folder");
  EXPECT_EQ(problems[2].json_path, "/steps/2/overlays/1/src");
  EXPECT_NE(problems[2].message.find("through a symbolic link"), std::string::npos);
  EXPECT_EQ(problems[3].toString(),
            "lesson.json:/reference_bands: \"../bands.json\" leaves the lesson folder");
}

TEST_F(LessonPaths, TheLessonFolderItselfMayBeALink) {
  const fs::path real = test::writeExampleLesson("LessonPaths.RealFolder");
  const fs::path link = root_ / "linked-lesson";
  fs::create_directory_symlink(real, link);
  const LessonLoadResult r = loadLesson(link);
  ASSERT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].toString());
  EXPECT_EQ(r.lesson->dir, fs::canonical(real));
}

TEST(LessonFolder, MissingFolderOrFile) {
  const auto missing = loadLesson("/nonexistent/lapar-lesson");
  ASSERT_EQ(missing.problems.size(), 1u);
  EXPECT_EQ(missing.problems[0].toString(),
            "lesson.json:/: the lesson folder /nonexistent/lapar-lesson does not exist");
  const auto empty = test::scratchDir("LessonFolder.Empty");
  const auto no_file = loadLesson(empty);
  ASSERT_EQ(no_file.problems.size(), 1u);
  EXPECT_EQ(no_file.problems[0].message,
            "cannot read " + (empty / "lesson.json").string() + " (a lesson folder needs one)");
}

}  // namespace
}  // namespace lapar
