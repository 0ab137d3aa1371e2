#pragma once
// AuthorView: the instructor's lesson editor of `lapar author` (Dear ImGui over a GLFW window).
// The video with the lesson drawn by the compositor fills the middle; around it a toolbar
// (file, undo, playback, drawing tools), the steps and anchors (left), the inspector of the
// selected overlay or step (right) and the validation problems (bottom). docs/EDITOR.md says how
// an instructor uses it.
//
// Expected usage, on the thread whose window context is current:
//   AuthorView view(window, std::move(document), video, options);
//   view.run();   // until the window closes (after the unsaved-changes question)
//
// Editing goes through LessonDocument (undo, validation, atomic save); the geometry helpers are
// lesson/format/lesson_document.h's. This file's classes only turn mouse and keys into those edits
// and draw. Does NOT parse or write lesson.json itself.

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "app/editor/author_video.h"
#include "lesson/draw/draw_list.h"
#include "lesson/format/lesson_document.h"
#include "lesson/player/lesson_placement.h"

namespace lapar {

class Compositor;
class GlfwWindow;
class LessonSession;

struct AuthorOptions {
  std::filesystem::path screenshot_dir;  // F12 writes editor-N.png here ("" = the lesson folder)
  std::filesystem::path ui_map;          // tests: where widgets are and the editor's state, as JSON
};

enum class AuthorTool {
  kSelect,
  kAnchorPoint,
  kAnchorRect,
  kAnchorPolygon,
  kPolyline,
  kPolygon,
  kCircle,
  kArrow,
  kText,
  kMarkerBand,  // an instrument's colour band: drag a rectangle inside it
  kMarkerTip,   // then click its tip
};

class AuthorView {
 public:
  AuthorView(GlfwWindow& window, LessonDocument document, AuthorVideo& video,
             const AuthorOptions& options);
  ~AuthorView();
  void run();

 private:
  // One frame: input, tick, compose, UI, present.
  void frame();
  void shortcuts();
  void composeVideo();
  DrawList editDrawList();
  void appendAnchors(DrawList& list);
  void appendOverlay(const Overlay& overlay, DrawList& list);
  const ImageSource& picture(const Overlay& overlay);

  // author_view.cpp: the panels.
  void menuBar();
  void toolbar();
  void stepsPanel();
  void stepsSection();
  void overlaysSection();
  void stepInspector(int step);
  void triggerEditor(int step, size_t index);
  void anchorsPanel();
  void inspectorPanel();
  void overlayInspector(const Overlay& overlay);
  void overlayCommonFields(const Overlay& overlay);
  void overlayContentFields(const Overlay& overlay);
  void outlineFields(const OutlineOverlay& outline);
  void textFields(const TextOverlay& text);
  void hudFields(const HudOverlay& hud);
  void problemsPanel();

  // author_instruments.cpp: the instruments and their marker calibration.
  void instrumentsPanel();
  void instrumentInspector(int index);
  void markerInspector(int index);
  // Samples the selected instrument's band colour from `band` (frame pixels) of the frame shown
  // and, with a tip, its offset; checked as `lapar calibrate marker` checks it.
  void calibrateMarkerAt(const cv::Rect& band, const std::optional<cv::Point2d>& tip);
  void drawMarkerPick();
  void modals();
  void addMediaPopup();
  void openPopup();
  void openLesson(const std::filesystem::path& dir);

  // author_canvas.cpp: the video view and its tools.
  void canvas();
  void canvasTool(const cv::Point2d& frame_px);
  void finishDraft();
  void selectAt(const cv::Point2d& screen);
  void dragSelection(const cv::Point2d& screen);
  void drawHandles();
  void drawDraft();
  std::optional<FrameMapping> mappingOf(const std::string& anchor) const;
  cv::Point2d toScreen(const cv::Point2d& frame_px) const;
  cv::Point2d toFrame(const cv::Point2d& screen) const;
  std::optional<cv::Point2d> toReference(const cv::Point2d& frame_px,
                                         const std::string& anchor) const;
  // Frame pixels of a point of `overlay`'s reference coordinates.
  std::optional<cv::Point2d> overlayToFrame(const Overlay& overlay, const cv::Point2d& p) const;
  void addOverlay(Overlay overlay, const std::string& what);

  // Commands.
  void requestSave();
  void save();
  void requestQuit();
  void startPreview();
  void stopPreview();
  void useFrameAsReference();
  void screenshot();
  void writeUiMap();
  void track(const std::string& name);  // the last widget's rectangle, under `name`
  const std::vector<Overlay>& selectedOverlays();
  const Overlay* selectedOverlay();
  void status(const std::string& text, bool error = false);

  GlfwWindow& window_;
  LessonDocument doc_;
  AuthorVideo& video_;
  AuthorOptions options_;
  AuthorTracking tracking_;
  std::unique_ptr<Compositor> compositor_;
  std::map<std::string, ImageSource> pictures_;  // by media path

  // Selection and tools.
  int step_ = 0;      // -1: the overlays shown throughout the lesson
  int overlay_ = -1;  // in the selected step's list
  int anchor_ = -1;   // selected in the anchors list
  int instrument_ = -1;  // selected in the instruments list
  struct MarkerPickState {
    int instrument = -1;  // whose band was last sampled
    cv::Rect band;        // frame pixels
    bool ok = false;
    std::string message;  // what the check found, or what is wrong
    cv::Rect2d band_found;
    std::optional<cv::Point2d> tip;
  } marker_;
  AuthorTool tool_ = AuthorTool::kSelect;
  std::string attach_;  // new overlays go on this anchor ("" = screen-fixed)
  std::vector<cv::Point2d> draft_;  // frame pixels of the shape being drawn
  bool dragging_ = false;
  enum class Drag { kNone, kBody, kVertex, kScale, kRotate } drag_ = Drag::kNone;
  size_t drag_vertex_ = 0;
  cv::Point2d drag_last_;  // reference pixels (scale, rotate: screen-relative values)

  // The view: where the frame is drawn on the screen.
  cv::Point2d view_origin_;
  double view_scale_ = 1;
  bool canvas_hovered_ = false;

  // Preview.
  std::unique_ptr<LessonSession> preview_;
  int64_t preview_start_us_ = 0, preview_pts_ = -1;
  DrawList preview_list_;  // of the last frame the player saw
  int preview_step_ = 0;
  std::vector<std::string> preview_keys_;
  std::string preview_title_;

  // Dialogs and messages.
  bool want_quit_ = false, quit_ = false, confirm_save_ = false, add_media_ = false;
  bool want_open_ = false;
  std::string open_path_;
  std::vector<std::string> open_problems_;
  std::string status_;
  bool status_error_ = false;
  std::string media_path_;
  int media_kind_ = 0;  // image, video, model
  bool screenshot_pending_ = false;
  int screenshots_ = 0;

  // Test probe.
  std::map<std::string, std::array<float, 4>> widgets_;
  std::string last_map_;
  int64_t frames_ = 0;  // frames drawn: tests hold a key until the editor has seen it
};

}  // namespace lapar
