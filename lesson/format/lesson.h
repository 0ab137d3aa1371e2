#pragma once
// Lesson: the in-memory model of a lesson folder (lesson.json plus its media), exactly what the
// file says once validated: title, level, the reference frame, anchors, targets, instruments,
// reference bands, the overlays shown throughout and the ordered steps with their overlays and
// advance triggers. docs/LESSONS.md describes the format; lesson/format/lesson_loader.h reads it.
//
// All geometry is in reference-frame pixels (OpenCV convention, pixel centres at integers):
// anchored content is carried into the frame by its anchor's reference_to_frame; screen-fixed
// content is scaled from the reference frame's size to the video's (screenToFrame below).
// Media paths are resolved and checked to lie inside the folder.
//
// Plain data with a few look-ups: it does not parse, play, track or draw (the LessonPlayer turns
// it into a DrawList every frame).

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "lesson/draw/draw_list.h"
#include "lesson/draw/hud.h"
#include "lesson/player/reference_bands.h"
#include "tracking/anchor/anchor_region.h"

namespace lapar {

constexpr int kLessonFormatVersion = 1;  // "lapar_lesson": 1

enum class LessonLevel { kBeginner, kIntermediate, kAdvanced };
enum class Hand { kLeft, kRight };

// A file of the lesson folder: as written, and where it is. Images and videos also carry what
// validation found when it decoded them.
struct MediaFile {
  std::string src;             // relative to the folder, as written ("clips/demo.mp4")
  std::filesystem::path path;  // absolute and canonical, inside the folder
  cv::Size size;               // images and videos: pixels (0x0 for other files)
  int64_t duration_us = -1;    // videos: -1 when the container does not say
};

// ---- instruments ----

// How an instrument's tip is found: settings for one of tracking/'s detectors, in the file's
// units (the player converts them, e.g. hue_deg / 2 to OpenCV's hue). Unset = the detector's own
// default.
// Colour-marker segmentation (thesis ch. IV): hue in degrees 0..360 (low > high wraps through
// red); saturation and value 0..1.
struct MarkerDetectorSettings {
  std::array<double, 2> hue_deg{0, 360};
  std::optional<std::array<double, 2>> saturation;
  std::optional<double> min_value;
  std::optional<double> min_area_px;
  // The tip beyond the band's distal end, in band widths (`lapar calibrate marker --tip`).
  std::optional<double> tip_offset_widths;
  // The band's real width, for monocular depth under a one-camera calibration (mm, > 0).
  std::optional<double> width_mm;
};
// Marker-free shaft geometry: dark, low-saturation shafts.
struct ShaftDetectorSettings {
  std::optional<double> max_saturation;  // 0..1
  std::optional<double> min_length_px;
};
// A trained tip classifier (sliding-window model or cascade) stored in the lesson folder.
struct ModelDetectorSettings {
  MediaFile model;
};
using DetectorSettings =
    std::variant<MarkerDetectorSettings, ShaftDetectorSettings, ModelDetectorSettings>;

struct Instrument {
  std::string id;  // the ToolState id ("left", "right")
  Hand hand = Hand::kRight;
  std::optional<DetectorSettings> detector;  // unset: the tracker's default detector
};

// ---- regions ----

// A region tips are checked against (and that a "target" overlay highlights), in the anchors'
// region format. It moves with `anchor` when one is named; else it is fixed on the screen.
struct LessonTarget {
  std::string id;
  std::string anchor;  // "" = screen-fixed
  AnchorRegion region;
};

// Where a picture goes: four corners (tl, tr, br, bl) in reference-frame pixels, on `anchor`
// or fixed on the screen. A "rect": [x, y, w, h] becomes the outer edges of those pixels, as
// pixelRectCorners does.
struct Placement {
  std::array<cv::Point2d, 4> corners;
  std::optional<cv::Rect2d> rect;  // as written, when it was given as a rectangle
};

// ---- overlays ----

struct VideoOverlay {
  MediaFile media;
  Placement placement;
  bool loop = true;
  double rate = 1.0;     // playback speed, > 0
  double start_s = 0.0;  // where in the clip it starts (and loops back to)
};

struct ImageOverlay {
  MediaFile media;
  Placement placement;
};

enum class OutlineShape { kPolyline, kPolygon, kCircle, kArrow };
enum class Animation { kNone, kMarchingDashes, kPulse };

// A task outline. Polylines and polygons use `points`; an arrow is points[0] -> points[1] with a
// head of head_px; a circle is `center` and radius_px.
struct OutlineOverlay {
  OutlineShape shape = OutlineShape::kPolyline;
  std::vector<cv::Point2d> points;
  cv::Point2d center;
  double radius_px = 0;
  double head_px = 16;
  Color color;
  double width_px = 3;
  double dash_px = 0;  // 0 = solid
  double gap_px = 0;
  Animation animation = Animation::kNone;  // marching dashes move one dash + gap per period
  double period_s = 1.0;
};

struct TextOverlay {
  std::string text;  // UTF-8, '\n' breaks lines
  cv::Point2d at;    // see TextItem for how align uses it
  double size_px = 32;
  Color color;
  Color background{0, 0, 0, 0};
  double padding_px = 0;
  TextAlign align = TextAlign::kLeft;
};

// The HUD's widgets (lesson/draw/hud.h's panels), one per HudConfig show_* flag.
enum class HudWidget { kClock, kPath, kSpeed, kIdle, kSmoothness, kOutOfView };

struct HudOverlay {
  std::vector<HudWidget> widgets;  // in the order given, no repeats
  std::vector<std::string> tools;  // instrument ids; empty = all
  HudCorner corner = HudCorner::kTopLeft;
  // The HUD's top-left corner: set by "at", or the anchor's point when on an anchor with no
  // "at"; otherwise the HUD sits in `corner`.
  std::optional<cv::Point2d> at;
  double scale = 1.0;
  double out_of_view_after_s = 0.3;
};

// The recent path of one instrument's tip (frame coordinates, never anchored).
struct TipTrailOverlay {
  std::string tool;  // an instrument id
  double length_s = 2.0;
  Color color;
  double width_px = 3;
};

// Highlights a target; it follows the target's anchor.
struct TargetOverlay {
  std::string target;
  Color fill{0, 1, 0, 0.25f};
  Color border{0, 1, 0, 1};
  double width_px = 3;
  Animation animation = Animation::kNone;  // kNone or kPulse
  double period_s = 1.0;
};

// A glTF model standing on its anchor's plane at `at` (rendered once glTF support lands).
struct Model3dOverlay {
  MediaFile media;  // .gltf or .glb
  cv::Point2d at;   // on the anchor's plane (unused on a tool)
  double scale = 1.0;
  cv::Vec3d rotation_deg{0, 0, 0};  // about x, y, z of the anchor plane (on a tool: the model's)
  // Carried by a tracked tip instead of standing on a plane (lesson/player/model_placement.h):
  std::string tool;                       // an instrument id; "" = on the anchor's plane
  double depth_mm = 100.0;                // the tip's distance when it has no millimetres
  std::optional<cv::Point2d> shaft_from;  // reference px the shaft comes from; unset: the
                                          // top corner on the instrument's hand's side
  double elevation_deg = 45.0;            // the shaft's angle out of the image, towards the camera
};

using OverlayContent = std::variant<VideoOverlay, ImageOverlay, OutlineOverlay, TextOverlay,
                                    HudOverlay, TipTrailOverlay, TargetOverlay, Model3dOverlay>;

struct Overlay {
  // Unique in the lesson: as written, or the overlay's JSON Pointer ("/steps/0/overlays/1")
  // when the file gives none. Stable keys for the player's per-overlay state.
  std::string id;
  std::string json_path;               // where it is defined, for messages
  std::string anchor;                  // "" = screen-fixed; target overlays: their target's anchor
  double show_from_s = 0;              // after the step starts (lesson start: global ones)
  std::optional<double> show_until_s;  // > show_from_s; unset = to the step's end
  double opacity = 1.0;                // 0..1
  OverlayContent content;
};

// ---- advance triggers (any one of a step's triggers advances it) ----

struct KeyTrigger {
  std::string key;  // a key name (lessonKeyNames()), e.g. "space", "n", "f1"
};
struct TimeTrigger {
  double after_s = 0;  // after the step starts
};
// A tip inside a target (for hold_s seconds without leaving; 0 = on entering).
struct TipInTargetTrigger {
  std::string target;
  std::string tool;  // an instrument id; "" = any instrument
  double hold_s = 0;
};
enum class MetricScope { kStep, kTask };
// A live metric crossing a value: at_least or at_most (exactly one is set).
struct MetricTrigger {
  std::string metric;  // a metric key of lapar metrics' JSON, or "bimanual_dexterity"
  // An instrument id, or "dominant" / "non_dominant" / "average"; "" for bimanual_dexterity.
  std::string tool;
  MetricScope scope = MetricScope::kStep;
  std::optional<double> at_least, at_most;
};
// Every instrument out of view, for hold_s seconds.
struct AllOutOfViewTrigger {
  double hold_s = 0;
};
using Trigger =
    std::variant<KeyTrigger, TimeTrigger, TipInTargetTrigger, MetricTrigger, AllOutOfViewTrigger>;

struct LessonStep {
  std::string id;
  std::string title;
  std::string instructions;
  std::vector<Overlay> overlays;
  std::vector<Trigger> advance;  // never empty (default: the "space" key)
};

struct Lesson {
  std::filesystem::path dir;  // canonical
  int version = kLessonFormatVersion;
  std::string title, description;
  std::optional<LessonLevel> level;
  MediaFile reference_image;  // its size is the reference frame's
  std::vector<AnchorSpec> anchors;
  std::vector<LessonTarget> targets;
  std::vector<Instrument> instruments;
  Hand dominant_hand = Hand::kRight;
  std::optional<ReferenceBands> reference_bands;  // per-step bands use the step ids
  std::vector<Overlay> overlays;                  // shown during every step
  std::vector<LessonStep> steps;                  // at least one

  cv::Size referenceSize() const { return reference_image.size; }
  const AnchorSpec* findAnchor(const std::string& id) const;
  const LessonTarget* findTarget(const std::string& id) const;
  const Instrument* findInstrument(const std::string& id) const;
  const Instrument* dominantInstrument() const;  // nullptr without instruments
  int stepIndex(const std::string& id) const;    // -1 when there is none
  // Every file the lesson uses (reference image, clips, images, models, detector models),
  // once each, sorted.
  std::vector<std::filesystem::path> mediaFiles() const;
};

// A screen-fixed point in reference-frame pixels, in a frame of `frame` pixels (scaled so the
// reference frame's edges land on the frame's).
cv::Point2d screenToFrame(const cv::Point2d& reference_px, cv::Size reference, cv::Size frame);

// The names lesson.json uses for each enum ("beginner", "marching_dashes", "top_left", ...).
std::string toString(LessonLevel level);
std::string toString(Hand hand);
std::string toString(OutlineShape shape);
std::string toString(Animation animation);
std::string toString(HudWidget widget);
std::string toString(HudCorner corner);
std::string toString(MetricScope scope);
// The "type" of an overlay or trigger ("video", "tip_in_target", ...).
std::string typeName(const OverlayContent& content);
std::string typeName(const Trigger& trigger);

// The key names a key trigger may use: "a".."z", "0".."9", "space", "enter", "tab",
// "backspace", "left", "right", "up", "down", "page_up", "page_down", "home", "end",
// "f1".."f12".
const std::vector<std::string>& lessonKeyNames();

}  // namespace lapar
