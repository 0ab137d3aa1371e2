#pragma once
// Writing a lesson: Lesson -> lesson.json text, and saving it so that a crash never leaves a
// broken file.
//
// The text is canonical: keys in the order of docs/LESSONS.md, values equal to the format's
// defaults left out, numbers as short as they round-trip, small arrays and objects on one line.
// It round-trips: parseLesson(writeLessonJson(L)) gives L back (overlay ids that were JSON
// Pointers are left out, and come back as the same pointers while the overlay stays where it is).
//
// Expected usage:
//   saveLessonFile(lesson.dir, writeLessonJson(lesson));   // lesson.json, previous one kept as
//                                                          // lesson.json.bak
// Does NOT validate: parseLesson checks what was written (the editor shows its problems).

#include <filesystem>
#include <functional>
#include <string>

#include "lesson/format/lesson.h"

namespace lapar {

constexpr const char* kLessonBackupName = "lesson.json.bak";
constexpr const char* kLessonTempName = "lesson.json.tmp";

std::string writeLessonJson(const Lesson& lesson);

// The points saveLessonFile passes, in order; a test hook may stop the process at any of them.
enum class SaveStage {
  kTempHalfWritten,  // half the text is in lesson.json.tmp
  kTempSynced,       // lesson.json.tmp complete and on disk
  kBackupKept,       // the previous lesson.json is also lesson.json.bak
  kReplaced,         // lesson.json.tmp renamed over lesson.json
};
using SaveHook = std::function<void(SaveStage)>;

// Atomically replaces `dir`/lesson.json with `text`: writes lesson.json.tmp in the same folder
// and fsyncs it, keeps the previous lesson.json as lesson.json.bak (hard link, or a synced copy
// where links are refused), renames the temporary file over lesson.json and fsyncs the folder.
// At every point lesson.json is either the old text or the new one. Throws lapar::Error naming
// the file and the system's reason.
void saveLessonFile(const std::filesystem::path& dir, const std::string& text,
                    const SaveHook& hook = {});

}  // namespace lapar
