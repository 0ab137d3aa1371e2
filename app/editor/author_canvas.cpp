// AuthorView's video view: the frame with the lesson drawn by the compositor (or the preview's
// own DrawList), the anchors as tracked, the selected overlay's handles, and the drawing tools.
// Points travel screen -> frame pixels (the view's fit) -> reference pixels (the inverse of the
// overlay's anchor mapping, or of the screen-fixed scaling).
// epoxy before anything that includes GL's own headers (GLFW, ImGui's back end).
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/editor/author_view.h"
#include "app/session/lesson_session.h"
#include "lesson/draw/overlay_items.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"
#include "render/compositor/compositor.h"

namespace lapar {
namespace {

constexpr float kHandlePx = 5, kRotateOffsetPx = 28, kPickPx = 8;
constexpr double kDefaultAnchorRadius = 40;

ImVec2 im(const cv::Point2d& p) { return {static_cast<float>(p.x), static_cast<float>(p.y)}; }

bool isAnchorTool(AuthorTool t) {
  return t == AuthorTool::kAnchorPoint || t == AuthorTool::kAnchorRect ||
         t == AuthorTool::kAnchorPolygon;
}

cv::Point2d apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1);
  return {v[0] / v[2], v[1] / v[2]};
}

// Frame pixels of a polygon through a homography.
std::vector<cv::Point2f> mapped(const cv::Matx33d& h, const std::vector<cv::Point2d>& points) {
  std::vector<cv::Point2f> out;
  for (const auto& p : points) out.push_back(apply(h, p));
  return out;
}

std::string anchorsKey(const Lesson& l) {
  std::string key = l.reference_image.path.string();
  for (const AnchorSpec& a : l.anchors) {
    key += "|" + a.id + ":" + std::to_string(static_cast<int>(a.model));
    for (const auto& p : a.region.outline) key += "," + std::to_string(p.x) + "," + std::to_string(p.y);
  }
  return key;
}

double distanceToSegment(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& b) {
  const cv::Point2d ab = b - a;
  const double t = ab.dot(ab) > 0 ? std::clamp((p - a).dot(ab) / ab.dot(ab), 0.0, 1.0) : 0.0;
  return cv::norm(p - (a + t * ab));
}

// The box the scale and rotate handles sit on: the points' bounds, a circle's whole disc.
cv::Rect2d handleBox(const Overlay& o, const std::vector<cv::Point2d>& screen) {
  const auto* c = std::get_if<OutlineOverlay>(&o.content);
  if (c && c->shape == OutlineShape::kCircle && screen.size() == 2) {
    const double r = cv::norm(screen[1] - screen[0]);
    return {screen[0].x - r, screen[0].y - r, 2 * r, 2 * r};
  }
  return boundingBox(screen);
}

}  // namespace

// ---- composing the frame ----

void AuthorView::composeVideo() {
  const Lesson& l = doc_.lesson();
  DrawList list;
  if (preview_ && video_.frame().pts_us == preview_pts_) {
    list = preview_list_;  // the video is paused or over: the player has seen this frame
  } else if (preview_) {
    Frame f = video_.frame();
    preview_pts_ = f.pts_us;
    f.pts_us -= preview_start_us_;
    std::vector<std::string> keys;
    if (preview_step_ > 0) {  // one "next step" a frame until the chosen step is reached
      keys.push_back("right");
      --preview_step_;
    }
    keys.insert(keys.end(), preview_keys_.begin(), preview_keys_.end());
    preview_keys_.clear();
    try {
      list = preview_list_ = preview_->frame(f, keys);
    } catch (const Error& e) {
      stopPreview();
      status(e.what(), true);
    }
  } else {
    tracking_.update(l, anchorsKey(l), video_);
    list = editDrawList();
  }
  // While an anchor is marked the view shows the reference frame it is marked on.
  if (isAnchorTool(tool_) && !preview_) {
    try {
      cv::Mat ref = readImage(l.reference_image.path);
      cv::resize(ref, ref, video_.size());
      Frame f;
      f.image = ref;
      compositor_->beginFrame(f);
    } catch (const Error&) {
      compositor_->beginFrame(video_.frame());
    }
  } else {
    compositor_->beginFrame(video_.frame());
  }
  compositor_->draw(list);
  compositor_->composeRgba();
}

std::optional<FrameMapping> AuthorView::mappingOf(const std::string& anchor) const {
  const Lesson& l = doc_.lesson();
  if (anchor.empty() || isAnchorTool(tool_))
    return FrameMapping::screen(l.referenceSize(), video_.size());
  const AnchorState* s = findAnchorState(tracking_.scene(), anchor);
  if (!s || s->status == AnchorStatus::kAcquiring) return std::nullopt;
  // A lost anchor keeps its last pose: the editor shows where content was, dimmed by the list.
  return FrameMapping{s->reference_to_frame};
}

DrawList AuthorView::editDrawList() {
  DrawList list;
  list.pts_us = video_.frame().pts_us;
  for (const Overlay& o : doc_.lesson().overlays) appendOverlay(o, list);
  if (step_ >= 0)
    for (const Overlay& o : doc_.lesson().steps[step_].overlays) appendOverlay(o, list);
  appendAnchors(list);
  return list;
}

void AuthorView::appendAnchors(DrawList& list) {
  const Lesson& l = doc_.lesson();
  for (size_t i = 0; i < l.anchors.size(); ++i) {
    const AnchorSpec& a = l.anchors[i];
    const AnchorState* s = findAnchorState(tracking_.scene(), a.id);
    const bool posed = isAnchorTool(tool_) || (s && hasPose(s->status));
    const auto mapping = isAnchorTool(tool_) || !s ? FrameMapping::screen(l.referenceSize(), video_.size())
                                                   : FrameMapping{s->reference_to_frame};
    PolylineItem line;
    line.points = mapped(mapping.reference_to_frame, a.region.outline);
    line.closed = true;
    line.color = posed ? Color{0.2f, 0.9f, 1.0f, 0.9f} : Color{1.0f, 0.35f, 0.3f, 0.9f};
    line.width_px = anchor_ == static_cast<int>(i) ? 3.0f : 1.5f;
    line.dash_px = 8;
    line.gap_px = 5;
    list.items.push_back(line);
    TextItem label;
    label.utf8 = a.id + (s ? " · " + toString(s->status) : "");
    label.position = cv::Point2f(apply(mapping.reference_to_frame, a.region.point)) + cv::Point2f(-20, -8);
    label.size_px = 11;
    label.color = line.color;
    label.background = {0, 0, 0, 0.5f};
    label.padding_px = 3;
    list.items.push_back(label);
  }
}

const ImageSource& AuthorView::picture(const Overlay& o) {
  const MediaFile* media = nullptr;
  bool video = false;
  if (const auto* v = std::get_if<VideoOverlay>(&o.content)) media = &v->media, video = true;
  if (const auto* i = std::get_if<ImageOverlay>(&o.content)) media = &i->media;
  ImageSource& source = pictures_[media->path.string()];
  if (source.key.empty()) {
    source.key = "author:" + media->path.string();
    try {
      if (video) {  // the clip's first frame stands for it while editing
        SourceOptions options;
        options.image_format = PixelFormat::kRgba8;
        if (auto f = VideoReader::open(media->path, options)->read()) source.rgba = f->image;
      } else {
        source.rgba = readImage(media->path, PixelFormat::kRgba8);
      }
    } catch (const Error&) {
      source.rgba = cv::Mat(8, 8, CV_8UC4, cv::Scalar(200, 60, 60, 160));  // the problem is listed
    }
  }
  return source;
}

void AuthorView::appendOverlay(const Overlay& o, DrawList& list) {
  const auto mapping = mappingOf(o.anchor);
  if (!mapping) return;
  ItemStyle style{*mapping, static_cast<float>(o.opacity), 0};
  if (const auto* outline = std::get_if<OutlineOverlay>(&o.content)) {
    appendOutline(*outline, style, list);
  } else if (const auto* text = std::get_if<TextOverlay>(&o.content)) {
    appendText(*text, style, list);
  } else if (std::holds_alternative<VideoOverlay>(o.content) ||
             std::holds_alternative<ImageOverlay>(o.content)) {
    const Placement& p = std::holds_alternative<VideoOverlay>(o.content)
                             ? std::get<VideoOverlay>(o.content).placement
                             : std::get<ImageOverlay>(o.content).placement;
    if (auto quad = pictureQuad(p, style)) {
      quad->image = picture(o);
      list.items.push_back(*quad);
    }
  } else if (const auto* target = std::get_if<TargetOverlay>(&o.content)) {
    if (const LessonTarget* t = doc_.lesson().findTarget(target->target)) {
      const auto tm = mappingOf(t->anchor);
      if (tm)
        appendTarget(*target, *t, targetFillImage(*target, *t, "author:" + o.id),
                     ItemStyle{*tm, static_cast<float>(o.opacity), 0}, list);
    }
  } else {
    // HUDs, models and trails show as labelled markers; Preview draws them for real.
    std::optional<cv::Point2d> at;
    std::string label = typeName(o.content);
    if (const auto* m = std::get_if<Model3dOverlay>(&o.content)) at = m->at, label = "3D " + m->media.src;
    if (const auto* h = std::get_if<HudOverlay>(&o.content)) {
      at = h->at;
      label = "HUD (" + toString(h->corner) + ")";
      if (!at) {
        const cv::Size r = doc_.lesson().referenceSize();
        const bool right = h->corner == HudCorner::kTopRight || h->corner == HudCorner::kBottomRight;
        const bool bottom = h->corner == HudCorner::kBottomLeft || h->corner == HudCorner::kBottomRight;
        at = cv::Point2d(right ? r.width - 190.0 : 10.0, bottom ? r.height - 50.0 : 10.0);
      }
    }
    if (!at) return;
    const auto p = mapping->map(*at);
    if (!p) return;
    RectItem box;
    box.rect = {p->x, p->y, 180, 40};
    box.fill = {0.1f, 0.1f, 0.15f, 0.6f};
    box.corner_radius_px = 6;
    list.items.push_back(box);
    TextItem t;
    t.utf8 = label;
    t.position = *p + cv::Point2f(8, 10);
    t.size_px = 12;
    list.items.push_back(t);
  }
}

// ---- the view ----

cv::Point2d AuthorView::toScreen(const cv::Point2d& f) const {
  return view_origin_ + (f + cv::Point2d(0.5, 0.5)) * view_scale_;
}

cv::Point2d AuthorView::toFrame(const cv::Point2d& s) const {
  return (s - view_origin_) * (1.0 / view_scale_) - cv::Point2d(0.5, 0.5);
}

std::optional<cv::Point2d> AuthorView::toReference(const cv::Point2d& frame_px,
                                                   const std::string& anchor) const {
  const auto m = mappingOf(anchor);
  if (!m) return std::nullopt;
  return apply(m->reference_to_frame.inv(), frame_px);
}

std::optional<cv::Point2d> AuthorView::overlayToFrame(const Overlay& o, const cv::Point2d& p) const {
  std::string anchor = o.anchor;
  if (const auto* t = std::get_if<TargetOverlay>(&o.content))
    if (const LessonTarget* target = doc_.lesson().findTarget(t->target)) anchor = target->anchor;
  const auto m = mappingOf(anchor);
  if (!m) return std::nullopt;
  return apply(m->reference_to_frame, p);
}

void AuthorView::canvas() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const float top = ImGui::GetFrameHeight() + 44;
  const ImVec2 pos{vp->Pos.x + 300, vp->Pos.y + top};
  const ImVec2 size{vp->Size.x - 300 - 340, vp->Size.y - top - 150};
  ImGui::SetNextWindowPos(pos);
  ImGui::SetNextWindowSize(size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, {0, 0});
  ImGui::Begin("##view", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::PopStyleVar();
  const cv::Size frame = compositor_->outputSize();
  view_scale_ = std::min((size.x - 16) / frame.width, (size.y - 40) / frame.height);
  const ImVec2 shown{static_cast<float>(frame.width * view_scale_),
                     static_cast<float>(frame.height * view_scale_)};
  view_origin_ = {pos.x + (size.x - shown.x) / 2, pos.y + 8};
  ImGui::SetCursorScreenPos(im(view_origin_));
  const GLuint texture = compositor_->composeRgba().id();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture)), shown);
  track("view");
  canvas_hovered_ = ImGui::IsItemHovered();
  const char* hint =
      preview_ ? "Preview: the lesson plays with tracking; its keys work; Esc stops."
      : isAnchorTool(tool_)
          ? "Marking an anchor on the reference frame. Polygon: click points, Enter closes."
      : tool_ == AuthorTool::kMarkerBand ? "Drag a rectangle inside the instrument's colour band."
      : tool_ == AuthorTool::kMarkerTip  ? "Click the instrument's tip."
      : tool_ == AuthorTool::kSelect
          ? "Click an overlay to select it; drag it or its handles."
          : "Drawing: click (polyline, polygon: Enter ends) or drag (circle, arrow).";
  ImGui::SetCursorScreenPos({pos.x + 12, static_cast<float>(view_origin_.y + shown.y + 8)});
  ImGui::TextDisabled("%s   frame %lld, %.2f s", hint, static_cast<long long>(video_.frame().index),
                      video_.frame().pts_us / 1e6);
  if (!preview_) {
    const cv::Point2d mouse(ImGui::GetIO().MousePos.x, ImGui::GetIO().MousePos.y);
    if (canvas_hovered_ && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      if (tool_ == AuthorTool::kSelect) selectAt(mouse);
      else canvasTool(toFrame(mouse));
    }
    if (dragging_) dragSelection(mouse);
    if (tool_ != AuthorTool::kSelect && !draft_.empty() && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
      const cv::Point2d f = toFrame(mouse);
      const bool drag_tool = tool_ == AuthorTool::kAnchorRect || tool_ == AuthorTool::kCircle ||
                             tool_ == AuthorTool::kArrow || tool_ == AuthorTool::kAnchorPoint ||
                             tool_ == AuthorTool::kMarkerBand;
      if (drag_tool) {
        draft_.resize(1);
        draft_.push_back(f);
        finishDraft();
      }
    }
    if (canvas_hovered_ && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) finishDraft();
    drawHandles();
    drawMarkerPick();
    drawDraft();
  }
  ImGui::End();
}

void AuthorView::canvasTool(const cv::Point2d& f) {
  switch (tool_) {
    case AuthorTool::kText: {
      const auto ref = toReference(f, attach_);
      if (!ref) return status("The anchor has no pose in this frame", true);
      TextOverlay t;
      t.text = "Text";
      t.at = *ref;
      t.size_px = std::round(doc_.lesson().referenceSize().height / 18.0);
      t.background = {0, 0, 0, 0.6f};
      t.padding_px = 6;
      Overlay o;
      o.anchor = attach_;
      o.content = t;
      addOverlay(std::move(o), "Add text");
      return;
    }
    case AuthorTool::kAnchorRect:
    case AuthorTool::kAnchorPoint:
    case AuthorTool::kCircle:
    case AuthorTool::kArrow:
    case AuthorTool::kMarkerBand:
      draft_ = {f};  // the release ends it
      return;
    case AuthorTool::kMarkerTip:
      calibrateMarkerAt(marker_.band, f);
      if (marker_.ok) {
        tool_ = AuthorTool::kSelect;
        status("Tip placed (the inspector says where)");
      } else {
        status(marker_.message, true);
      }
      return;
    default:
      draft_.push_back(f);
  }
}

void AuthorView::finishDraft() {
  if (draft_.empty()) return;
  const std::vector<cv::Point2d> pts = draft_;
  draft_.clear();
  const Lesson& l = doc_.lesson();
  if (tool_ == AuthorTool::kMarkerBand) {
    const cv::Rect2d box = boundingBox(pts);
    const cv::Rect band(cvRound(box.x), cvRound(box.y), cvRound(box.width), cvRound(box.height));
    calibrateMarkerAt(band, std::nullopt);
    if (!marker_.ok) return status(marker_.message, true);
    tool_ = AuthorTool::kMarkerTip;
    return status("Band found: now click the tip (or leave it where it was)");
  }
  if (isAnchorTool(tool_)) {
    const FrameMapping screen = FrameMapping::screen(l.referenceSize(), video_.size());
    std::vector<cv::Point2d> ref;
    for (const auto& p : pts) ref.push_back(apply(screen.reference_to_frame.inv(), p));
    AnchorSpec a;
    a.id = freshId(l, IdKind::kAnchor, "anchor");
    try {
      if (tool_ == AuthorTool::kAnchorPoint) {
        const double r = ref.size() > 1 ? cv::norm(ref[1] - ref[0]) : 0;
        a.region = pointRegion(cv::Point2d(std::round(ref[0].x), std::round(ref[0].y)),
                               r >= 4 ? std::round(r) : kDefaultAnchorRadius);
      } else if (tool_ == AuthorTool::kAnchorRect) {
        const cv::Rect2d box = boundingBox(ref);
        a.region = rectRegion({std::round(box.x + 0.5), std::round(box.y + 0.5),
                               std::round(box.width), std::round(box.height)});
      } else {
        for (auto& p : ref) p = {std::round(p.x * 10) / 10, std::round(p.y * 10) / 10};
        a.region = polygonRegion(ref);
      }
    } catch (const Error& e) {
      return status(std::string("No anchor: ") + e.what(), true);
    }
    doc_.edit("Add anchor", [&](Lesson& m) { m.anchors.push_back(a); });
    anchor_ = static_cast<int>(doc_.lesson().anchors.size()) - 1;
    if (attach_.empty()) attach_ = a.id;
    tool_ = AuthorTool::kSelect;
    return status("Anchor \"" + a.id + "\" marked; new overlays go on it");
  }
  std::vector<cv::Point2d> ref;
  for (const auto& p : pts) {
    const auto r = toReference(p, attach_);
    if (!r) return status("The anchor has no pose in this frame", true);
    ref.push_back({std::round(r->x * 10) / 10, std::round(r->y * 10) / 10});
  }
  OutlineOverlay o;
  o.color = Color{0.0f, 0.9f, 1.0f, 1.0f};
  if (tool_ == AuthorTool::kCircle) {
    o.shape = OutlineShape::kCircle;
    o.center = ref[0];
    o.radius_px = ref.size() > 1 ? std::max(2.0, std::round(cv::norm(ref[1] - ref[0]))) : 40;
  } else if (tool_ == AuthorTool::kArrow) {
    if (ref.size() < 2 || ref[0] == ref[1]) return status("Drag to draw an arrow", true);
    o.shape = OutlineShape::kArrow;
    o.points = {ref[0], ref[1]};
    o.color = Color{0.2f, 1.0f, 0.3f, 1.0f};
  } else {
    o.shape = tool_ == AuthorTool::kPolygon ? OutlineShape::kPolygon : OutlineShape::kPolyline;
    // A double-click adds its point twice.
    for (size_t i = 0; i < ref.size(); ++i)
      if (o.points.empty() || cv::norm(o.points.back() - ref[i]) > 1) o.points.push_back(ref[i]);
    const size_t need = tool_ == AuthorTool::kPolygon ? 3 : 2;
    if (o.points.size() < need) return status("Too few points for the shape", true);
    o.dash_px = 12;
    o.gap_px = 8;
  }
  Overlay overlay;
  overlay.anchor = attach_;
  overlay.content = o;
  addOverlay(std::move(overlay), "Draw " + toString(o.shape));
}

// ---- selecting and dragging ----

void AuthorView::selectAt(const cv::Point2d& screen) {
  const auto& list = selectedOverlays();
  // The selected overlay's handles first.
  if (const Overlay* o = selectedOverlay()) {
    const auto points = overlayPoints(*o);
    const auto centre = overlayCentre(*o);
    std::vector<cv::Point2d> on_screen;
    for (const auto& p : points)
      if (auto f = overlayToFrame(*o, p)) on_screen.push_back(toScreen(*f));
    if (centre && on_screen.size() == points.size() && !on_screen.empty()) {
      const cv::Rect2d box = handleBox(*o, on_screen);
      const cv::Point2d scale_handle(box.x + box.width + 10, box.y + box.height + 10);
      const cv::Point2d rotate_handle(box.x + box.width / 2, box.y - kRotateOffsetPx);
      const auto start = [&](Drag d) {
        drag_ = d;
        dragging_ = true;
        drag_last_ = screen;
        doc_.beginGesture(d == Drag::kScale ? "Scale overlay" : d == Drag::kRotate ? "Rotate overlay" : "Move point");
      };
      if (cv::norm(screen - scale_handle) < kPickPx) return start(Drag::kScale);
      if (cv::norm(screen - rotate_handle) < kPickPx) return start(Drag::kRotate);
      for (size_t i = 0; i < on_screen.size(); ++i)
        if (cv::norm(screen - on_screen[i]) < kPickPx) {
          drag_vertex_ = i;
          return start(Drag::kVertex);
        }
    }
  }
  // Then the overlays, topmost first: near an edge of their shape or inside their box.
  for (int i = static_cast<int>(list.size()) - 1; i >= 0; --i) {
    std::vector<cv::Point2d> s;
    for (const auto& p : overlayPoints(list[i]))
      if (auto f = overlayToFrame(list[i], p)) s.push_back(toScreen(*f));
    if (s.empty()) continue;
    bool hit = false;
    if (const auto* c = std::get_if<OutlineOverlay>(&list[i].content); c && c->shape == OutlineShape::kCircle)
      hit = std::abs(cv::norm(screen - s[0]) - cv::norm(s[1] - s[0])) < kPickPx || cv::norm(screen - s[0]) < kPickPx;
    else if (s.size() == 1)
      hit = cv::Rect2d(s[0].x - 4, s[0].y - 4, 120, 40).contains(screen);
    else
      for (size_t k = 0; k + 1 < s.size() + 1 && !hit; ++k)
        hit = distanceToSegment(screen, s[k], s[(k + 1) % s.size()]) < kPickPx;
    if (!hit && s.size() >= 4 && !std::holds_alternative<OutlineOverlay>(list[i].content)) {
      const cv::Rect2d box = boundingBox(s);
      hit = box.contains(screen);
    }
    if (hit) {
      overlay_ = i;
      drag_ = Drag::kBody;
      dragging_ = true;
      drag_last_ = screen;
      doc_.beginGesture("Move overlay");
      return;
    }
  }
  overlay_ = -1;
}

void AuthorView::dragSelection(const cv::Point2d& screen) {
  const Overlay* o = selectedOverlay();
  if (!o || !ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    dragging_ = false;
    drag_ = Drag::kNone;
    doc_.endGesture();
    return;
  }
  if (screen == drag_last_) return;
  std::string anchor = o->anchor;
  const auto before = toReference(toFrame(drag_last_), anchor), now = toReference(toFrame(screen), anchor);
  const auto centre = overlayCentre(*o);
  if (!before || !now) return;
  const int s = step_, index = overlay_;
  const auto ov = [s, index](Lesson& l) -> Overlay& { return overlaysOf(l, s)[index]; };
  switch (drag_) {
    case Drag::kBody:
      doc_.edit("Move overlay", [&](Lesson& l) { translateOverlay(ov(l), *now - *before); });
      break;
    case Drag::kVertex:
      doc_.edit("Move point", [&](Lesson& l) { moveOverlayPoint(ov(l), drag_vertex_, *now); });
      break;
    case Drag::kScale:
      if (centre && cv::norm(*before - *centre) > 1)
        doc_.edit("Scale overlay", [&](Lesson& l) {
          scaleOverlay(ov(l), *centre, cv::norm(*now - *centre) / cv::norm(*before - *centre));
        });
      break;
    case Drag::kRotate:
      if (centre) {
        const double a0 = std::atan2(before->y - centre->y, before->x - centre->x);
        const double a1 = std::atan2(now->y - centre->y, now->x - centre->x);
        doc_.edit("Rotate overlay", [&](Lesson& l) { rotateOverlay(ov(l), *centre, (a1 - a0) * 180 / CV_PI); });
      }
      break;
    case Drag::kNone:
      break;
  }
  drag_last_ = screen;
}

void AuthorView::drawHandles() {
  const Overlay* o = selectedOverlay();
  if (!o) return;
  std::vector<cv::Point2d> s;
  for (const auto& p : overlayPoints(*o))
    if (auto f = overlayToFrame(*o, p)) s.push_back(toScreen(*f));
  if (s.empty()) return;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImU32 handle = IM_COL32(255, 200, 40, 255), edge = IM_COL32(20, 20, 20, 255);
  const cv::Rect2d box = handleBox(*o, s);
  dl->AddRect(im({box.x - 4, box.y - 4}), im({box.x + box.width + 4, box.y + box.height + 4}),
              IM_COL32(255, 200, 40, 140), 0, 0, 1.0f);
  for (const auto& p : s) {
    dl->AddRectFilled(im(p - cv::Point2d(kHandlePx, kHandlePx)), im(p + cv::Point2d(kHandlePx, kHandlePx)), handle);
    dl->AddRect(im(p - cv::Point2d(kHandlePx, kHandlePx)), im(p + cv::Point2d(kHandlePx, kHandlePx)), edge);
  }
  const cv::Point2d scale_handle(box.x + box.width + 10, box.y + box.height + 10);
  dl->AddRectFilled(im(scale_handle - cv::Point2d(6, 6)), im(scale_handle + cv::Point2d(6, 6)), IM_COL32(90, 200, 255, 255));
  const cv::Point2d rotate_handle(box.x + box.width / 2, box.y - kRotateOffsetPx);
  dl->AddLine(im({box.x + box.width / 2, box.y - 4}), im(rotate_handle), IM_COL32(90, 200, 255, 200), 1.5f);
  dl->AddCircleFilled(im(rotate_handle), 6, IM_COL32(90, 200, 255, 255));
  widgets_["handle.scale"] = {static_cast<float>(scale_handle.x), static_cast<float>(scale_handle.y), 0, 0};
  widgets_["handle.rotate"] = {static_cast<float>(rotate_handle.x), static_cast<float>(rotate_handle.y), 0, 0};
}

void AuthorView::drawDraft() {
  if (draft_.empty()) return;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImU32 colour = IM_COL32(255, 230, 80, 255);
  const cv::Point2d mouse(ImGui::GetIO().MousePos.x, ImGui::GetIO().MousePos.y);
  const cv::Point2d first = toScreen(draft_[0]);
  switch (tool_) {
    case AuthorTool::kAnchorRect:
    case AuthorTool::kMarkerBand:
      dl->AddRect(im(first), im(mouse), colour, 0, 0, 2);
      break;
    case AuthorTool::kCircle:
    case AuthorTool::kAnchorPoint:
      dl->AddCircle(im(first), static_cast<float>(cv::norm(mouse - first)), colour, 48, 2);
      break;
    default: {
      std::vector<ImVec2> pts;
      for (const auto& p : draft_) pts.push_back(im(toScreen(p)));
      pts.push_back(im(mouse));
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), colour, 0, 2);
      for (const auto& p : pts) dl->AddCircleFilled(p, 4, colour);
    }
  }
}

}  // namespace lapar
