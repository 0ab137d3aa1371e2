// gltf_contact_sheet: renders every model of the shared glTF conformance set (its index.json)
// with lapar's loader and ModelRenderer on the current GL driver (llvmpipe here), each with an
// auto-framed camera, and writes contact sheets: per model our render beside the set's
// reference picture (a screenshot, or the Asset Generator's expected image; first frame of an
// animated GIF) and its name, or why it was refused. One sheet per set, JPEG.
//   gltf_contact_sheet [--root ../shared/data/gltf-samples] [--output docs/gltf_contact_sheet]
//                      [--cell 150] [--quality 80]
// writes OUTPUT_samples.jpg (glTF-Sample-Models, one file per model) and OUTPUT_generator.jpg
// (glTF-Asset-Generator, every model). Framing: the posed model's bounds (skins applied) at
// t = 0 of its first animation, seen from the front (Asset Generator: as its manifests' cameras,
// on +z) or a three-quarter view from above (sample models), 4x supersampled.
//   gltf_contact_sheet --model FILE --png OUT.png [--size 640] [--time S] [--view YAW,PITCH]
//                      [--look X,Y,Z,R]
// renders one model the same way (--look: frame a sphere, model units, instead of the bounds).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "render/gl/gl_context.h"
#include "render/gl/gl_objects.h"
#include "render/models/gltf_model.h"
#include "render/models/gltf_pose.h"
#include "render/models/model_renderer.h"

namespace {

using lapar::ModelAsset;

struct Bounds {
  cv::Vec3d lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
  void add(const cv::Vec3d& p) {
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  }
  bool empty() const { return lo[0] > hi[0]; }
};

cv::Vec3d apply(const cv::Matx44f& m, const cv::Vec3f& p) {
  const cv::Vec4f q = m * cv::Vec4f(p[0], p[1], p[2], 1);
  return {q[0], q[1], q[2]};
}

// Bounds of the posed model in model space, skinned vertices where a mesh has a skin.
Bounds posedBounds(const ModelAsset& m, const lapar::ModelPose& pose) {
  Bounds b;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const lapar::ModelNode& node = m.nodes[n];
    if (node.mesh < 0) continue;
    std::vector<cv::Matx44f> joints;
    if (node.skin >= 0) joints = lapar::jointMatrices(m, pose, node.skin, static_cast<int>(n));
    for (const lapar::ModelPrimitive& p : m.meshes[node.mesh].primitives) {
      const bool skinned = !joints.empty() && p.joints.size() == p.positions.size() &&
                           p.weights.size() == p.positions.size();
      const size_t step = std::max<size_t>(1, p.positions.size() / 20000);
      for (size_t v = 0; v < p.positions.size(); v += step) {
        cv::Vec3f q = p.positions[v];
        if (skinned) {
          cv::Matx44f s = cv::Matx44f::zeros();
          for (int k = 0; k < 4; ++k) {
            const int j = p.joints[v][k];
            if (j >= 0 && j < static_cast<int>(joints.size())) s += joints[j] * p.weights[v][k];
          }
          const cv::Vec3d w = apply(s, q);
          q = cv::Vec3f(static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2]));
        }
        b.add(apply(pose.world[n], q));
      }
    }
  }
  return b;
}

cv::Matx44d rotation(double yaw_deg, double pitch_deg) {
  const double a = yaw_deg * CV_PI / 180, b = pitch_deg * CV_PI / 180;
  const cv::Matx44d yaw(std::cos(a), 0, std::sin(a), 0, 0, 1, 0, 0, -std::sin(a), 0, std::cos(a), 0,
                        0, 0, 0, 1);
  const cv::Matx44d pitch(1, 0, 0, 0, 0, std::cos(b), -std::sin(b), 0, 0, std::sin(b), std::cos(b), 0,
                          0, 0, 0, 1);
  return pitch * yaw;
}

struct View {
  double yaw_deg = -30, pitch_deg = 20;
  double time_s = 0;
  std::optional<cv::Vec4d> look;  // centre x, y, z and radius (model units) instead of the bounds
};

// Renders `m` framed in a size x size image, composited over a grey gradient; BGR.
cv::Mat renderFramed(const ModelAsset& m, int size, const View& v, lapar::ModelRenderer& renderer) {
  const int animation = m.animations.empty() ? -1 : 0;
  const lapar::ModelPose pose = lapar::poseModel(m, animation, v.time_s);
  Bounds b = posedBounds(m, pose);
  if (v.look) {
    const cv::Vec3d c((*v.look)[0], (*v.look)[1], (*v.look)[2]);
    const double r = (*v.look)[3] / std::sqrt(3.0);
    b = Bounds();
    b.add(c - cv::Vec3d(r, r, r));
    b.add(c + cv::Vec3d(r, r, r));
  }
  const int s = size * 4;
  cv::Mat background(s, s, CV_8UC3);
  for (int y = 0; y < s; ++y) background.row(y).setTo(cv::Scalar::all(96 - 40.0 * y / s));
  if (b.empty()) {
    cv::Mat small;
    cv::resize(background, small, {size, size}, 0, 0, cv::INTER_AREA);
    return small;
  }
  const cv::Vec3d centre = 0.5 * (b.lo + b.hi);
  const double radius = std::max(0.5 * cv::norm(b.hi - b.lo), 1e-6);
  const double fov_deg = 40;
  const double distance = radius / std::sin(0.5 * fov_deg * CV_PI / 180) * 1.05;
  // glTF (y up, looking along -z) to OpenCV's camera frame (y down, z forward).
  const cv::Matx44d flip(1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1);
  const cv::Matx44d back(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, distance, 0, 0, 0, 1);
  const cv::Matx44d to_centre(1, 0, 0, -centre[0], 0, 1, 0, -centre[1], 0, 0, 1, -centre[2], 0, 0, 0, 1);
  const cv::Matx44d view = back * flip * rotation(v.yaw_deg, v.pitch_deg) * to_centre;

  lapar::ModelCamera camera;
  camera.image_size = {s, s};
  camera.camera_matrix = lapar::intrinsicsFromFov(camera.image_size, fov_deg);
  camera.near_z = std::max(distance - 1.5 * radius, distance * 0.01);
  camera.far_z = distance + 1.5 * radius;
  lapar::gl::Texture color = lapar::gl::Texture::create2D(GL_RGBA8, s, s);
  lapar::gl::Framebuffer fbo = lapar::gl::Framebuffer::createWithColor(color);
  lapar::gl::Renderbuffer depth = lapar::gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, s, s);
  fbo.attachDepth(depth);
  fbo.bind();
  glViewport(0, 0, s, s);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  lapar::GpuModel gpu(std::make_shared<const ModelAsset>(m));
  renderer.draw(gpu, pose, cv::Matx44f(view), camera);
  cv::Mat rgba(s, s, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, s, s, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  // Premultiplied over the background.
  cv::Mat out(s, s, CV_8UC3);
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      const cv::Vec4b c = rgba.at<cv::Vec4b>(y, x);
      const cv::Vec3b g = background.at<cv::Vec3b>(y, x);
      const int k = 255 - c[3];
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(std::min(255, c[2] + g[0] * k / 255)),
                                          static_cast<uchar>(std::min(255, c[1] + g[1] * k / 255)),
                                          static_cast<uchar>(std::min(255, c[0] + g[2] * k / 255)));
    }
  cv::Mat small;
  cv::resize(out, small, {size, size}, 0, 0, cv::INTER_AREA);
  return small;
}

// A picture fitted into size x size (aspect kept) on dark grey.
cv::Mat fitted(const cv::Mat& bgr, int size) {
  cv::Mat cell(size, size, CV_8UC3, cv::Scalar::all(40));
  if (bgr.empty()) return cell;
  cv::Mat in = bgr;
  if (in.channels() == 4) cv::cvtColor(in, in, cv::COLOR_BGRA2BGR);
  else if (in.channels() == 1) cv::cvtColor(in, in, cv::COLOR_GRAY2BGR);
  if (in.depth() != CV_8U) in.convertTo(in, CV_8U);
  const double k = std::min(static_cast<double>(size) / in.cols, static_cast<double>(size) / in.rows);
  const cv::Size fit(std::max(1, static_cast<int>(in.cols * k)), std::max(1, static_cast<int>(in.rows * k)));
  cv::Mat resized;
  cv::resize(in, resized, fit, 0, 0, cv::INTER_AREA);
  resized.copyTo(cell(cv::Rect((size - fit.width) / 2, (size - fit.height) / 2, fit.width, fit.height)));
  return cell;
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale, cv::Scalar color,
           int max_width) {
  std::string t = text;
  int baseline = 0;
  while (t.size() > 4 &&
         cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width > max_width)
    t = t.substr(0, t.size() - 4) + "..";
  cv::putText(img, t, at, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

void centred(cv::Mat& img, const std::string& text, cv::Rect box, double scale, cv::Scalar color) {
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  label(img, text, {box.x + std::max(2, (box.width - ts.width) / 2), box.y + box.height / 2}, scale,
        color, box.width - 4);
}

struct Entry {
  std::string name, path, expected_image;
  bool front = false;
};

struct SheetStats {
  int models = 0, drawn = 0, refused = 0, references = 0;
  double ms = 0;
};

SheetStats writeSheet(const std::string& root, const std::vector<Entry>& entries, int cell,
                      int columns, const std::string& title, const std::string& out_path,
                      int quality, lapar::ModelRenderer& renderer) {
  SheetStats stats;
  const int label_h = std::max(14, cell / 9), pad = 6, header = 28;
  const int cw = 2 * cell + pad, ch = cell + label_h + pad;
  const int rows = (static_cast<int>(entries.size()) + columns - 1) / columns;
  cv::Mat sheet(header + rows * ch + pad, pad + columns * cw, CV_8UC3, cv::Scalar::all(18));
  label(sheet, title, {pad, 20}, 0.55, cv::Scalar::all(235), sheet.cols - 2 * pad);
  const double text_scale = std::max(0.3, cell / 400.0);
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    const cv::Point o(pad + col * cw, header + row * ch);
    cv::Mat ours(cell, cell, CV_8UC3, cv::Scalar::all(40));
    std::string status;
    ++stats.models;
    const auto start = std::chrono::steady_clock::now();
    try {
      const ModelAsset m = lapar::loadModel(root + "/" + e.path);
      View view;
      if (e.front) view.yaw_deg = view.pitch_deg = 0;
      ours = renderFramed(m, cell, view, renderer);
      ++stats.drawn;
    } catch (const lapar::Error& err) {
      ++stats.refused;
      status = err.what();
      const size_t colon = status.find(": ");
      centred(ours, "refused", {0, cell / 2 - 16, cell, 20}, text_scale, cv::Scalar(80, 80, 255));
      std::printf("refused %s: %s\n", e.path.c_str(), status.c_str());
      if (colon != std::string::npos) status = status.substr(colon + 2);
      label(ours, status, {3, cell / 2 + 14}, text_scale * 0.8, cv::Scalar(160, 160, 255), cell - 6);
    }
    stats.ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    cv::Mat ref;
    if (!e.expected_image.empty()) {
      try {
        ref = lapar::readImage(root + "/" + e.expected_image);
        ++stats.references;
      } catch (const lapar::Error&) {
      }
    }
    cv::Mat ref_cell = fitted(ref, cell);
    if (ref.empty()) centred(ref_cell, "no reference", {0, cell / 2 - 8, cell, 20}, text_scale, cv::Scalar::all(150));
    ours.copyTo(sheet(cv::Rect(o.x, o.y, cell, cell)));
    ref_cell.copyTo(sheet(cv::Rect(o.x + cell, o.y, cell, cell)));
    label(sheet, e.name, {o.x + 2, o.y + cell + label_h - 4}, text_scale, cv::Scalar::all(225), cw - pad);
  }
  if (!cv::imwrite(out_path, sheet, {cv::IMWRITE_JPEG_QUALITY, quality}))
    std::fprintf(stderr, "%s: cannot write\n", out_path.c_str());
  return stats;
}

}  // namespace

int main(int argc, char** argv) {
  std::string root = "../shared/data/gltf-samples", output = "docs/gltf_contact_sheet";
  int cell = 150, quality = 80, size = 640;
  std::string single, png;
  View view;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    double x = 0, y = 0, z = 0, r = 0;
    if (a == "--model" && i + 1 < argc) { single = argv[++i]; continue; }
    if (a == "--png" && i + 1 < argc) { png = argv[++i]; continue; }
    if (a == "--size" && i + 1 < argc) { size = std::max(16, std::atoi(argv[++i])); continue; }
    if (a == "--time" && i + 1 < argc) { view.time_s = std::atof(argv[++i]); continue; }
    if (a == "--view" && i + 1 < argc && std::sscanf(argv[++i], "%lf,%lf", &x, &y) == 2) {
      view.yaw_deg = x, view.pitch_deg = y;
      continue;
    }
    if (a == "--look" && i + 1 < argc && std::sscanf(argv[++i], "%lf,%lf,%lf,%lf", &x, &y, &z, &r) == 4) {
      view.look = cv::Vec4d(x, y, z, r);
      continue;
    }
    if (a == "--root" && i + 1 < argc) root = argv[++i];
    else if (a == "--output" && i + 1 < argc) output = argv[++i];
    else if (a == "--cell" && i + 1 < argc) cell = std::max(48, std::atoi(argv[++i]));
    else if (a == "--quality" && i + 1 < argc) quality = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: gltf_contact_sheet [--root DIR] [--output PREFIX] [--cell PX] [--quality Q]\n"
                           "       gltf_contact_sheet --model FILE --png OUT [--size PX] [--time S] [--view YAW,PITCH] [--look X,Y,Z,R]\n");
      return 2;
    }
  }
  if (!single.empty()) {
    if (png.empty()) { std::fprintf(stderr, "--model needs --png\n"); return 2; }
    std::unique_ptr<lapar::GlContext> context = lapar::createHeadlessContext();
    lapar::ModelRenderer renderer;
    try {
      const cv::Mat out = renderFramed(lapar::loadModel(single), size, view, renderer);
      if (!cv::imwrite(png, out)) { std::fprintf(stderr, "%s: cannot write\n", png.c_str()); return 1; }
    } catch (const lapar::Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
    return 0;
  }
  std::ifstream in(root + "/index.json");
  if (!in) { std::fprintf(stderr, "%s/index.json: cannot open\n", root.c_str()); return 1; }
  const nlohmann::json index = nlohmann::json::parse(in);
  std::vector<Entry> samples, generator;
  std::map<std::string, bool> seen;
  for (const auto& j : index) {
    const std::string set = j["set"];
    Entry e;
    e.name = j.value("model", std::string());
    e.path = j["path"];
    if (j.contains("expected_image") && j["expected_image"].is_string()) e.expected_image = j["expected_image"];
    if (set == "glTF-Sample-Models") {
      if (seen[e.name]) continue;  // one form per model (the others are the same model)
      seen[e.name] = true;
      samples.push_back(e);
    } else if (set.rfind("glTF-Asset-Generator", 0) == 0) {
      e.front = true;
      if (set.find("Negative") != std::string::npos) e.name += " (negative)";
      generator.push_back(e);
    }
  }
  std::unique_ptr<lapar::GlContext> context = lapar::createHeadlessContext();
  std::printf("%s\n", context->description().c_str());
  lapar::ModelRenderer renderer;
  const SheetStats a = writeSheet(root, samples, cell, 6,
                                  "glTF-Sample-Models: lapar (left) | reference screenshot (right)",
                                  output + "_samples.jpg", quality, renderer);
  const SheetStats b = writeSheet(root, generator, std::max(48, cell * 2 / 3), 9,
                                  "glTF-Asset-Generator: lapar (left) | expected image (right)",
                                  output + "_generator.jpg", quality, renderer);
  std::printf("\n| sheet | models | drawn | refused | with reference | ms per model (load + draw) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  std::printf("| %s_samples.jpg | %d | %d | %d | %d | %.0f |\n", output.c_str(), a.models, a.drawn,
              a.refused, a.references, a.ms / std::max(1, a.models));
  std::printf("| %s_generator.jpg | %d | %d | %d | %d | %.0f |\n", output.c_str(), b.models, b.drawn,
              b.refused, b.references, b.ms / std::max(1, b.models));
  return 0;
}
