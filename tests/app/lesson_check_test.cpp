// `lapar lesson check DIR`: a summary and exit 0 for a good lesson; every problem, one per line
// with file and JSON Pointer, and exit 1 for a bad one; exit 2 for a wrong command line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/lesson/lesson_fixture.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

test::CommandResult check(const std::filesystem::path& dir) {
  return test::runCommand({test::laparBinary().string(), "lesson", "check", dir.string()}, 60);
}

TEST(LessonCheck, GoodLessonPrintsASummary) {
  const auto r = check(test::writeExampleLesson("LessonCheck.Good"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "ok: Pattern cutting, 4 steps, 2 anchors, 4 media files\n");
}

TEST(LessonCheck, BadLessonListsEveryProblem) {
  auto lesson = test::exampleJson();
  lesson["steps"][0]["overlays"][0]["src"] = "clips/x.mp4";
  lesson["steps"][2]["overlays"][0]["anchor"] = "plat";
  lesson["steps"][3]["advance"]["hold_s"] = -1;
  const auto dir = test::writeExampleLesson("LessonCheck.Bad", lesson);
  test::writeText(dir / "images" / "scissors.png", "not a png");
  const auto r = check(dir);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/0/overlays/0/src: file \"clips/x.mp4\" "
                                  "does not exist\n"));
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/2/overlays/0/anchor: anchor \"plat\" is not "
                                  "defined; did you mean \"plate\"?\n"));
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/2/overlays/1/src: \"images/scissors.png\" "
                                  "cannot be decoded as an image ("));
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/3/advance/hold_s: must be a number >= 0, "
                                  "not -1\n"));
  EXPECT_THAT(r.output, HasSubstr("lapar: " + dir.string() + ": 4 problems\n"));
  // FFmpeg's own log lines stay quiet: the problem already says why.
  EXPECT_THAT(r.output, Not(HasSubstr("[png @")));
}

TEST(LessonCheck, MalformedJsonSaysWhere) {
  const auto dir = test::scratchDir("LessonCheck.Malformed");
  test::writeText(dir / "lesson.json", "{\"lapar_lesson\": 1,\n \"title\": \"x\",,\n}");
  const auto r = check(dir);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/: not valid JSON: line 2, column 15: "));
}

TEST(LessonCheck, MissingFolderAndUsage) {
  const auto missing = check("/nonexistent/lapar-lesson");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("the lesson folder /nonexistent/lapar-lesson does not "
                                        "exist"));
  const auto no_dir = test::runCommand({test::laparBinary().string(), "lesson", "check"}, 60);
  EXPECT_EQ(no_dir.exit_code, 2) << no_dir.output;
  const auto no_sub = test::runCommand({test::laparBinary().string(), "lesson"}, 60);
  EXPECT_EQ(no_sub.exit_code, 2) << no_sub.output;
}

}  // namespace
}  // namespace lapar
