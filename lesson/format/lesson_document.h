#pragma once
// LessonDocument: a lesson being edited (`lapar author`). It holds the Lesson, an undo/redo
// history of whole snapshots (lessons are small; a snapshot cannot forget a field the way a
// hand-written inverse can), what was last saved, and the validation problems of the current
// text in the words of `lapar lesson check` (the document is checked by writing it and parsing
// that text, so the editor and the checker cannot disagree).
//
// Expected usage:
//   LessonDocument doc = LessonDocument::open(dir);          // or LessonDocument::create(...)
//   doc.edit("Move overlay", [&](Lesson& l) { ... });        // one undo step
//   doc.beginGesture("Drag handle"); ... doc.edit(...) ... doc.endGesture();  // one step too
//   if (doc.problems().empty()) doc.save();
//
// The editing helpers below (overlay geometry, ids, steps) are pure functions on a Lesson.
// Does NOT draw, track or decode video.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lesson/format/lesson.h"
#include "lesson/format/lesson_loader.h"
#include "lesson/format/lesson_writer.h"

namespace lapar {

// Probes each file once per (modification time, size): validating after every edit would
// otherwise decode every clip again.
class CachingProbe final : public MediaProbe {
 public:
  explicit CachingProbe(const MediaProbe& inner) : inner_(inner) {}
  MediaInfo probe(const std::filesystem::path& path, MediaKind kind) const override;

 private:
  struct Entry {
    std::filesystem::file_time_type mtime;
    uintmax_t size = 0;
    MediaInfo info;
    std::string error;
  };
  const MediaProbe& inner_;
  mutable std::map<std::pair<std::string, MediaKind>, Entry> cache_;
};

class LessonDocument {
 public:
  // Reads dir/lesson.json; throws LessonError listing every problem (a broken lesson is fixed
  // in a text editor first: the editor never guesses what a file meant).
  static LessonDocument open(const std::filesystem::path& dir, const MediaProbe& probe);
  // A new, unsaved lesson in `dir` (made when missing) with one step, on `reference_src` (a
  // file of the folder, already written) of `reference_size` pixels.
  static LessonDocument create(const std::filesystem::path& dir, const std::string& reference_src,
                               cv::Size reference_size, const MediaProbe& probe);

  const Lesson& lesson() const { return lesson_; }
  const std::filesystem::path& dir() const { return lesson_.dir; }

  // Applies `change` as one undo step named `what` (inside a gesture: part of its step).
  void edit(const std::string& what, const std::function<void(Lesson&)>& change);
  // Edits between begin and end make one undo step (a drag, typing into a field).
  void beginGesture(const std::string& what);
  void endGesture();
  bool inGesture() const { return gesture_.has_value(); }

  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  std::string undoName() const;  // "" when there is nothing to undo
  std::string redoName() const;
  void undo();
  void redo();

  // Bumped by every change (edits, undo, redo).
  int64_t revision() const { return revision_; }
  // The lesson.json text of the current state (cached per revision: the UI asks every frame).
  const std::string& text() const;
  // True when the text differs from what was opened or last saved (or nothing was saved yet).
  bool dirty() const;
  // The problems of the current text, as `lapar lesson check` words them (cached per revision).
  const std::vector<LessonProblem>& problems() const;
  // Saves atomically (lesson.json.bak keeps the previous file); throws lapar::Error.
  void save(const SaveHook& hook = {});

 private:
  struct Snapshot {
    std::string what;
    Lesson lesson;
  };
  LessonDocument(Lesson lesson, std::optional<std::string> saved, const MediaProbe& probe);
  void push(std::vector<Snapshot>& stack, std::string what);
  void restore(std::vector<Snapshot>& from, std::vector<Snapshot>& to);

  Lesson lesson_;
  std::optional<std::string> saved_;  // canonical text on disk; nullopt: never saved
  std::shared_ptr<CachingProbe> probe_;
  std::vector<Snapshot> undo_, redo_;
  std::optional<Snapshot> gesture_;  // the state before the open gesture
  bool gesture_changed_ = false;
  int64_t revision_ = 0;
  mutable int64_t checked_revision_ = -1, text_revision_ = -1;
  mutable std::string text_;
  mutable std::vector<LessonProblem> problems_;
};

// ---- editing helpers (pure) ----

// "prefix1", "prefix2", ...: the first not used as an id of that kind (anchors, targets,
// instruments, steps, or overlays across the lesson).
enum class IdKind { kAnchor, kTarget, kInstrument, kStep, kOverlay };
std::string freshId(const Lesson& lesson, IdKind kind, const std::string& prefix);

// The overlays of step `step` (-1: the lesson's global overlays).
std::vector<Overlay>& overlaysOf(Lesson& lesson, int step);
const std::vector<Overlay>& overlaysOf(const Lesson& lesson, int step);

// The points that say where an overlay is (reference-frame pixels): picture corners, outline
// points (a circle: its centre and a point on its rim), text / HUD / model position. Empty for
// overlays with no place of their own (tip trails, targets, HUDs in a corner).
std::vector<cv::Point2d> overlayPoints(const Overlay& overlay);
// Their centre (the mean of the bounding box), or nullopt when there are none.
std::optional<cv::Point2d> overlayCentre(const Overlay& overlay);
// Moves, scales (sizes too: text size, line width stay) and rotates an overlay about `centre`.
// Pictures given as "rect" become "corners" once rotated; circles and text scale their radius
// and size; models rotate about the plane's normal.
void translateOverlay(Overlay& overlay, const cv::Point2d& delta);
void scaleOverlay(Overlay& overlay, const cv::Point2d& centre, double factor);
void rotateOverlay(Overlay& overlay, const cv::Point2d& centre, double degrees);
// Moves vertex `index` of overlayPoints() to `p` (a circle's rim point sets its radius).
void moveOverlayPoint(Overlay& overlay, size_t index, const cv::Point2d& p);

// Steps: a new step after `after` (-1: first; a fresh id, the space key), removal (the last
// step stays), moving from one place to another. Returns / takes step indices.
int insertStep(Lesson& lesson, int after);
void removeStep(Lesson& lesson, int index);
void moveStep(Lesson& lesson, int from, int to);
// Removes an anchor and detaches what used it (overlays become screen-fixed, targets too).
void removeAnchor(Lesson& lesson, const std::string& id);
// Instruments, one per hand: a new one takes the hand's name as its id when it is free.
// instrumentUsers names what refers to an instrument by id (overlays: tip trails, HUDs, models;
// steps' tip and metric triggers), so that a removal can be refused rather than guess.
std::string addInstrument(Lesson& lesson, Hand hand);
std::vector<std::string> instrumentUsers(const Lesson& lesson, const std::string& id);
void removeInstrument(Lesson& lesson, const std::string& id);

// The src of a file for the lesson: its path relative to the folder when it is inside; else
// it is copied into `subfolder` (renamed when the name is taken) and that path is returned.
// Throws lapar::Error when the file cannot be read or copied.
std::string importMedia(const std::filesystem::path& lesson_dir, const std::filesystem::path& file,
                        const std::string& subfolder);

}  // namespace lapar
