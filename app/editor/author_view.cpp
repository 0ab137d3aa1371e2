// AuthorView: the frame loop, the panels around the video, commands (save, quit, preview,
// screenshots) and the test probe. The video view and its tools are in author_canvas.cpp.
#include "app/editor/author_view.h"

// epoxy before anything that includes GL's own headers (GLFW, ImGui's back end).
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "app/editor/author_widgets.h"
#include "app/session/lesson_session.h"
#include "lesson/format/lesson_names.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "render/compositor/compositor.h"
#include "render/gl/glfw_window.h"
#include "tracking/motion/motion_types.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
namespace names = lesson_names;

constexpr float kLeftWidth = 300, kRightWidth = 340, kBottomHeight = 150, kToolbarHeight = 44;
// DejaVu Sans reads better than ImGui's bitmap font in screenshots; the bitmap font otherwise.
constexpr const char* kUiFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

bool colorField(const char* label, Color* c) {
  float v[4] = {c->r, c->g, c->b, c->a};
  if (!ImGui::ColorEdit4(label, v, ImGuiColorEditFlags_AlphaBar)) return false;
  *c = Color{v[0], v[1], v[2], v[3]};
  return true;
}

bool pointField(const char* label, cv::Point2d* p) {
  double v[2] = {p->x, p->y};
  if (!ImGui::InputScalarN(label, ImGuiDataType_Double, v, 2, nullptr, nullptr, "%.1f"))
    return false;
  *p = {v[0], v[1]};
  return true;
}

void applyStyle() {
  ImGui::StyleColorsDark();
  ImGuiStyle& s = ImGui::GetStyle();
  s.WindowRounding = 0;
  s.FrameRounding = 3;
  s.GrabRounding = 3;
  s.WindowBorderSize = 1;
  s.FramePadding = {6, 4};
  s.ItemSpacing = {8, 6};
  s.Colors[ImGuiCol_WindowBg] = {0.11f, 0.12f, 0.14f, 1};
  s.Colors[ImGuiCol_Header] = {0.20f, 0.36f, 0.52f, 1};
  s.Colors[ImGuiCol_Button] = {0.20f, 0.25f, 0.31f, 1};
  s.Colors[ImGuiCol_ButtonActive] = {0.16f, 0.50f, 0.72f, 1};
}

std::string overlayLabel(const Overlay& o, size_t index) {
  std::string label = typeName(o.content);
  if (!o.id.empty() && o.id[0] != '/') label += " \"" + o.id + "\"";
  if (!o.anchor.empty()) label += " on " + o.anchor;
  return label + "##o" + std::to_string(index);
}

// Lesson key names of the keys pressed this frame (the preview's input).
std::vector<std::string> pressedLessonKeys() {
  std::vector<std::string> keys;
  const auto check = [&](int glfw, const std::string& name) {
    if (ImGui::IsKeyPressed(glfw, false)) keys.push_back(name);
  };
  for (int k = GLFW_KEY_A; k <= GLFW_KEY_Z; ++k) check(k, std::string(1, static_cast<char>('a' + k - GLFW_KEY_A)));
  for (int k = GLFW_KEY_0; k <= GLFW_KEY_9; ++k) check(k, std::string(1, static_cast<char>('0' + k - GLFW_KEY_0)));
  for (int k = GLFW_KEY_F1; k <= GLFW_KEY_F11; ++k) check(k, "f" + std::to_string(k - GLFW_KEY_F1 + 1));
  const std::pair<int, const char*> named[] = {
      {GLFW_KEY_SPACE, "space"},   {GLFW_KEY_ENTER, "enter"},         {GLFW_KEY_TAB, "tab"},
      {GLFW_KEY_BACKSPACE, "backspace"}, {GLFW_KEY_LEFT, "left"},     {GLFW_KEY_RIGHT, "right"},
      {GLFW_KEY_UP, "up"},         {GLFW_KEY_DOWN, "down"},           {GLFW_KEY_PAGE_UP, "page_up"},
      {GLFW_KEY_PAGE_DOWN, "page_down"}, {GLFW_KEY_HOME, "home"},     {GLFW_KEY_END, "end"}};
  for (const auto& [k, name] : named) check(k, name);
  return keys;
}

// The overlay `index` of step `s` (-1: throughout) in a lesson being edited, and its content
// as a T.
auto overlayAt(int s, int index) {
  return [s, index](Lesson& l) -> Overlay& { return overlaysOf(l, s)[index]; };
}

template <typename T>
auto contentAt(int s, int index) {
  return [s, index](Lesson& l) -> T& { return std::get<T>(overlaysOf(l, s)[index].content); };
}

}  // namespace

AuthorView::AuthorView(GlfwWindow& window, LessonDocument document, AuthorVideo& video,
                       const AuthorOptions& options)
    : window_(window), doc_(std::move(document)), video_(video), options_(options) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed: no imgui.ini beside the user's files
  if (fs::exists(kUiFont)) io.Fonts->AddFontFromFileTTF(kUiFont, 15.0f);
  applyStyle();
  ImGui_ImplGlfw_InitForOpenGL(window_.handle(), true);  // chains GlfwWindow's callbacks
  ImGui_ImplOpenGL3_Init("#version 330");
  const cv::Size size = video_.size();
  CompositorOptions co;
  co.width = (size.width + 1) & ~1;
  co.height = (size.height + 1) & ~1;
  compositor_ = std::make_unique<Compositor>(co);
  if (doc_.lesson().steps.empty()) step_ = -1;
}

AuthorView::~AuthorView() {
  preview_.reset();
  compositor_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

void AuthorView::run() {
  while (!quit_) frame();
}

void AuthorView::frame() {
  if (!video_.playing() && !preview_) glfwWaitEventsTimeout(0.05);  // idle: no busy loop
  window_.pollEvents();  // ImGui sees the events through its chained callbacks
  if (window_.shouldClose()) {
    glfwSetWindowShouldClose(window_.handle(), GLFW_FALSE);
    requestQuit();
  }
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  widgets_.clear();
  shortcuts();
  video_.tick();
  composeVideo();
  menuBar();
  toolbar();
  stepsPanel();
  inspectorPanel();
  problemsPanel();
  canvas();
  modals();
  ImGui::Render();
  int w = 0, h = 0;
  window_.framebufferSize(&w, &h);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, w, h);
  glClearColor(0.08f, 0.08f, 0.09f, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (screenshot_pending_) screenshot();
  window_.swapBuffers();
  writeUiMap();
}

void AuthorView::shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  const bool typing = io.WantTextInput;
  if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) screenshot_pending_ = true;
  if (preview_) {
    if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) return stopPreview();
    for (const std::string& k : pressedLessonKeys()) preview_keys_.push_back(k);
    return;
  }
  // While a field is being typed in, Ctrl+Z is the field's own undo.
  if (!typing && io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) io.KeyShift ? doc_.redo() : doc_.undo();
  if (!typing && io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) doc_.redo();
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) requestSave();
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) requestQuit();
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) want_open_ = true;
  if (typing || io.KeyCtrl) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) video_.play(!video_.playing());
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) video_.step(1);
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) video_.step(-1);
  if (ImGui::IsKeyPressed(GLFW_KEY_ENTER, false)) finishDraft();
  if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) {
    draft_.clear();
    tool_ = AuthorTool::kSelect;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_DELETE, false) && selectedOverlay()) {
    const int step = step_, index = overlay_;
    doc_.edit("Delete overlay", [&](Lesson& l) {
      auto& list = overlaysOf(l, step);
      list.erase(list.begin() + index);
    });
    overlay_ = -1;
  }
}

// ---- panels ----

void AuthorView::menuBar() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open...", "Ctrl+O")) want_open_ = true;
    if (ImGui::MenuItem("Save", "Ctrl+S")) requestSave();
    if (ImGui::MenuItem("Screenshot", "F12")) screenshot_pending_ = true;
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) requestQuit();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo = "Undo " + doc_.undoName(), redo = "Redo " + doc_.redoName();
    if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, doc_.canUndo())) doc_.undo();
    if (ImGui::MenuItem(redo.c_str(), "Ctrl+Y", false, doc_.canRedo())) doc_.redo();
    ImGui::EndMenu();
  }
  const std::string title = doc_.lesson().title + (doc_.dirty() ? "  (unsaved changes)" : "  (saved)");
  ImGui::SameLine(ImGui::GetWindowWidth() / 2 - ImGui::CalcTextSize(title.c_str()).x / 2);
  ImGui::TextUnformatted(title.c_str());
  if (!status_.empty()) {
    ImGui::SameLine(ImGui::GetWindowWidth() - ImGui::CalcTextSize(status_.c_str()).x - 16);
    ImGui::TextColored(status_error_ ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.6f, 0.9f, 0.6f, 1),
                       "%s", status_.c_str());
  }
  ImGui::EndMainMenuBar();
}

void AuthorView::toolbar() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const float top = ImGui::GetFrameHeight();
  ImGui::SetNextWindowPos({vp->Pos.x, vp->Pos.y + top});
  ImGui::SetNextWindowSize({vp->Size.x, kToolbarHeight});
  ImGui::Begin("##toolbar", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings);
  if (ImGui::Button("Save")) requestSave();
  track("save");
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc_.canUndo());
  if (ImGui::Button("Undo")) doc_.undo();
  track("undo");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc_.canRedo());
  if (ImGui::Button("Redo")) doc_.redo();
  track("redo");
  ImGui::EndDisabled();
  ImGui::SameLine(0, 24);
  if (ImGui::Button(video_.playing() ? "Pause" : "Play")) video_.play(!video_.playing());
  track("play");
  if (!video_.live()) {
    ImGui::SameLine();
    float t = static_cast<float>(video_.frame().pts_us / 1e6);
    ImGui::SetNextItemWidth(220);
    if (ImGui::SliderFloat("##scrub", &t, 0, static_cast<float>(video_.durationUs() / 1e6), "%.2f s"))
      video_.seek(static_cast<int64_t>(t * 1e6));
    track("scrub");
  }
  ImGui::SameLine();
  if (ImGui::Button("Use frame as reference")) useFrameAsReference();
  track("reference");
  ImGui::SameLine(0, 24);
  const std::pair<AuthorTool, const char*> tools[] = {
      {AuthorTool::kSelect, "Select"},        {AuthorTool::kAnchorPoint, "Anchor point"},
      {AuthorTool::kAnchorRect, "Anchor rect"}, {AuthorTool::kAnchorPolygon, "Anchor polygon"},
      {AuthorTool::kPolyline, "Polyline"},    {AuthorTool::kPolygon, "Polygon"},
      {AuthorTool::kCircle, "Circle"},        {AuthorTool::kArrow, "Arrow"},
      {AuthorTool::kText, "Text"}};
  for (const auto& [tool, label] : tools) {
    const bool on = tool_ == tool;
    if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.16f, 0.50f, 0.72f, 1));
    if (ImGui::Button(label)) {
      tool_ = tool;
      draft_.clear();
    }
    if (on) ImGui::PopStyleColor();
    track(std::string("tool.") + label);
    ImGui::SameLine();
  }
  ImGui::SameLine(0, 16);
  if (ImGui::Button("Add media...")) add_media_ = true;
  track("add_media");
  ImGui::SameLine(0, 16);
  if (ImGui::Button(preview_ ? "Stop preview" : "Preview step")) preview_ ? stopPreview() : startPreview();
  track("preview");
  ImGui::End();
}

void AuthorView::stepsPanel() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const float top = ImGui::GetFrameHeight() + kToolbarHeight;
  ImGui::SetNextWindowPos({vp->Pos.x, vp->Pos.y + top});
  ImGui::SetNextWindowSize({kLeftWidth, vp->Size.y - top - kBottomHeight});
  ImGui::Begin("Lesson", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                      ImGuiWindowFlags_NoCollapse);
  field<std::string>(doc_, "Edit lesson title", [](Lesson& l) -> std::string& { return l.title; },
                     [](std::string& v) { return ImGui::InputText("Title", &v); });
  track("lesson.title");
  stepsSection();
  overlaysSection();
  anchorsPanel();
  instrumentsPanel();
  ImGui::End();
}

// The steps: select, add, remove and reorder.
void AuthorView::stepsSection() {
  section("Steps");
  const Lesson& l = doc_.lesson();
  if (ImGui::Selectable("Throughout the lesson", step_ == -1)) {
    step_ = -1;
    overlay_ = instrument_ = -1;
  }
  track("step.all");
  for (size_t i = 0; i < l.steps.size(); ++i) {
    const std::string label = std::to_string(i + 1) + ". " + l.steps[i].title + "##step" + std::to_string(i);
    if (ImGui::Selectable(label.c_str(), step_ == static_cast<int>(i))) {
      step_ = static_cast<int>(i);
      overlay_ = instrument_ = -1;
    }
    track("step." + std::to_string(i));
  }
  if (ImGui::Button("+ Step")) {
    int at = 0;
    doc_.edit("Add step", [&](Lesson& m) { at = insertStep(m, step_); });
    step_ = at;
    overlay_ = -1;
  }
  track("step.add");
  ImGui::SameLine();
  ImGui::BeginDisabled(step_ < 0 || l.steps.size() <= 1);
  if (ImGui::Button("Remove")) {
    const int s = step_;
    doc_.edit("Remove step", [&](Lesson& m) { removeStep(m, s); });
    step_ = std::min(step_, static_cast<int>(doc_.lesson().steps.size()) - 1);
    overlay_ = -1;
  }
  track("step.remove");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(step_ <= 0);
  if (ImGui::Button("Up")) {
    const int s = step_;
    doc_.edit("Move step up", [&](Lesson& m) { moveStep(m, s, s - 1); });
    --step_;
  }
  track("step.up");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(step_ < 0 || step_ + 1 >= static_cast<int>(l.steps.size()));
  if (ImGui::Button("Down")) {
    const int s = step_;
    doc_.edit("Move step down", [&](Lesson& m) { moveStep(m, s, s + 1); });
    ++step_;
  }
  track("step.down");
  ImGui::EndDisabled();
}

// The overlays of the selected step (or of the whole lesson), and a button that adds a HUD.
void AuthorView::overlaysSection() {
  section(step_ < 0 ? "Overlays throughout" : "Overlays of the step");
  const auto& list = overlaysOf(doc_.lesson(), step_);
  for (size_t i = 0; i < list.size(); ++i) {
    // Anchored content is drawn only where its anchor is found: say so rather than show nothing.
    std::string label = overlayLabel(list[i], i);
    if (!list[i].anchor.empty() && !mappingOf(list[i].anchor))
      label.insert(label.find("##"), "  (anchor not found here)");
    if (ImGui::Selectable(label.c_str(), overlay_ == static_cast<int>(i))) {
      overlay_ = static_cast<int>(i);
      instrument_ = -1;
    }
    track("overlay." + std::to_string(i));
  }
  if (list.empty()) ImGui::TextDisabled("None yet: draw one with the tools above.");
  if (ImGui::Button("+ HUD")) {
    Overlay hud;
    hud.content = HudOverlay{{HudWidget::kClock, HudWidget::kPath, HudWidget::kSpeed, HudWidget::kIdle},
                             {}, HudCorner::kTopLeft, std::nullopt, 1.0, 0.3};
    addOverlay(std::move(hud), "Add HUD");
  }
  track("overlay.add_hud");
}

void AuthorView::anchorsPanel() {
  section("Anchors");
  const Lesson& l = doc_.lesson();
  const SceneState& scene = tracking_.scene();
  for (size_t i = 0; i < l.anchors.size(); ++i) {
    const AnchorState* s = findAnchorState(scene, l.anchors[i].id);
    const std::string label = l.anchors[i].id + "  (" + (s ? toString(s->status) : "not tracked") +
                              ")##anchor" + std::to_string(i);
    if (ImGui::Selectable(label.c_str(), anchor_ == static_cast<int>(i))) anchor_ = static_cast<int>(i);
    track("anchor." + std::to_string(i));
  }
  if (l.anchors.empty()) ImGui::TextDisabled("None: mark one with an Anchor tool.");
  if (anchor_ >= 0 && anchor_ < static_cast<int>(l.anchors.size())) {
    const std::string id = l.anchors[anchor_].id;
    if (ImGui::Button("Remove anchor")) {
      doc_.edit("Remove anchor", [&](Lesson& m) { removeAnchor(m, id); });
      anchor_ = -1;
    }
    track("anchor.remove");
  }
  if (!tracking_.problem().empty()) ImGui::TextColored({1, 0.5f, 0.4f, 1}, "%s", tracking_.problem().c_str());
  std::vector<std::string> choices = {"(screen-fixed)"};
  for (const AnchorSpec& a : l.anchors) choices.push_back(a.id);
  size_t at = 0;
  for (size_t i = 1; i < choices.size(); ++i)
    if (choices[i] == attach_) at = i;
  ImGui::SetNextItemWidth(150);
  if (combo("New overlays on", &at, choices)) attach_ = at == 0 ? "" : choices[at];
  track("attach");
}

void AuthorView::inspectorPanel() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const float top = ImGui::GetFrameHeight() + kToolbarHeight;
  ImGui::SetNextWindowPos({vp->Pos.x + vp->Size.x - kRightWidth, vp->Pos.y + top});
  ImGui::SetNextWindowSize({kRightWidth, vp->Size.y - top - kBottomHeight});
  ImGui::Begin("Inspector", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                         ImGuiWindowFlags_NoCollapse);
  ImGui::PushItemWidth(-120);
  if (const Overlay* o = selectedOverlay()) {
    overlayInspector(*o);
  } else if (instrument_ >= 0 && instrument_ < static_cast<int>(doc_.lesson().instruments.size())) {
    instrumentInspector(instrument_);
  } else if (step_ >= 0 && step_ < static_cast<int>(doc_.lesson().steps.size())) {
    stepInspector(step_);
  } else {
    ImGui::TextWrapped("Select a step or an overlay to edit it. Overlays listed under "
                       "\"Throughout the lesson\" show in every step.");
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

void AuthorView::stepInspector(int s) {
  const auto step = [s](Lesson& l) -> LessonStep& { return l.steps[s]; };
  section("Step");
  field<std::string>(doc_, "Edit step id", [&](Lesson& l) -> std::string& { return step(l).id; },
                     [](std::string& v) { return ImGui::InputText("Id", &v); });
  track("step.id");
  field<std::string>(doc_, "Edit step title", [&](Lesson& l) -> std::string& { return step(l).title; },
                     [](std::string& v) { return ImGui::InputText("Title", &v); });
  track("step.title");
  field<std::string>(doc_, "Edit instructions",
                     [&](Lesson& l) -> std::string& { return step(l).instructions; },
                     [](std::string& v) {
                       return ImGui::InputTextMultiline("Instructions", &v, {0, 70});
                     });
  track("step.instructions");
  section("Advances on (any one)");
  for (size_t i = 0; i < doc_.lesson().steps[s].advance.size(); ++i) triggerEditor(s, i);
  if (ImGui::Button("+ Trigger"))
    doc_.edit("Add trigger", [&](Lesson& l) { step(l).advance.push_back(TimeTrigger{10}); });
  track("trigger.add");
  ImGui::Spacing();
  ImGui::TextDisabled("Preview plays the saved lesson from this step.");
}

void AuthorView::triggerEditor(int s, size_t i) {
  ImGui::PushID(static_cast<int>(i));
  const auto trig = [s, i](Lesson& l) -> Trigger& { return l.steps[s].advance[i]; };
  size_t type = doc_.lesson().steps[s].advance[i].index();
  ImGui::SetNextItemWidth(130);
  if (combo("##type", &type, names::kTriggerTypes)) {
    const auto& targets = doc_.lesson().targets;
    const Trigger made[] = {KeyTrigger{"space"}, TimeTrigger{10},
                            TipInTargetTrigger{targets.empty() ? "" : targets[0].id, "", 0},
                            MetricTrigger{"path_length", "dominant", MetricScope::kStep, 1000.0, {}},
                            AllOutOfViewTrigger{1}};
    doc_.edit("Change trigger", [&](Lesson& l) { trig(l) = made[type]; });
  }
  track("trigger." + std::to_string(i) + ".type");
  ImGui::SameLine();
  const Trigger& t = doc_.lesson().steps[s].advance[i];
  ImGui::SetNextItemWidth(110);
  if (std::holds_alternative<KeyTrigger>(t)) {
    const auto& keys = lessonKeyNames();
    size_t k = std::find(keys.begin(), keys.end(), std::get<KeyTrigger>(t).key) - keys.begin();
    if (k >= keys.size()) k = 0;
    if (combo("key", &k, keys))
      doc_.edit("Change key", [&](Lesson& l) { std::get<KeyTrigger>(trig(l)).key = keys[k]; });
  } else if (std::holds_alternative<TimeTrigger>(t)) {
    field<double>(doc_, "Change time", [&](Lesson& l) -> double& { return std::get<TimeTrigger>(trig(l)).after_s; },
                  [](double& v) { return ImGui::InputDouble("after s", &v, 0, 0, "%.2f"); });
  } else if (std::holds_alternative<TipInTargetTrigger>(t)) {
    std::vector<std::string> targets;
    for (const LessonTarget& target : doc_.lesson().targets) targets.push_back(target.id);
    if (targets.empty()) {
      ImGui::TextDisabled("no targets (lesson.json)");
    } else {
      const std::string& now = std::get<TipInTargetTrigger>(t).target;
      size_t k = std::find(targets.begin(), targets.end(), now) - targets.begin();
      if (k >= targets.size()) k = 0;
      if (combo("target", &k, targets))
        doc_.edit("Change target", [&](Lesson& l) { std::get<TipInTargetTrigger>(trig(l)).target = targets[k]; });
    }
  } else if (std::holds_alternative<MetricTrigger>(t)) {
    std::vector<std::string> metrics;
    for (const Metric m : allMetrics()) metrics.push_back(metricKey(m));
    metrics.push_back("bimanual_dexterity");
    const MetricTrigger& m = std::get<MetricTrigger>(t);
    size_t k = std::find(metrics.begin(), metrics.end(), m.metric) - metrics.begin();
    if (k >= metrics.size()) k = 0;
    if (combo("metric", &k, metrics))
      doc_.edit("Change metric", [&](Lesson& l) { std::get<MetricTrigger>(trig(l)).metric = metrics[k]; });
    ImGui::SetNextItemWidth(110);
    field<double>(doc_, "Change metric value",
                  [&](Lesson& l) -> double& {
                    MetricTrigger& mt = std::get<MetricTrigger>(trig(l));
                    return mt.at_least ? *mt.at_least : *mt.at_most;
                  },
                  [&](double& v) { return ImGui::InputDouble(m.at_least ? "at least" : "at most", &v, 0, 0, "%.2f"); });
  } else {
    field<double>(doc_, "Change hold", [&](Lesson& l) -> double& { return std::get<AllOutOfViewTrigger>(trig(l)).hold_s; },
                  [](double& v) { return ImGui::InputDouble("hold s", &v, 0, 0, "%.2f"); });
  }
  track("trigger." + std::to_string(i) + ".value");
  ImGui::SameLine();
  if (ImGui::SmallButton("x") && doc_.lesson().steps[s].advance.size() > 1)
    doc_.edit("Remove trigger", [&](Lesson& l) { l.steps[s].advance.erase(l.steps[s].advance.begin() + i); });
  ImGui::PopID();
}

void AuthorView::overlayInspector(const Overlay& shown) {
  const int s = step_, index = overlay_;
  section(("Overlay: " + typeName(shown.content)).c_str());
  overlayCommonFields(shown);
  ImGui::Separator();
  overlayContentFields(shown);
  ImGui::Spacing();
  if (ImGui::Button("Delete overlay")) {
    doc_.edit("Delete overlay", [&](Lesson& l) {
      auto& list = overlaysOf(l, s);
      list.erase(list.begin() + index);
    });
    overlay_ = -1;
  }
  track("overlay.delete");
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("Drag it on the view to move it; drag a yellow point to reshape it, the blue "
                     "square to scale it and the blue circle to turn it. Delete removes it.");
  ImGui::PopStyleColor();
}

// The fields every overlay has: id, anchor, timing and opacity.
void AuthorView::overlayCommonFields(const Overlay& shown) {
  const auto ov = overlayAt(step_, overlay_);
  std::string id = shown.id.empty() || shown.id[0] == '/' ? "" : shown.id;
  if (ImGui::InputText("Id", &id, ImGuiInputTextFlags_EnterReturnsTrue))
    doc_.edit("Rename overlay", [&](Lesson& l) { ov(l).id = id.empty() ? ov(l).json_path : id; });
  track("overlay.id");
  const bool anchorable = !std::holds_alternative<TargetOverlay>(shown.content) &&
                          !std::holds_alternative<TipTrailOverlay>(shown.content);
  if (anchorable) {
    std::vector<std::string> choices = {"(screen-fixed)"};
    for (const AnchorSpec& a : doc_.lesson().anchors) choices.push_back(a.id);
    size_t at = 0;
    for (size_t i = 1; i < choices.size(); ++i)
      if (choices[i] == shown.anchor) at = i;
    if (combo("Anchor", &at, choices))
      doc_.edit("Change anchor", [&](Lesson& l) { ov(l).anchor = at == 0 ? "" : choices[at]; });
    track("overlay.anchor");
  }
  field<double>(doc_, "Change timing", [&](Lesson& l) -> double& { return ov(l).show_from_s; },
                [](double& v) { return numberField("Show from s", &v); });
  bool until = shown.show_until_s.has_value();
  if (ImGui::Checkbox("Until", &until))
    doc_.edit("Change timing", [&](Lesson& l) {
      ov(l).show_until_s = until ? std::optional<double>(ov(l).show_from_s + 5) : std::nullopt;
    });
  if (until) {
    ImGui::SameLine();
    field<double>(doc_, "Change timing", [&](Lesson& l) -> double& { return *ov(l).show_until_s; },
                  [](double& v) { return numberField("s##until", &v); });
  }
  field<double>(doc_, "Change opacity", [&](Lesson& l) -> double& { return ov(l).opacity; },
                [](double& v) {
                  float f = static_cast<float>(v);
                  if (!ImGui::SliderFloat("Opacity", &f, 0, 1)) return false;
                  v = f;
                  return true;
                });
}

// The fields of the overlay's own kind.
void AuthorView::overlayContentFields(const Overlay& shown) {
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        [[maybe_unused]] const auto content = contentAt<T>(step_, overlay_);
        if constexpr (std::is_same_v<T, OutlineOverlay>) {
          outlineFields(c);
        } else if constexpr (std::is_same_v<T, TextOverlay>) {
          textFields(c);
        } else if constexpr (std::is_same_v<T, HudOverlay>) {
          hudFields(c);
        } else if constexpr (std::is_same_v<T, VideoOverlay> || std::is_same_v<T, ImageOverlay>) {
          ImGui::Text("File: %s", c.media.src.c_str());
          ImGui::TextDisabled(c.placement.rect ? "Placed by a rectangle" : "Placed by four corners");
          if constexpr (std::is_same_v<T, VideoOverlay>) {
            field<bool>(doc_, "Change loop", [&](Lesson& l) -> bool& { return content(l).loop; },
                        [](bool& v) { return ImGui::Checkbox("Loop", &v); });
            field<double>(doc_, "Change rate", [&](Lesson& l) -> double& { return content(l).rate; },
                          [](double& v) { return numberField("Rate", &v); });
          }
        } else if constexpr (std::is_same_v<T, Model3dOverlay>) {
          ImGui::Text("File: %s", c.media.src.c_str());
          field<cv::Point2d>(doc_, "Move model", [&](Lesson& l) -> cv::Point2d& { return content(l).at; },
                             [](cv::Point2d& v) { return pointField("At", &v); });
          field<double>(doc_, "Change model scale", [&](Lesson& l) -> double& { return content(l).scale; },
                        [](double& v) { return numberField("Scale", &v); });
        } else if constexpr (std::is_same_v<T, TipTrailOverlay>) {
          field<std::string>(doc_, "Change tool", [&](Lesson& l) -> std::string& { return content(l).tool; },
                             [](std::string& v) { return ImGui::InputText("Tool", &v); });
          field<Color>(doc_, "Change colour", [&](Lesson& l) -> Color& { return content(l).color; },
                       [](Color& v) { return colorField("Colour", &v); });
        } else if constexpr (std::is_same_v<T, TargetOverlay>) {
          field<std::string>(doc_, "Change target", [&](Lesson& l) -> std::string& { return content(l).target; },
                             [](std::string& v) { return ImGui::InputText("Target", &v); });
        }
      },
      shown.content);
}

void AuthorView::outlineFields(const OutlineOverlay& c) {
  const auto content = contentAt<OutlineOverlay>(step_, overlay_);
  ImGui::Text("Shape: %s", toString(c.shape).c_str());
  field<Color>(doc_, "Change colour", [&](Lesson& l) -> Color& { return content(l).color; },
               [](Color& v) { return colorField("Colour", &v); });
  field<double>(doc_, "Change width", [&](Lesson& l) -> double& { return content(l).width_px; },
                [](double& v) { return numberField("Width px", &v, "%.1f", 0.5); });
  field<double>(doc_, "Change dashes", [&](Lesson& l) -> double& { return content(l).dash_px; },
                [](double& v) { return numberField("Dash px", &v, "%.1f", 1); });
  field<double>(doc_, "Change dashes", [&](Lesson& l) -> double& { return content(l).gap_px; },
                [](double& v) { return numberField("Gap px", &v, "%.1f", 1); });
  size_t a = static_cast<size_t>(c.animation);
  if (combo("Animation", &a, names::kAnimations))
    doc_.edit("Change animation", [&](Lesson& l) { content(l).animation = static_cast<Animation>(a); });
  if (c.shape == OutlineShape::kCircle)
    field<double>(doc_, "Change radius", [&](Lesson& l) -> double& { return content(l).radius_px; },
                  [](double& v) { return numberField("Radius px", &v, "%.1f", 1); });
}

void AuthorView::textFields(const TextOverlay& c) {
  const auto content = contentAt<TextOverlay>(step_, overlay_);
  field<std::string>(doc_, "Edit text", [&](Lesson& l) -> std::string& { return content(l).text; },
                     [](std::string& v) { return ImGui::InputTextMultiline("Text", &v, {0, 60}); });
  track("overlay.text");
  field<double>(doc_, "Change size", [&](Lesson& l) -> double& { return content(l).size_px; },
                [](double& v) { return numberField("Size px", &v, "%.0f", 1); });
  field<Color>(doc_, "Change colour", [&](Lesson& l) -> Color& { return content(l).color; },
               [](Color& v) { return colorField("Colour", &v); });
  field<Color>(doc_, "Change background", [&](Lesson& l) -> Color& { return content(l).background; },
               [](Color& v) { return colorField("Background", &v); });
  field<double>(doc_, "Change padding", [&](Lesson& l) -> double& { return content(l).padding_px; },
                [](double& v) { return numberField("Padding px", &v, "%.0f", 1); });
  size_t a = static_cast<size_t>(c.align);
  if (combo("Align", &a, names::kAligns))
    doc_.edit("Change alignment", [&](Lesson& l) { content(l).align = static_cast<TextAlign>(a); });
}

void AuthorView::hudFields(const HudOverlay& c) {
  const auto content = contentAt<HudOverlay>(step_, overlay_);
  ImGui::TextUnformatted("Widgets");
  for (size_t w = 0; w < names::kHudWidgets.size(); ++w) {
    const auto widget = static_cast<HudWidget>(w);
    bool on = std::find(c.widgets.begin(), c.widgets.end(), widget) != c.widgets.end();
    if (ImGui::Checkbox(names::kHudWidgets[w].c_str(), &on))
      doc_.edit("Change HUD widgets", [&](Lesson& l) {
        auto& list = content(l).widgets;
        if (on) list.push_back(widget);
        else std::erase(list, widget);
      });
    track("hud." + names::kHudWidgets[w]);
    if (w % 2 == 0) ImGui::SameLine(150);
  }
  size_t corner = static_cast<size_t>(c.corner);
  if (combo("Corner", &corner, names::kCorners))
    doc_.edit("Change HUD corner", [&](Lesson& l) {
      content(l).corner = static_cast<HudCorner>(corner);
      content(l).at.reset();
    });
  track("hud.corner");
  field<double>(doc_, "Change HUD scale", [&](Lesson& l) -> double& { return content(l).scale; },
                [](double& v) { return numberField("Scale", &v); });
}

void AuthorView::problemsPanel() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos({vp->Pos.x, vp->Pos.y + vp->Size.y - kBottomHeight});
  ImGui::SetNextWindowSize({vp->Size.x, kBottomHeight});
  const auto& problems = doc_.problems();
  const std::string title = problems.empty() ? "Validation: no problems###problems"
                                             : "Validation: " + std::to_string(problems.size()) +
                                                   " problem(s), as lapar lesson check says them###problems";
  ImGui::Begin(title.c_str(), nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                           ImGuiWindowFlags_NoCollapse);
  if (problems.empty())
    ImGui::TextColored({0.55f, 0.85f, 0.55f, 1}, "ok: the lesson is valid and can be played");
  for (const LessonProblem& p : problems)
    ImGui::TextColored({1, 0.55f, 0.45f, 1}, "%s", p.toString().c_str());
  ImGui::End();
}

void AuthorView::modals() {
  if (want_quit_) ImGui::OpenPopup("Unsaved changes");
  if (confirm_save_) ImGui::OpenPopup("Save with problems?");
  if (add_media_) ImGui::OpenPopup("Add media");
  if (want_open_) {
    ImGui::OpenPopup("Open lesson");
    open_path_ = doc_.dir().string();
    open_problems_.clear();
  }
  want_quit_ = confirm_save_ = add_media_ = want_open_ = false;
  const ImVec2 centre = ImGui::GetMainViewport()->GetCenter();
  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, {0.5f, 0.5f});
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    widgets_["modal.unsaved"] = {0, 0, 0, 0};
    ImGui::TextUnformatted("The lesson has changes that are not saved.");
    if (ImGui::Button("Save and quit")) {
      save();
      if (!doc_.dirty()) quit_ = true;
      ImGui::CloseCurrentPopup();
    }
    track("modal.save");
    ImGui::SameLine();
    if (ImGui::Button("Quit without saving")) quit_ = true;
    track("modal.discard");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    track("modal.cancel");
    ImGui::EndPopup();
  }
  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, {0.5f, 0.5f});
  if (ImGui::BeginPopupModal("Save with problems?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    widgets_["modal.problems"] = {0, 0, 0, 0};
    ImGui::Text("lapar lesson check would report %zu problem(s) (listed below the view).",
                doc_.problems().size());
    ImGui::TextUnformatted("Saved as is, the lesson will not play until they are fixed.");
    if (ImGui::Button("Save anyway")) {
      save();
      ImGui::CloseCurrentPopup();
    }
    track("modal.save_anyway");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    track("modal.cancel");
    ImGui::EndPopup();
  }
  addMediaPopup();
  openPopup();
}

void AuthorView::openPopup() {
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Appearing, {0.5f, 0.5f});
  if (!ImGui::BeginPopupModal("Open lesson", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  widgets_["modal.open"] = {0, 0, 0, 0};
  ImGui::SetNextItemWidth(460);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  const bool enter = ImGui::InputText("Folder", &open_path_, ImGuiInputTextFlags_EnterReturnsTrue);
  track("open.path");
  if (doc_.dirty())
    ImGui::TextColored({1, 0.75f, 0.4f, 1}, "This lesson has unsaved changes: opening another drops them.");
  for (const std::string& p : open_problems_) ImGui::TextColored({1, 0.55f, 0.45f, 1}, "%s", p.c_str());
  if (ImGui::Button(doc_.dirty() ? "Open without saving" : "Open") || enter) openLesson(open_path_);
  track("open.open");
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  track("open.cancel");
  ImGui::EndPopup();
}

// Replaces the document; on failure the popup lists why (a broken lesson: its problems).
void AuthorView::openLesson(const fs::path& dir) {
  open_problems_.clear();
  try {
    LessonDocument next = LessonDocument::open(dir, defaultMediaProbe());
    if (preview_) stopPreview();
    doc_ = std::move(next);
  } catch (const LessonError& e) {
    for (const LessonProblem& p : e.problems()) open_problems_.push_back(p.toString());
    return;
  } catch (const Error& e) {
    open_problems_.push_back(e.what());
    return;
  }
  step_ = doc_.lesson().steps.empty() ? -1 : 0;
  overlay_ = anchor_ = -1;
  attach_.clear();
  draft_.clear();
  pictures_.clear();
  tool_ = AuthorTool::kSelect;
  window_.setTitle("lapar author: " + doc_.dir().string());
  status("Opened " + (doc_.dir() / kLessonFileName).string());
  ImGui::CloseCurrentPopup();  // called from inside the popup
}

void AuthorView::addMediaPopup() {
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Appearing, {0.5f, 0.5f});
  if (!ImGui::BeginPopupModal("Add media", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  widgets_["modal.media"] = {0, 0, 0, 0};
  ImGui::RadioButton("Image", &media_kind_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Video clip", &media_kind_, 1);
  ImGui::SameLine();
  ImGui::RadioButton("glTF model", &media_kind_, 2);
  ImGui::SetNextItemWidth(420);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  const bool enter = ImGui::InputText("File", &media_path_, ImGuiInputTextFlags_EnterReturnsTrue);
  track("media.path");
  ImGui::TextDisabled("A file outside the lesson folder is copied into it.");
  if (ImGui::Button("Add") || enter) {
    static const char* kFolders[] = {"images", "clips", "models"};
    try {
      const std::string src = importMedia(doc_.dir(), media_path_, kFolders[media_kind_]);
      const fs::path path = doc_.dir() / src;
      const cv::Size ref = doc_.lesson().referenceSize();
      const double w = ref.width / 4.0, h = w * 9 / 16;
      const cv::Rect2d rect(std::round(ref.width / 2.0 - w / 2), std::round(ref.height / 2.0 - h / 2),
                            std::round(w), std::round(h));
      Placement place;
      place.rect = rect;
      place.corners = {cv::Point2d(rect.x - 0.5, rect.y - 0.5), {rect.x + rect.width - 0.5, rect.y - 0.5},
                       {rect.x + rect.width - 0.5, rect.y + rect.height - 0.5},
                       {rect.x - 0.5, rect.y + rect.height - 0.5}};
      Overlay o;
      o.anchor = attach_;
      MediaFile media{src, path, {}, -1};
      if (media_kind_ == 0) o.content = ImageOverlay{media, place};
      else if (media_kind_ == 1) o.content = VideoOverlay{media, place};
      else o.content = Model3dOverlay{media, {ref.width / 2.0, ref.height / 2.0}};
      addOverlay(std::move(o), "Add " + std::string(kFolders[media_kind_]).substr(0, 5));
      ImGui::CloseCurrentPopup();
    } catch (const Error& e) {
      status(e.what(), true);
    }
  }
  track("media.add");
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

// ---- commands ----

void AuthorView::requestSave() {
  if (!doc_.problems().empty()) {
    confirm_save_ = true;
    return;
  }
  save();
}

namespace {

// LAPAR_AUTHOR_CRASH_IN_SAVE=half|synced|backup|replaced ends the process at that point of a
// save (fault injection for the tests that a crash never leaves a broken lesson).
SaveHook crashHook() {
  const char* at = std::getenv("LAPAR_AUTHOR_CRASH_IN_SAVE");
  if (!at) return {};
  const std::map<std::string, SaveStage> stages = {{"half", SaveStage::kTempHalfWritten},
                                                   {"synced", SaveStage::kTempSynced},
                                                   {"backup", SaveStage::kBackupKept},
                                                   {"replaced", SaveStage::kReplaced}};
  const auto it = stages.find(at);
  if (it == stages.end()) return {};
  const SaveStage stage = it->second;
  return [stage](SaveStage s) {
    if (s == stage) std::_Exit(86);
  };
}

}  // namespace

void AuthorView::save() {
  try {
    doc_.save(crashHook());
    status("Saved " + (doc_.dir() / kLessonFileName).string());
  } catch (const Error& e) {
    status(e.what(), true);
  }
}

void AuthorView::requestQuit() {
  if (doc_.dirty())
    want_quit_ = true;
  else
    quit_ = true;
}

void AuthorView::startPreview() {
  if (!doc_.problems().empty()) return status("Fix the problems below before previewing", true);
  if (doc_.dirty()) save();
  if (doc_.dirty()) return;
  try {
    preview_ = std::make_unique<LessonSession>(doc_.dir(), video_.size(), LessonOutputs{});
  } catch (const Error& e) {
    return status(e.what(), true);
  }
  preview_start_us_ = video_.frame().pts_us;
  preview_pts_ = -1;
  preview_step_ = std::max(step_, 0);
  preview_keys_.clear();
  video_.play(true);
  status("Preview from step " + std::to_string(preview_step_ + 1) + ": Esc stops it");
}

void AuthorView::stopPreview() {
  preview_.reset();
  video_.play(false);
  status("Preview stopped");
}

void AuthorView::useFrameAsReference() {
  const Frame& f = video_.frame();
  const std::string src = "reference_" + std::to_string(f.index) + ".png";
  try {
    writePng(doc_.dir() / src, f.image);
  } catch (const Error& e) {
    return status(e.what(), true);
  }
  const fs::path path = doc_.dir() / src;
  const cv::Size size(f.width(), f.height());
  doc_.edit("Use frame as reference", [&](Lesson& l) {
    l.reference_image.src = src;
    l.reference_image.path = path;
    l.reference_image.size = size;
  });
  status("Frame " + std::to_string(f.index) + " is the reference frame (" + src + ")");
}

void AuthorView::screenshot() {
  screenshot_pending_ = false;
  int w = 0, h = 0;
  window_.framebufferSize(&w, &h);
  cv::Mat rgba(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // GL's rows start at the bottom
  const fs::path dir = options_.screenshot_dir.empty() ? doc_.dir() : options_.screenshot_dir;
  const fs::path file = dir / ("editor-" + std::to_string(++screenshots_) + ".png");
  try {
    fs::create_directories(dir);
    writePng(file, bgr);
    status("Screenshot " + file.string());
  } catch (const std::exception& e) {
    status(e.what(), true);
  }
}

void AuthorView::status(const std::string& text, bool error) {
  status_ = text;
  status_error_ = error;
  std::fprintf(stderr, "author: %s\n", text.c_str());
}

void AuthorView::track(const std::string& name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  widgets_[name] = {a.x, a.y, b.x - a.x, b.y - a.y};
}

// What a scripted UI test needs to aim its clicks and to wait for the editor: the widgets'
// rectangles, the view's placement and the document's state. Written only when it changes,
// by rename so that a reader never sees half a file.
void AuthorView::writeUiMap() {
  if (options_.ui_map.empty()) return;
  nlohmann::json j;
  for (const auto& [name, r] : widgets_) j["widgets"][name] = {r[0], r[1], r[2], r[3]};
  j["view"] = {{"x", view_origin_.x}, {"y", view_origin_.y}, {"scale", view_scale_},
               {"frame", {video_.size().width, video_.size().height}},
               {"reference", {doc_.lesson().referenceSize().width, doc_.lesson().referenceSize().height}}};
  j["state"] = {{"revision", doc_.revision()},
                {"dirty", doc_.dirty()},
                {"problems", doc_.problems().size()},
                {"steps", doc_.lesson().steps.size()},
                {"step", step_},
                {"overlay", overlay_},
                {"tool", static_cast<int>(tool_)},
                {"playing", video_.playing()},
                {"pts_us", video_.frame().pts_us},
                {"preview", preview_ != nullptr},
                {"screenshots", screenshots_},
                {"anchors", doc_.lesson().anchors.size()},
                {"title", doc_.lesson().title},
                {"instruments", doc_.lesson().instruments.size()},
                {"instrument", instrument_},
                {"marker", {{"ok", marker_.ok}, {"message", marker_.message}}},
                {"dir", doc_.dir().string()},
                {"frame", ++frames_}};
  j["state"]["anchor_status"] = nlohmann::json::array();
  for (const AnchorState& a : tracking_.scene().anchors) j["state"]["anchor_status"].push_back(toString(a.status));
  const std::string text = j.dump();
  if (text == last_map_) return;
  last_map_ = text;
  const fs::path temp = options_.ui_map.string() + ".tmp";
  std::ofstream(temp) << text;
  fs::rename(temp, options_.ui_map);
}

const std::vector<Overlay>& AuthorView::selectedOverlays() {
  if (step_ >= static_cast<int>(doc_.lesson().steps.size())) step_ = -1;
  return overlaysOf(doc_.lesson(), step_);
}

const Overlay* AuthorView::selectedOverlay() {
  const std::vector<Overlay>& list = selectedOverlays();
  if (overlay_ < 0 || overlay_ >= static_cast<int>(list.size())) return nullptr;
  return &list[overlay_];
}

void AuthorView::addOverlay(Overlay overlay, const std::string& what) {
  const int s = step_;
  const std::string prefix = typeName(overlay.content);
  doc_.edit(what, [&](Lesson& l) {
    overlay.id = freshId(l, IdKind::kOverlay, prefix);
    overlaysOf(l, s).push_back(overlay);
  });
  overlay_ = static_cast<int>(overlaysOf(doc_.lesson(), s).size()) - 1;
  tool_ = AuthorTool::kSelect;
}

}  // namespace lapar
