#include "app/synth/synth_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <opencv2/core.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "media/message_text.h"

namespace lapar {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kScopeDistanceMm = 100.0;       // scope tip to the plate, along its axis
constexpr double kNearClipMm = 5.0;              // geometry closer than this is dropped
constexpr int kPlateTiles = 8;  // per side, when the plate must be cut up
constexpr double kShaftRadiusMm = 2.75;          // a 5.5 mm instrument
constexpr double kJawLengthMm = 14.0;
constexpr double kMaxJawAngleRad = 25.0 * kPi / 180.0;
const cv::Vec3d kScopeTrocarMm{0.0, 110.0, -260.0};

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

cv::Vec3d normalized(const cv::Vec3d& v) { return v * (1.0 / cv::norm(v)); }

// A smooth pseudo-random signal in [-1, 1]: three sinusoids with seeded frequencies and phases.
struct Wiggle {
  double freq[3], phase[3];
  double operator()(double t) const {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += std::sin(2 * kPi * freq[i] * t + phase[i]) / (i + 1);
    return s / (1.0 + 0.5 + 1.0 / 3.0);
  }
};

Wiggle makeWiggle(std::mt19937_64& rng, double f_lo, double f_hi) {
  std::uniform_real_distribution<double> freq(f_lo, f_hi), phase(0, 2 * kPi);
  Wiggle w{};
  for (int i = 0; i < 3; ++i) {
    w.freq[i] = freq(rng) * (1 + i * 0.7);
    w.phase[i] = phase(rng);
  }
  return w;
}

cv::Mat makeShadingStrip(cv::Vec3d base, double highlight, double rim) {
  // 64 rows across a cylinder: dark at the silhouette, a specular stripe off-centre.
  cv::Mat strip(64, 8, CV_8UC4);
  for (int y = 0; y < strip.rows; ++y) {
    const double s = (y + 0.5) / strip.rows;  // 0..1 across
    const double n = std::sqrt(std::max(0.0, 1 - std::pow(2 * s - 1, 2)));  // facing ratio
    const double spec = highlight * std::exp(-std::pow((s - 0.32) / 0.07, 2));
    for (int x = 0; x < strip.cols; ++x) {
      cv::Vec4b& px = strip.at<cv::Vec4b>(y, x);
      for (int c = 0; c < 3; ++c)
        px[c] = cv::saturate_cast<uchar>(base[c] * (0.35 + 0.65 * n) + spec + rim * (1 - n));
      px[3] = 255;
    }
  }
  return strip;
}

}  // namespace

CameraMotion parseCameraMotion(const std::string& name) {
  static const std::pair<const char*, CameraMotion> kNames[] = {
      {"pan", CameraMotion::kPan},   {"tilt", CameraMotion::kTilt},
      {"diagonal", CameraMotion::kDiagonal}, {"zoom", CameraMotion::kZoom},
      {"roll", CameraMotion::kRoll}, {"shake", CameraMotion::kShake},
      {"mixed", CameraMotion::kMixed}};
  for (const auto& [n, m] : kNames)
    if (name == n) return m;
  throw UsageError("unknown --motion '" + name +
                   "': expected pan, tilt, diagonal, zoom, roll, shake or mixed");
}

SynthScene::SynthScene(const SynthOptions& options, const PlateSpec& plate)
    : options_(options), plate_(plate) {
  if (options.width < 16 || options.height < 16 || options.width % 2 || options.height % 2)
    throw UsageError("synthetic scene size must be even and at least 16x16, got " +
                     sizeText(options.width, options.height));
  if (options.tools < 0 || options.tools > 2)
    throw UsageError("--tools must be 0, 1 or 2, got " + std::to_string(options.tools));
  if (!(options.seconds > 0)) throw UsageError("--seconds must be positive");
  const double f = (options.width / 2.0) / std::tan(options.hfov_deg * kPi / 360.0);
  // OpenCV pixel convention: the image centre is at ((w - 1) / 2, (h - 1) / 2).
  camera_matrix_ = {f, 0, (options.width - 1) / 2.0, 0, f, (options.height - 1) / 2.0, 0, 0, 1};
  if (options.distortion_k1 < 0) {
    // Barrel distortion pulls scene from beyond the frame's corners into view: find how far
    // (undistorted radius over distorted radius at a corner, by fixed-point iteration).
    const double xd = (options.width / 2.0) / f, yd = (options.height / 2.0) / f;
    const double rd = std::hypot(xd, yd);
    double ru = rd;
    for (int i = 0; i < 20; ++i) ru = rd / (1 + options.distortion_k1 * ru * ru);
    render_scale_ = 1.02 * ru / rd;
  }

  std::mt19937_64 rng(options.seed);
  // Eight wiggles: camera x, y, distance, roll, shake x/y/roll, and tool parameters after them.
  for (int i = 0; i < 4; ++i) {
    const Wiggle w = makeWiggle(rng, 0.04, 0.12);
    motion_params_.insert(motion_params_.end(), std::begin(w.freq), std::end(w.freq));
    motion_params_.insert(motion_params_.end(), std::begin(w.phase), std::end(w.phase));
  }
  for (int i = 0; i < 3; ++i) {
    const Wiggle w = makeWiggle(rng, 2.0, 5.0);
    motion_params_.insert(motion_params_.end(), std::begin(w.freq), std::end(w.freq));
    motion_params_.insert(motion_params_.end(), std::begin(w.phase), std::end(w.phase));
  }
  for (int i = 0; i < 8; ++i) {
    const Wiggle w = makeWiggle(rng, 0.08, 0.25);
    motion_params_.insert(motion_params_.end(), std::begin(w.freq), std::end(w.freq));
    motion_params_.insert(motion_params_.end(), std::begin(w.phase), std::end(w.phase));
  }

  plate_image_.key = "synth/plate";
  plate_image_.revision = 1;
  plate_image_.rgba = makePlateTexture(plate_, options.seed);
  shaft_image_.key = "synth/shaft";
  shaft_image_.revision = 1;
  shaft_image_.rgba = makeShadingStrip({30, 32, 36}, 150, 10);
  jaw_image_.key = "synth/jaw";
  jaw_image_.revision = 1;
  jaw_image_.rgba = makeShadingStrip({150, 152, 158}, 90, 0);
}

int64_t SynthScene::frameCount() const {
  return static_cast<int64_t>(std::llround(options_.seconds * options_.frame_rate.toDouble()));
}

double SynthScene::frameTime(int64_t frame) const {
  return static_cast<double>(frame) * options_.frame_rate.den / options_.frame_rate.num;
}

CameraPose SynthScene::cameraAt(double t) const {
  auto wiggle = [&](int i) {
    Wiggle w{};
    std::copy_n(motion_params_.begin() + i * 6, 3, w.freq);
    std::copy_n(motion_params_.begin() + i * 6 + 3, 3, w.phase);
    return w;
  };
  const double sweep = std::sin(2 * kPi * t / 8.0);
  double px = 0, py = 0, distance = kScopeDistanceMm, roll = 0, shake = 0.15;
  switch (options_.motion) {
    case CameraMotion::kPan: px = 45 * sweep; break;
    case CameraMotion::kTilt: py = 35 * sweep; break;
    case CameraMotion::kDiagonal: px = 40 * sweep; py = 30 * sweep; break;
    case CameraMotion::kZoom: distance += 35 * sweep; break;
    case CameraMotion::kRoll: roll = 35 * kPi / 180 * sweep; break;
    case CameraMotion::kShake: shake = 1.0; break;
    case CameraMotion::kMixed:
      px = 38 * wiggle(0)(t);
      py = 28 * wiggle(1)(t);
      distance += 25 * wiggle(2)(t);
      roll = 20 * kPi / 180 * wiggle(3)(t);
      shake = 0.4;
      break;
  }
  // Hand tremor: a few millimetres of high-frequency wobble, scaled per motion.
  px += 1.5 * shake * wiggle(4)(t);
  py += 1.5 * shake * wiggle(5)(t);
  roll += 0.6 * kPi / 180 * shake * wiggle(6)(t);

  // The scope pivots about its trocar: it looks from the trocar's side at the target point.
  const cv::Vec3d target(px, py, 0);
  const cv::Vec3d axis = normalized(target - kScopeTrocarMm);
  const cv::Vec3d center = target - distance * axis;
  const cv::Vec3d z = axis;
  cv::Vec3d x = normalized(cv::Vec3d(1, 0, 0) - z.dot(cv::Vec3d(1, 0, 0)) * z);
  cv::Vec3d y = z.cross(x);
  const double c = std::cos(roll), s = std::sin(roll);
  const cv::Vec3d xr = c * x + s * y, yr = -s * x + c * y;
  CameraPose pose;
  pose.rotation = {xr[0], xr[1], xr[2], yr[0], yr[1], yr[2], z[0], z[1], z[2]};
  pose.translation = -(pose.rotation * center);
  return pose;
}

ToolPose SynthScene::toolAt(int tool, double t) const {
  auto wiggle = [&](int i) {
    Wiggle w{};
    std::copy_n(motion_params_.begin() + (7 + i) * 6, 3, w.freq);
    std::copy_n(motion_params_.begin() + (7 + i) * 6 + 3, 3, w.phase);
    return w;
  };
  const double side = tool == 0 ? -1.0 : 1.0;
  ToolPose pose;
  pose.id = tool == 0 ? "left" : "right";
  pose.trocar_mm = {side * 170.0, 30.0, -150.0};
  const int w = tool * 4;
  cv::Vec3d tip(side * 22 + 30 * wiggle(w)(t), 25 * wiggle(w + 1)(t),
                -(3.0 + 8.0 * (0.5 + 0.5 * wiggle(w + 2)(t))));
  // Now and then the instrument is withdrawn out of view and brought back (about 2 s in 12 s).
  const double period = 12.0, phase = tool == 0 ? 5.0 : 9.5;
  const double local = std::fmod(t + period - phase, period);
  const double withdrawn = smoothstep(0.0, 0.6, local) * (1.0 - smoothstep(1.6, 2.2, local));
  tip += withdrawn * 0.75 * (pose.trocar_mm - tip);
  pose.tip_mm = tip;
  pose.jaw_open = std::clamp(0.5 + 0.7 * wiggle(w + 3)(t * 3.0), 0.0, 1.0);
  return pose;
}

SceneSample SynthScene::sample(double t_s) const {
  SceneSample sample;
  sample.t_s = t_s;
  sample.camera = cameraAt(t_s);
  for (int i = 0; i < options_.tools; ++i) sample.tools.push_back(toolAt(i, t_s));
  return sample;
}

cv::Matx33d SynthScene::plateMmToFrame(const CameraPose& camera) const {
  const cv::Matx33d& r = camera.rotation;
  const cv::Vec3d& t = camera.translation;
  const cv::Matx33d extrinsic(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1], r(2, 0), r(2, 1),
                              t[2]);
  return camera_matrix_ * extrinsic;
}

cv::Matx33d SynthScene::plateUvToFrame(const CameraPose& camera) const {
  const cv::Matx33d uv_to_mm(plate_.width_mm, 0, -plate_.width_mm / 2, 0, plate_.height_mm,
                             -plate_.height_mm / 2, 0, 0, 1);
  return plateMmToFrame(camera) * uv_to_mm;
}

cv::Matx33d SynthScene::plateToFrame(const CameraPose& camera) const {
  // Plate pixel (u, v) (centre of pixel at integers) -> world (X, Y, 0) -> image.
  const double s = plate_.mmPerPx();
  const cv::Matx33d plate_to_world(s, 0, 0.5 * s - plate_.width_mm / 2, 0, s,
                                   0.5 * s - plate_.height_mm / 2, 0, 0, 1);
  return normalizeHomography(plateMmToFrame(camera) * plate_to_world);
}

std::optional<cv::Point2d> SynthScene::project(const CameraPose& camera,
                                               const cv::Vec3d& world_mm) const {
  const cv::Vec3d c = camera.rotation * world_mm + camera.translation;
  if (c[2] < kNearClipMm) return std::nullopt;
  const cv::Vec3d p = camera_matrix_ * c;
  return cv::Point2d(p[0] / p[2], p[1] / p[2]);
}

cv::Point2f SynthScene::toRender(const cv::Point2d& p) const {
  const cv::Point2d c(camera_matrix_(0, 2), camera_matrix_(1, 2));
  return cv::Point2f(c + (p - c) * (1.0 / render_scale_));
}

cv::Point2d SynthScene::distort(const cv::Point2d& p) const {
  if (options_.distortion_k1 == 0) return p;
  const double f = camera_matrix_(0, 0), cx = camera_matrix_(0, 2), cy = camera_matrix_(1, 2);
  const double x = (p.x - cx) / f, y = (p.y - cy) / f;
  const double k = 1 + options_.distortion_k1 * (x * x + y * y);
  return {cx + f * x * k, cy + f * y * k};
}

FrameTruth SynthScene::truth(int64_t frame) const {
  const SceneSample s = sample(frameTime(frame));
  FrameTruth truth;
  truth.frame = frame;
  truth.t_s = s.t_s;
  truth.plate_to_frame = plateToFrame(s.camera);
  for (const ToolPose& tool : s.tools) {
    ToolTruth t;
    t.id = tool.id;
    if (auto p = project(s.camera, tool.tip_mm)) {
      t.tip_px = distort(*p);
      t.visible = t.tip_px.x >= -0.5 && t.tip_px.y >= -0.5 &&
                  t.tip_px.x <= options_.width - 0.5 && t.tip_px.y <= options_.height - 0.5;
    } else {
      t.tip_px = {std::nan(""), std::nan("")};
    }
    truth.tools.push_back(t);
  }
  return truth;
}

void SynthScene::addPlate(const CameraPose& camera, DrawList& list) const {
  const cv::Matx33d h = plateToFrame(camera);
  const double s = plate_.mmPerPx();
  const cv::Rect2f screen(-0.5f * options_.width, -0.5f * options_.height, 2.0f * options_.width,
                          2.0f * options_.height);
  // One quad when the whole plate is in front of the camera; else tiles, dropping those that
  // reach behind it (they are far outside the view).
  for (const int tiles : {1, kPlateTiles}) {
    const double tw = static_cast<double>(plate_.width_px) / tiles;
    const double th = static_cast<double>(plate_.height_px) / tiles;
    const size_t first = list.items.size();
    bool all_in_front = true;
    for (int ty = 0; ty < tiles; ++ty) {
      for (int tx = 0; tx < tiles; ++tx) {
        const cv::Point2d corners[4] = {{tx * tw - 0.5, ty * th - 0.5},
                                        {(tx + 1) * tw - 0.5, ty * th - 0.5},
                                        {(tx + 1) * tw - 0.5, (ty + 1) * th - 0.5},
                                        {tx * tw - 0.5, (ty + 1) * th - 0.5}};
        QuadItem quad;
        bool in_front = true;
        for (int i = 0; i < 4; ++i) {
          const cv::Vec3d world((corners[i].x + 0.5) * s - plate_.width_mm / 2,
                                (corners[i].y + 0.5) * s - plate_.height_mm / 2, 0);
          in_front = in_front && (camera.rotation * world + camera.translation)[2] > kNearClipMm;
          quad.corners[i] = toRender(applyHomography(h, corners[i]));
        }
        all_in_front = all_in_front && in_front;
        if (!in_front || (itemBounds(quad) & screen).area() <= 0) continue;
        quad.image = plate_image_;
        quad.antialias = tiles == 1;  // soft edges between tiles would show as seams
        quad.source_uv = cv::Rect2f(static_cast<float>(tx) / tiles, static_cast<float>(ty) / tiles,
                                    1.0f / tiles, 1.0f / tiles);
        list.items.push_back(std::move(quad));
      }
    }
    if (all_in_front || tiles != 1) return;
    list.items.resize(first);
  }
}

void SynthScene::addTool(const CameraPose& camera, const ToolPose& tool, DrawList& list) const {
  const cv::Vec3d center = camera.center();
  const cv::Vec3d axis = normalized(tool.trocar_mm - tool.tip_mm);  // tip -> trocar
  const cv::Vec3d neck = tool.tip_mm + kJawLengthMm * axis;
  // The shaft runs to the trocar, cut where it comes too close to the camera.
  const cv::Vec3d r3(camera.rotation(2, 0), camera.rotation(2, 1), camera.rotation(2, 2));
  const double neck_depth = r3.dot(neck) + camera.translation[2];
  double length = cv::norm(tool.trocar_mm - neck);
  if (r3.dot(axis) < 0) length = std::min(length, (kNearClipMm * 2 - neck_depth) / r3.dot(axis));
  if (length <= 0 || neck_depth < kNearClipMm) return;
  const cv::Vec3d far = neck + length * axis;
  auto side = [&](const cv::Vec3d& p) { return normalized(axis.cross(p - center)); };

  auto addQuad = [&](const ImageSource& image, const cv::Vec3d (&world)[4]) {
    QuadItem quad;
    for (int i = 0; i < 4; ++i) {
      auto p = project(camera, world[i]);
      if (!p) return;
      quad.corners[i] = toRender(*p);
    }
    quad.image = image;
    list.items.push_back(std::move(quad));
  };
  const cv::Vec3d n_far = side(far), n_neck = side(neck);
  const double r = kShaftRadiusMm;
  addQuad(shaft_image_, {far - r * n_far, neck - r * n_neck, neck + r * n_neck, far + r * n_far});

  const double angle = tool.jaw_open * kMaxJawAngleRad;
  for (const double sign : {-1.0, 1.0}) {
    const cv::Vec3d blade_tip =
        neck + kJawLengthMm * (-std::cos(angle) * axis + sign * std::sin(angle) * n_neck);
    // Texture x runs along the blade, y from its inner to its outer edge.
    addQuad(jaw_image_, {neck, blade_tip - sign * 0.4 * n_neck, blade_tip + sign * 0.5 * n_neck,
                         neck + sign * 0.9 * r * n_neck});
  }
}

DrawList SynthScene::drawList(const SceneSample& sample) const {
  DrawList list = plateDrawList(sample);
  DrawList tools = toolDrawList(sample);
  std::move(tools.items.begin(), tools.items.end(), std::back_inserter(list.items));
  return list;
}

DrawList SynthScene::plateDrawList(const SceneSample& sample) const {
  DrawList list;
  list.pts_us = static_cast<int64_t>(std::llround(sample.t_s * 1e6));
  addPlate(sample.camera, list);
  return list;
}

DrawList SynthScene::toolDrawList(const SceneSample& sample) const {
  DrawList list;
  list.pts_us = static_cast<int64_t>(std::llround(sample.t_s * 1e6));
  std::vector<const ToolPose*> order;
  for (const ToolPose& t : sample.tools) order.push_back(&t);
  auto depth = [&](const ToolPose* t) {
    return (sample.camera.rotation * t->tip_mm + sample.camera.translation)[2];
  };
  std::sort(order.begin(), order.end(),
            [&](const ToolPose* a, const ToolPose* b) { return depth(a) > depth(b); });
  for (const ToolPose* t : order) addTool(sample.camera, *t, list);
  return list;
}

std::vector<double> SynthScene::exposureTimes(int64_t frame) const {
  const double t = frameTime(frame);
  if (!options_.motion_blur || options_.shutter_s <= 0) return {t};
  const double t0 = t - options_.shutter_s / 2, t1 = t + options_.shutter_s / 2;
  const SceneSample a = sample(t0), b = sample(t1);
  // How far the image moves during the shutter: the plate's centre and every tip.
  const cv::Point2d centre(options_.width / 2.0, options_.height / 2.0);
  const cv::Matx33d frame_to_frame = plateToFrame(b.camera) * plateToFrame(a.camera).inv();
  double travel_px = cv::norm(applyHomography(frame_to_frame, centre) - centre);
  for (size_t i = 0; i < a.tools.size(); ++i) {
    auto pa = project(a.camera, a.tools[i].tip_mm), pb = project(b.camera, b.tools[i].tip_mm);
    if (pa && pb) travel_px = std::max(travel_px, cv::norm(*pa - *pb));
  }
  // One exposure per ~2.5 px of travel, at most four: each costs several full-frame passes.
  const int count = std::clamp(static_cast<int>(std::ceil(travel_px / 2.5)) + 1, 1, 4);
  if (count == 1) return {t};
  std::vector<double> times;
  for (int k = 0; k < count; ++k) times.push_back(t0 + (t1 - t0) * k / (count - 1));
  return times;
}

std::string truthCsvHeader(const std::vector<std::string>& tool_ids) {
  std::string header = "frame,t_s,h00,h01,h02,h10,h11,h12,h20,h21,h22";
  for (const auto& id : tool_ids) header += "," + id + "_x_px," + id + "_y_px," + id + "_visible";
  return header + "\n";
}

std::string truthCsvRow(const FrameTruth& truth) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%lld,%.6f", static_cast<long long>(truth.frame),
                truth.t_s);
  std::string row = buffer;
  for (int i = 0; i < 9; ++i) {
    std::snprintf(buffer, sizeof(buffer), ",%.10g", truth.plate_to_frame.val[i]);
    row += buffer;
  }
  for (const ToolTruth& tool : truth.tools) {
    if (std::isfinite(tool.tip_px.x)) {
      std::snprintf(buffer, sizeof(buffer), ",%.3f,%.3f,%d", tool.tip_px.x, tool.tip_px.y,
                    tool.visible ? 1 : 0);
      row += buffer;
    } else {
      row += ",,,0";
    }
  }
  return row + "\n";
}

}  // namespace lapar
