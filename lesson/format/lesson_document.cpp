#include "lesson/format/lesson_document.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "media/error.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxUndo = 500;

cv::Point2d rotated(const cv::Point2d& p, const cv::Point2d& c, double degrees) {
  const double a = degrees * std::numbers::pi / 180, cs = std::cos(a), sn = std::sin(a);
  const cv::Point2d d = p - c;
  return {c.x + cs * d.x - sn * d.y, c.y + sn * d.x + cs * d.y};
}

// Every point of an overlay's geometry through `f` (a circle's centre; its radius is the
// caller's), in overlayPoints() order.
template <typename F>
void mapPoints(Overlay& o, F f) {
  std::visit(
      [&](auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, VideoOverlay> || std::is_same_v<T, ImageOverlay>) {
          for (auto& p : c.placement.corners) p = f(p);
        } else if constexpr (std::is_same_v<T, OutlineOverlay>) {
          if (c.shape == OutlineShape::kCircle) c.center = f(c.center);
          for (auto& p : c.points) p = f(p);
        } else if constexpr (std::is_same_v<T, TextOverlay> || std::is_same_v<T, Model3dOverlay>) {
          c.at = f(c.at);
        } else if constexpr (std::is_same_v<T, HudOverlay>) {
          if (c.at) c.at = f(*c.at);
        }
      },
      o.content);
}

// A picture's rect as written, kept while the corners still make that rectangle.
void syncRect(Placement& p) {
  if (!p.rect) return;
  const auto& c = p.corners;
  const bool axis = c[0].y == c[1].y && c[1].x == c[2].x && c[2].y == c[3].y && c[3].x == c[0].x;
  if (!axis || c[1].x <= c[0].x || c[3].y <= c[0].y) {
    p.rect.reset();
    return;
  }
  p.rect = cv::Rect2d(c[0].x + 0.5, c[0].y + 0.5, c[1].x - c[0].x, c[3].y - c[0].y);
}

void syncRects(Overlay& o) {
  if (auto* v = std::get_if<VideoOverlay>(&o.content)) syncRect(v->placement);
  if (auto* i = std::get_if<ImageOverlay>(&o.content)) syncRect(i->placement);
}

}  // namespace

MediaInfo CachingProbe::probe(const fs::path& path, MediaKind kind) const {
  std::error_code ec;
  const auto mtime = fs::last_write_time(path, ec);
  const uintmax_t size = fs::file_size(path, ec);
  Entry& e = cache_[{path.string(), kind}];
  if (e.mtime != mtime || e.size != size || (e.info.size.empty() && e.error.empty())) {
    e = Entry{mtime, size, {}, {}};
    try {
      e.info = inner_.probe(path, kind);
    } catch (const Error& error) {
      e.error = error.what();
    }
  }
  if (!e.error.empty()) throw Error(e.error);
  return e.info;
}

LessonDocument::LessonDocument(Lesson lesson, std::optional<std::string> saved,
                               const MediaProbe& probe)
    : lesson_(std::move(lesson)),
      saved_(std::move(saved)),
      probe_(std::make_shared<CachingProbe>(probe)) {}

LessonDocument LessonDocument::open(const fs::path& dir, const MediaProbe& probe) {
  LessonLoadResult r = loadLesson(dir, probe);
  if (!r.ok()) throw LessonError(dir, std::move(r.problems));
  // Dirty compares canonical texts: a file written by hand is not "changed" by opening it.
  std::string saved = writeLessonJson(*r.lesson);
  return LessonDocument(std::move(*r.lesson), std::move(saved), probe);
}

LessonDocument LessonDocument::create(const fs::path& dir, const std::string& reference_src,
                                      cv::Size reference_size, const MediaProbe& probe) {
  fs::create_directories(dir);
  Lesson l;
  l.dir = fs::canonical(dir);
  l.title = "New lesson";
  l.reference_image.src = reference_src;
  l.reference_image.path = l.dir / reference_src;
  l.reference_image.size = reference_size;
  insertStep(l, -1);
  return LessonDocument(std::move(l), std::nullopt, probe);
}

void LessonDocument::push(std::vector<Snapshot>& stack, std::string what) {
  stack.push_back({std::move(what), lesson_});
  if (stack.size() > kMaxUndo) stack.erase(stack.begin());
}

void LessonDocument::edit(const std::string& what, const std::function<void(Lesson&)>& change) {
  if (gesture_) {
    change(lesson_);
    gesture_changed_ = true;
  } else {
    push(undo_, what);
    change(lesson_);
  }
  redo_.clear();
  ++revision_;
}

void LessonDocument::beginGesture(const std::string& what) {
  if (gesture_) return;
  gesture_ = Snapshot{what, lesson_};
  gesture_changed_ = false;
}

void LessonDocument::endGesture() {
  if (!gesture_) return;
  if (gesture_changed_) {
    undo_.push_back(std::move(*gesture_));
    if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
  }
  gesture_.reset();
}

std::string LessonDocument::undoName() const { return undo_.empty() ? "" : undo_.back().what; }
std::string LessonDocument::redoName() const { return redo_.empty() ? "" : redo_.back().what; }

void LessonDocument::undo() { restore(undo_, redo_); }
void LessonDocument::redo() { restore(redo_, undo_); }

// Goes back to the newest snapshot of `from`, keeping the present in `to`.
void LessonDocument::restore(std::vector<Snapshot>& from, std::vector<Snapshot>& to) {
  endGesture();
  if (from.empty()) return;
  Snapshot s = std::move(from.back());
  from.pop_back();
  push(to, s.what);
  lesson_ = std::move(s.lesson);
  ++revision_;
}

const std::string& LessonDocument::text() const {
  if (text_revision_ != revision_) {
    text_ = writeLessonJson(lesson_);
    text_revision_ = revision_;
  }
  return text_;
}

bool LessonDocument::dirty() const { return !saved_ || *saved_ != text(); }

const std::vector<LessonProblem>& LessonDocument::problems() const {
  if (checked_revision_ != revision_) {
    problems_ = parseLesson(text(), lesson_.dir, *probe_).problems;
    checked_revision_ = revision_;
  }
  return problems_;
}

void LessonDocument::save(const SaveHook& hook) {
  const std::string t = text();
  saveLessonFile(lesson_.dir, t, hook);
  saved_ = t;
}

// ---- helpers ----

namespace {
template <typename T>
bool hasId(const std::vector<T>& items, const std::string& id) {
  return std::any_of(items.begin(), items.end(), [&](const T& t) { return t.id == id; });
}

bool overlayIdUsed(const Lesson& l, const std::string& id) {
  if (hasId(l.overlays, id)) return true;
  return std::any_of(l.steps.begin(), l.steps.end(),
                     [&](const LessonStep& s) { return hasId(s.overlays, id); });
}
}  // namespace

std::string freshId(const Lesson& l, IdKind kind, const std::string& prefix) {
  for (int n = 1;; ++n) {
    const std::string id = prefix + std::to_string(n);
    bool used = false;
    switch (kind) {
      case IdKind::kAnchor:
        used = hasId(l.anchors, id);
        break;
      case IdKind::kTarget:
        used = hasId(l.targets, id);
        break;
      case IdKind::kInstrument:
        used = hasId(l.instruments, id);
        break;
      case IdKind::kStep:
        used = hasId(l.steps, id);
        break;
      case IdKind::kOverlay:
        used = overlayIdUsed(l, id);
        break;
    }
    if (!used) return id;
  }
}

std::vector<Overlay>& overlaysOf(Lesson& l, int step) {
  return step < 0 ? l.overlays : l.steps.at(static_cast<size_t>(step)).overlays;
}
const std::vector<Overlay>& overlaysOf(const Lesson& l, int step) {
  return step < 0 ? l.overlays : l.steps.at(static_cast<size_t>(step)).overlays;
}

std::vector<cv::Point2d> overlayPoints(const Overlay& o) {
  std::vector<cv::Point2d> out;
  Overlay copy = o;
  mapPoints(copy, [&](const cv::Point2d& p) {
    out.push_back(p);
    return p;
  });
  if (const auto* c = std::get_if<OutlineOverlay>(&o.content);
      c && c->shape == OutlineShape::kCircle)
    out.push_back(c->center + cv::Point2d(c->radius_px, 0));
  return out;
}

std::optional<cv::Point2d> overlayCentre(const Overlay& o) {
  const auto points = overlayPoints(o);
  if (points.empty()) return std::nullopt;
  if (const auto* c = std::get_if<OutlineOverlay>(&o.content);
      c && c->shape == OutlineShape::kCircle)
    return c->center;
  const cv::Rect2d box = boundingBox(points);
  return cv::Point2d(box.x + box.width / 2, box.y + box.height / 2);
}

void translateOverlay(Overlay& o, const cv::Point2d& delta) {
  mapPoints(o, [&](const cv::Point2d& p) { return p + delta; });
  syncRects(o);
}

void scaleOverlay(Overlay& o, const cv::Point2d& centre, double factor) {
  if (!(factor > 0)) return;
  mapPoints(o, [&](const cv::Point2d& p) { return centre + (p - centre) * factor; });
  if (auto* c = std::get_if<OutlineOverlay>(&o.content)) c->radius_px *= factor;
  if (auto* t = std::get_if<TextOverlay>(&o.content)) t->size_px *= factor;
  if (auto* h = std::get_if<HudOverlay>(&o.content)) h->scale *= factor;
  if (auto* m = std::get_if<Model3dOverlay>(&o.content)) m->scale *= factor;
  syncRects(o);
}

void rotateOverlay(Overlay& o, const cv::Point2d& centre, double degrees) {
  mapPoints(o, [&](const cv::Point2d& p) { return rotated(p, centre, degrees); });
  // Image y is down: a clockwise turn on the screen is a turn about the plane's normal.
  if (auto* m = std::get_if<Model3dOverlay>(&o.content)) m->rotation_deg[1] -= degrees;
  syncRects(o);
}

void moveOverlayPoint(Overlay& o, size_t index, const cv::Point2d& target) {
  if (auto* c = std::get_if<OutlineOverlay>(&o.content);
      c && c->shape == OutlineShape::kCircle && index == 1) {
    c->radius_px = std::max(1.0, cv::norm(target - c->center));
    return;
  }
  size_t i = 0;
  mapPoints(o, [&](const cv::Point2d& p) { return i++ == index ? target : p; });
  syncRects(o);
}

int insertStep(Lesson& l, int after) {
  LessonStep s;
  s.id = freshId(l, IdKind::kStep, "step");
  s.title = "Step " + std::to_string(l.steps.size() + 1);
  s.advance.push_back(KeyTrigger{"space"});
  const int at = std::clamp(after + 1, 0, static_cast<int>(l.steps.size()));
  l.steps.insert(l.steps.begin() + at, std::move(s));
  return at;
}

void removeStep(Lesson& l, int index) {
  if (l.steps.size() <= 1 || index < 0 || index >= static_cast<int>(l.steps.size())) return;
  l.steps.erase(l.steps.begin() + index);
}

void moveStep(Lesson& l, int from, int to) {
  const int n = static_cast<int>(l.steps.size());
  if (from < 0 || from >= n || to < 0 || to >= n || from == to) return;
  LessonStep s = std::move(l.steps[from]);
  l.steps.erase(l.steps.begin() + from);
  l.steps.insert(l.steps.begin() + to, std::move(s));
}

void removeAnchor(Lesson& l, const std::string& id) {
  std::erase_if(l.anchors, [&](const AnchorSpec& a) { return a.id == id; });
  const auto detach = [&](std::vector<Overlay>& list) {
    for (Overlay& o : list)
      if (o.anchor == id) o.anchor.clear();
  };
  detach(l.overlays);
  for (LessonStep& s : l.steps) detach(s.overlays);
  for (LessonTarget& t : l.targets)
    if (t.anchor == id) t.anchor.clear();
}

std::string addInstrument(Lesson& l, Hand hand) {
  const std::string name = hand == Hand::kLeft ? "left" : "right";
  const std::string id = hasId(l.instruments, name) ? freshId(l, IdKind::kInstrument, name) : name;
  Instrument i;
  i.id = id;
  i.hand = hand;
  l.instruments.push_back(std::move(i));
  return id;
}

namespace {

bool overlayUses(const Overlay& o, const std::string& id) {
  if (const auto* t = std::get_if<TipTrailOverlay>(&o.content)) return t->tool == id;
  if (const auto* m = std::get_if<Model3dOverlay>(&o.content)) return m->tool == id;
  if (const auto* h = std::get_if<HudOverlay>(&o.content))
    return std::find(h->tools.begin(), h->tools.end(), id) != h->tools.end();
  return false;
}

bool triggerUses(const Trigger& t, const std::string& id) {
  if (const auto* tip = std::get_if<TipInTargetTrigger>(&t)) return tip->tool == id;
  if (const auto* m = std::get_if<MetricTrigger>(&t)) return m->tool == id;
  return false;
}

}  // namespace

std::vector<std::string> instrumentUsers(const Lesson& l, const std::string& id) {
  std::vector<std::string> users;
  for (const Overlay& o : l.overlays)
    if (overlayUses(o, id)) users.push_back("overlay \"" + o.id + "\"");
  for (const LessonStep& s : l.steps) {
    for (const Overlay& o : s.overlays)
      if (overlayUses(o, id)) users.push_back("overlay \"" + o.id + "\"");
    for (const Trigger& t : s.advance)
      if (triggerUses(t, id)) users.push_back("step \"" + s.id + "\"'s trigger");
  }
  return users;
}

void removeInstrument(Lesson& l, const std::string& id) {
  std::erase_if(l.instruments, [&](const Instrument& i) { return i.id == id; });
}

std::string importMedia(const fs::path& lesson_dir, const fs::path& file,
                        const std::string& subfolder) {
  std::error_code ec;
  const fs::path dir = fs::canonical(lesson_dir, ec);
  const fs::path source = fs::canonical(file, ec);
  if (ec || !fs::is_regular_file(source)) throw Error("cannot add " + file.string() + ": no such file");
  const fs::path inside = source.lexically_relative(dir);
  if (!inside.empty() && *inside.begin() != "..") return inside.generic_string();
  fs::path target = fs::path(subfolder) / source.filename();
  for (int n = 2; fs::exists(dir / target); ++n)
    target = fs::path(subfolder) /
             (source.stem().string() + "-" + std::to_string(n) + source.extension().string());
  fs::create_directories(dir / subfolder, ec);
  fs::copy_file(source, dir / target, ec);
  if (ec)
    throw Error("cannot copy " + source.string() + " into the lesson (" + ec.message() + ")");
  return target.generic_string();
}

}  // namespace lapar
