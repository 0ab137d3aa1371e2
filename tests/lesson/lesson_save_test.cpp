// saveLessonFile: a process that dies at any point of a save (stopped by the hook at each stage,
// or killed at a random moment) leaves lesson.json whole: the old text or the new one.
#include <gtest/gtest.h>

#include <csignal>
#include <random>
#include <sys/wait.h>
#include <unistd.h>

#include "lesson/format/lesson_writer.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

using test::readText;
using test::writeText;

namespace fs = std::filesystem;

// Two valid lessons of the example's folder; the new one is long, so a write takes a while.
std::string oldText() { return test::exampleJson().dump(2); }
std::string newText() {
  nlohmann::json j = test::exampleJson();
  j["title"] = "Saved again";
  j["description"] = std::string(200000, 'x');
  return j.dump(2);
}

bool validLesson(const fs::path& dir) {
  const test::FakeProbe probe;
  return parseLesson(readText(dir / kLessonFileName), dir, probe).ok();
}

// Runs a save in a child process that exits at `stage` (by _exit: no destructors, no flush).
void saveAndDieAt(const fs::path& dir, SaveStage stage) {
  const std::string text = newText();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    saveLessonFile(dir, text, [&](SaveStage s) {
      if (s == stage) _exit(42);
    });
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 42);
}

TEST(LessonSave, SavesAndKeepsTheBackup) {
  const auto dir = test::writeEmptyExampleMedia("LessonSave.Backup");
  writeText(dir / kLessonFileName, oldText());
  saveLessonFile(dir, newText());
  EXPECT_EQ(readText(dir / kLessonFileName), newText());
  EXPECT_EQ(readText(dir / kLessonBackupName), oldText());
  EXPECT_FALSE(fs::exists(dir / kLessonTempName));
  saveLessonFile(dir, oldText());
  EXPECT_EQ(readText(dir / kLessonBackupName), newText());  // the backup is the previous save
}

TEST(LessonSave, FirstSaveHasNoBackup) {
  const auto dir = test::scratchDir("LessonSave.First");
  saveLessonFile(dir, oldText());
  EXPECT_EQ(readText(dir / kLessonFileName), oldText());
  EXPECT_FALSE(fs::exists(dir / kLessonBackupName));
}

TEST(LessonSave, ACrashAtEveryStageLeavesAWholeLesson) {
  const struct {
    SaveStage stage;
    bool replaced;
  } cases[] = {{SaveStage::kTempHalfWritten, false},
               {SaveStage::kTempSynced, false},
               {SaveStage::kBackupKept, false},
               {SaveStage::kReplaced, true}};
  for (const auto& c : cases) {
    SCOPED_TRACE(static_cast<int>(c.stage));
    const auto dir =
        test::writeEmptyExampleMedia("LessonSave.Crash" + std::to_string(static_cast<int>(c.stage)));
    writeText(dir / kLessonFileName, oldText());
    saveAndDieAt(dir, c.stage);
    EXPECT_EQ(readText(dir / kLessonFileName), c.replaced ? newText() : oldText());
    EXPECT_TRUE(validLesson(dir));
    if (c.stage >= SaveStage::kBackupKept) {
      EXPECT_EQ(readText(dir / kLessonBackupName), oldText());
    }
    // The next save goes through whatever the crash left behind.
    saveLessonFile(dir, newText());
    EXPECT_EQ(readText(dir / kLessonFileName), newText());
    EXPECT_TRUE(validLesson(dir));
  }
}

TEST(LessonSave, KilledAtRandomMomentsLeavesAWholeLesson) {
  const auto dir = test::writeEmptyExampleMedia("LessonSave.Killed");
  writeText(dir / kLessonFileName, oldText());
  const std::string a = oldText(), b = newText();
  std::mt19937 rng(7);
  int saw_new = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (int i = 0;; ++i) saveLessonFile(dir, i % 2 ? a : b);
    }
    usleep(std::uniform_int_distribution<int>(1000, 30000)(rng));
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    const std::string now = readText(dir / kLessonFileName);
    ASSERT_TRUE(now == a || now == b) << "round " << round << ": " << now.size() << " bytes";
    saw_new += now == b;
    if (!fs::exists(dir / kLessonBackupName)) continue;  // killed before the first backup
    const std::string backup = readText(dir / kLessonBackupName);
    ASSERT_TRUE(backup == a || backup == b) << "round " << round;
  }
  EXPECT_GT(saw_new, 0);
}

TEST(LessonSave, AMissingFolderSaysWhich) {
  const std::string error = test::errorOf(
      [] { saveLessonFile("/nonexistent/lapar-lesson", "{}"); });
  EXPECT_NE(error.find("/nonexistent/lapar-lesson"), std::string::npos) << error;
  EXPECT_NE(error.find("cannot save the lesson"), std::string::npos) << error;
}

}  // namespace
}  // namespace lapar
