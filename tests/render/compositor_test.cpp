// Compositor GL tests on Mesa llvmpipe: exact pass-through of untouched video, projective
// quads against OpenCV's warpPerspective, lines, text, fitting, alpha, both output paths.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/compositor/compositor.h"
#include "render/compositor/i420_readback.h"
#include "tests/render/gl_test.h"
#include "tests/render/gltf_builder.h"
#include "tests/support/golden_image.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

using test::GlTest;

// A BGR test picture with texture everywhere: gradients, a grid and blobs.
cv::Mat testPicture(cv::Size size, int seed = 1) {
  cv::Mat bgr(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x * 255 / size.width),
                                          static_cast<uchar>(y * 255 / size.height),
                                          static_cast<uchar>(((x / 16 + y / 16) % 2) * 120 + 60));
  cv::RNG rng(seed);
  for (int i = 0; i < 25; ++i)
    cv::circle(bgr, {rng.uniform(0, size.width), rng.uniform(0, size.height)},
               rng.uniform(3, size.height / 6),
               cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)),
               cv::FILLED);
  return bgr;
}

// I420 planes from BGR with OpenCV's converter (BT.601, limited range).
Frame i420Frame(const cv::Mat& bgr, int64_t pts_us = 0) {
  cv::Mat packed;
  cv::cvtColor(bgr, packed, cv::COLOR_BGR2YUV_I420);
  const int w = bgr.cols, h = bgr.rows;
  auto owner = std::make_shared<cv::Mat>(packed);
  Frame frame;
  frame.pts_us = pts_us;
  frame.yuv.y = (*owner)(cv::Rect(0, 0, w, h));
  frame.yuv.u = cv::Mat(h / 2, w / 2, CV_8UC1, owner->data + w * h);
  frame.yuv.v = cv::Mat(h / 2, w / 2, CV_8UC1, owner->data + w * h + w * h / 4);
  frame.yuv.matrix = YuvMatrix::kBt601;
  frame.yuv.range = YuvRange::kLimited;
  frame.yuv.owner = owner;
  return frame;
}

cv::Mat i420ToBgr(const Frame& frame) {
  const int w = frame.yuv.y.cols, h = frame.yuv.y.rows;
  cv::Mat packed(h * 3 / 2, w, CV_8UC1);
  frame.yuv.y.copyTo(packed(cv::Rect(0, 0, w, h)));
  std::memcpy(packed.data + w * h, frame.yuv.u.clone().data, w * h / 4);
  std::memcpy(packed.data + w * h + w * h / 4, frame.yuv.v.clone().data, w * h / 4);
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_I420);
  return bgr;
}

cv::Mat toRgba(const cv::Mat& bgr) {
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  return rgba;
}

CompositorOptions options601(cv::Size size) {
  CompositorOptions o;
  o.width = size.width;
  o.height = size.height;
  o.output_matrix = YuvMatrix::kBt601;
  return o;
}

Frame readPlanes(Compositor& compositor) {
  I420Readback readback(compositor.outputSize(), YuvMatrix::kBt601, YuvRange::kLimited, 1);
  auto frame = readback.push(compositor, 0, 0);
  EXPECT_TRUE(frame.has_value());
  return frame ? *frame : Frame{};
}

ImageSource stillImage(const std::string& key, const cv::Mat& bgr) {
  ImageSource image;
  image.key = key;
  image.revision = 1;
  image.rgba = toRgba(bgr);
  return image;
}

// Centred text on a translucent black box, as captions are drawn.
TextItem boxedCaption(const std::string& text, cv::Point2f at, float size_px) {
  TextItem caption;
  caption.utf8 = text;
  caption.position = at;
  caption.align = TextAlign::kCenter;
  caption.size_px = size_px;
  caption.background = {0, 0, 0, 0.6f};
  caption.padding_px = 4;
  return caption;
}

class CompositorTest : public GlTest {};

TEST_F(CompositorTest, UntouchedVideoPassesThroughBitExact) {
  const cv::Size size(320, 240);
  const Frame input = i420Frame(testPicture(size));
  for (bool on_cpu : {false, true}) {
    CompositorOptions o = options601(size);
    o.blend_on_cpu = on_cpu;
    Compositor compositor(o);
    compositor.beginFrame(input);
    compositor.draw({});
    compositor.composeI420();
    const Frame out = readPlanes(compositor);
    EXPECT_EQ(compositor.stats().fast_path_frames, 1);
    EXPECT_EQ(cv::norm(out.yuv.y, input.yuv.y, cv::NORM_INF), 0.0) << "on cpu " << on_cpu;
    EXPECT_EQ(cv::norm(out.yuv.u, input.yuv.u, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(out.yuv.v, input.yuv.v, cv::NORM_INF), 0.0);
  }
}

// Export's CPU blend (CompositorOptions::blend_on_cpu) against the GPU blend, on a scene with
// every kind of item: the same picture to a level or two, nothing outside the items touched.
TEST_F(CompositorTest, CpuBlendMatchesGpuBlend) {
  const cv::Size size(320, 240);
  const Frame input = i420Frame(testPicture(size, 3));
  DrawList list;
  // Opaque video: straight into the planes on the GPU path, through the 8-bit RGB overlay on the
  // CPU path (where out-of-gamut chroma at sharp colour edges clamps: a smooth clip here).
  QuadItem clip;
  clip.image.key = "clip";
  clip.image.revision = 1;
  cv::Mat smooth;
  cv::GaussianBlur(testPicture({64, 48}, 4), smooth, {0, 0}, 3);
  clip.image.frame = i420Frame(smooth);
  clip.corners = pixelRectCorners(200, 20, 96, 72);
  QuadItem faint;
  faint.image = stillImage("faint", testPicture({32, 32}, 5));
  faint.corners = {cv::Point2f(20, 30), cv::Point2f(90, 40), cv::Point2f(80, 100), cv::Point2f(25, 95)};
  faint.opacity = 0.6f;
  PolylineItem ring;
  for (int i = 0; i < 40; ++i)
    ring.points.emplace_back(160 + 60 * std::cos(i * CV_PI / 20), 140 + 45 * std::sin(i * CV_PI / 20));
  ring.closed = true;
  ring.width_px = 3;
  ring.color = {0.1f, 0.9f, 1, 0.9f};
  RectItem panel;
  panel.rect = cv::Rect2f(9.5f, 150.5f, 120, 70);
  panel.fill = {0, 0, 0, 0.55f};
  panel.corner_radius_px = 8;
  TextItem label;
  label.utf8 = "Path 363 px";
  label.position = {20, 170};
  label.size_px = 14;
  list.items = {clip, faint, ring, panel, label,
                boxedCaption("Cut along the circle", {160, 225}, 13)};

  auto render = [&](bool on_cpu, CompositorStats* stats) {
    CompositorOptions o = options601(size);
    o.rgba_output = false;
    o.blend_on_cpu = on_cpu;
    Compositor compositor(o);
    compositor.beginFrame(input);
    compositor.uploadBackground();
    compositor.draw(list);
    compositor.composeI420();
    Frame out = readPlanes(compositor);
    *stats = compositor.stats();
    return out;
  };
  CompositorStats gpu_stats, cpu_stats;
  const Frame gpu = render(false, &gpu_stats), cpu = render(true, &cpu_stats);
  EXPECT_GT(gpu_stats.direct_quads + gpu_stats.direct_rects, 0) << "the GPU path's shortcuts ran";
  EXPECT_EQ(cpu_stats.direct_quads + cpu_stats.direct_rects, 0);
  const cv::Mat* gpu_planes[3] = {&gpu.yuv.y, &gpu.yuv.u, &gpu.yuv.v};
  const cv::Mat* cpu_planes[3] = {&cpu.yuv.y, &cpu.yuv.u, &cpu.yuv.v};
  const cv::Mat* in_planes[3] = {&input.yuv.y, &input.yuv.u, &input.yuv.v};
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(cv::norm(*gpu_planes[i], *cpu_planes[i], cv::NORM_INF), 2.0) << "plane " << i;
    EXPECT_LE(cv::norm(*gpu_planes[i], *cpu_planes[i], cv::NORM_L1) / gpu_planes[i]->total(), 0.1);
    EXPECT_GT(cv::norm(*cpu_planes[i], *in_planes[i], cv::NORM_L1), 1000.0) << "drawn on";
  }
  // Far from every item, the video is untouched.
  const cv::Rect quiet(110, 0, 80, 60);
  EXPECT_EQ(cv::norm(cpu.yuv.y(quiet), input.yuv.y(quiet), cv::NORM_INF), 0.0);
}

TEST_F(CompositorTest, OverlayTouchesOnlyItsRectangleOnTheFastPath) {
  const cv::Size size(320, 240);
  const Frame input = i420Frame(testPicture(size));
  Compositor compositor(options601(size));
  DrawList list;
  QuadItem quad;
  quad.image = stillImage("red", cv::Mat(16, 16, CV_8UC3, cv::Scalar(0, 0, 255)));
  quad.corners = pixelRectCorners(100, 60, 40, 30);
  list.items.push_back(quad);
  compositor.beginFrame(input);
  compositor.draw(list);
  compositor.composeI420();
  const Frame out = readPlanes(compositor);
  cv::Mat changed = out.yuv.y != input.yuv.y;
  const cv::Rect touched = cv::boundingRect(changed);
  EXPECT_GE(touched.x, 98);
  EXPECT_GE(touched.y, 58);
  EXPECT_LE(touched.br().x, 142);
  EXPECT_LE(touched.br().y, 92);
  // Inside, the picture is the red of the quad (BT.601 limited red: Y 81, U 90, V 240).
  EXPECT_NEAR(out.yuv.y.at<uchar>(75, 120), 81, 1);
  EXPECT_NEAR(out.yuv.u.at<uchar>(37, 60), 90, 1);
  EXPECT_NEAR(out.yuv.v.at<uchar>(37, 60), 240, 1);

  // The next frame without the quad clears it again.
  compositor.beginFrame(input);
  compositor.draw({});
  compositor.composeI420();
  EXPECT_EQ(cv::norm(readPlanes(compositor).yuv.y, input.yuv.y, cv::NORM_INF), 0.0);
}

TEST_F(CompositorTest, PerspectiveQuadMatchesWarpPerspective) {
  const cv::Size size(400, 300);
  const cv::Mat picture = testPicture({200, 150}, 3);
  const std::array<cv::Point2f, 4> corners = {cv::Point2f(60, 40), cv::Point2f(330, 70),
                                              cv::Point2f(300, 250), cv::Point2f(90, 220)};
  Compositor compositor(options601(size));
  compositor.beginFrame(size);
  DrawList list;
  QuadItem quad;
  quad.image = stillImage("picture", picture);
  quad.corners = corners;
  list.items.push_back(quad);
  compositor.draw(list);
  compositor.composeRgba();
  const cv::Mat actual = compositor.readRgba();

  // OpenCV's reference: the picture's outer corners (-0.5, -0.5)... onto the same corners.
  const cv::Point2f src[4] = {{-0.5f, -0.5f},
                              {picture.cols - 0.5f, -0.5f},
                              {picture.cols - 0.5f, picture.rows - 0.5f},
                              {-0.5f, picture.rows - 0.5f}};
  const cv::Mat h = cv::getPerspectiveTransform(src, corners.data());
  cv::Mat expected;
  cv::warpPerspective(toRgba(picture), expected, h, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(0, 0, 0, 255));
  // Compare away from the edges (anti-aliasing differs from OpenCV's hard border).
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> poly(corners.begin(), corners.end());
  cv::fillConvexPoly(mask, poly, 255);
  cv::erode(mask, mask, cv::Mat(), {-1, -1}, 3);
  cv::Mat delta;
  cv::absdiff(actual, expected, delta);
  cv::cvtColor(delta, delta, cv::COLOR_RGBA2GRAY);
  double max_delta = 0;
  cv::minMaxLoc(delta, nullptr, &max_delta, nullptr, nullptr, mask);
  EXPECT_LE(cv::mean(delta, mask)[0], 1.5);
  EXPECT_LE(max_delta, 40) << "mipmapped sampling may differ at sharp edges, never by much";
  test::writeRgbaPng((test::scratchDir("compositor_quad") / "quad.png").string(), actual);
}

TEST_F(CompositorTest, PolylineHasWidthDashesAndSoftEdges) {
  const cv::Size size(200, 100);
  Compositor compositor(options601(size));
  compositor.beginFrame(size);
  DrawList list;
  PolylineItem solid;
  solid.points = {{20, 30}, {180, 30}};
  solid.width_px = 6;
  solid.color = {1, 1, 1, 1};
  list.items.push_back(solid);
  PolylineItem dashed = solid;
  dashed.points = {{20, 70}, {180, 70}};
  dashed.dash_px = 10;
  dashed.gap_px = 10;
  list.items.push_back(dashed);
  compositor.draw(list);
  compositor.composeRgba();
  cv::Mat gray;
  cv::cvtColor(compositor.readRgba(), gray, cv::COLOR_RGBA2GRAY);
  // Solid: rows 27..33 are lit at x = 100 (width 6 around y = 30), rows beyond are dark.
  for (int y = 28; y <= 32; ++y) EXPECT_GE(gray.at<uchar>(y, 100), 250) << "y " << y;
  EXPECT_LE(gray.at<uchar>(24, 100), 5);
  EXPECT_LE(gray.at<uchar>(36, 100), 5);
  // The soft edge: the row at the edge (x.5 boundary) is partly covered.
  const int edge = gray.at<uchar>(27, 100);
  EXPECT_GT(edge, 60);
  EXPECT_LT(edge, 200);
  // Dashed: 8 dashes of 10 px along 160 px.
  int dashes = 0;
  for (int x = 21; x < 180; ++x)
    if (gray.at<uchar>(70, x) > 128 && gray.at<uchar>(70, x - 1) <= 128) ++dashes;
  EXPECT_EQ(dashes + (gray.at<uchar>(70, 20) > 128 ? 1 : 0), 8);
}

TEST_F(CompositorTest, PremultipliedAlphaBlendsOverTheVideo) {
  const cv::Size size(64, 64);
  cv::Mat green(size, CV_8UC3, cv::Scalar(0, 200, 0));
  Compositor compositor(options601(size));
  compositor.beginFrame(i420Frame(green));
  DrawList list;
  QuadItem quad;
  cv::Mat red(8, 8, CV_8UC4, cv::Scalar(255, 0, 0, 128));  // RGBA, half transparent
  quad.image.key = "half-red";
  quad.image.rgba = red;
  quad.corners = pixelRectCorners(0, 0, 64, 64);
  list.items.push_back(quad);
  compositor.draw(list);
  compositor.composeRgba();
  const cv::Vec4b px = compositor.readRgba().at<cv::Vec4b>(32, 32);
  // 0.5 * red + 0.5 * green (200, after a BT.601 round trip ~ 200 +- 3).
  EXPECT_NEAR(px[0], 128, 3);
  EXPECT_NEAR(px[1], 100, 3);
  EXPECT_NEAR(px[2], 0, 3);
}

TEST_F(CompositorTest, BackgroundIsFittedWithItsAspectRatio) {
  const cv::Size out(320, 320);
  cv::Mat white(160, 320, CV_8UC3, cv::Scalar(255, 255, 255));
  CompositorOptions o = options601(out);
  o.letterbox = {0, 0, 1, 1};
  Compositor compositor(o);
  compositor.beginFrame(i420Frame(white));
  // A frame-pixel marker at (160, 80) - the frame's centre - must land at the output's centre.
  DrawList list;
  PolylineItem dot;
  dot.points = {{159.5f, 80}, {160.5f, 80}};
  dot.width_px = 4;
  dot.color = {1, 0, 0, 1};
  list.items.push_back(dot);
  compositor.draw(list);
  compositor.composeRgba();
  const cv::Mat rgba = compositor.readRgba();
  EXPECT_EQ(rgba.at<cv::Vec4b>(10, 160), cv::Vec4b(0, 0, 255, 255));   // letterbox above
  EXPECT_EQ(rgba.at<cv::Vec4b>(310, 160), cv::Vec4b(0, 0, 255, 255));  // and below
  EXPECT_GE(rgba.at<cv::Vec4b>(120, 10)[1], 250);                      // video in the middle
  EXPECT_GE(rgba.at<cv::Vec4b>(160, 160)[0], 250);
  EXPECT_LE(rgba.at<cv::Vec4b>(160, 160)[1], 5);
  EXPECT_EQ(compositor.fit().scale, 1.0);
}

TEST_F(CompositorTest, I420AndRgbaOutputsAgree) {
  const cv::Size size(256, 192);
  // Smooth content: at hard colour edges 4:2:0 differs by construction (and OpenCV's CPU
  // converter upsamples chroma differently from the shader's bilinear filter).
  cv::Mat picture;
  cv::GaussianBlur(testPicture(size, 5), picture, cv::Size(0, 0), 2.0);
  Compositor compositor(options601(size));
  DrawList list;
  QuadItem quad;
  cv::Mat inset;
  cv::GaussianBlur(testPicture({64, 48}, 9), inset, cv::Size(0, 0), 1.5);
  quad.image = stillImage("inset", inset);
  quad.corners = {cv::Point2f(30, 20), cv::Point2f(140, 35), cv::Point2f(130, 120),
                  cv::Point2f(25, 100)};
  list.items.push_back(quad);
  PolylineItem line;
  line.points = {{10, 180}, {120, 150}, {240, 170}};
  line.width_px = 5;
  line.color = {1, 1, 0, 0.8f};
  list.items.push_back(line);
  compositor.beginFrame(i420Frame(picture));
  compositor.draw(list);
  compositor.composeI420();
  const cv::Mat from_i420 = toRgba(i420ToBgr(readPlanes(compositor)));
  compositor.composeRgba();
  const cv::Mat rgba = compositor.readRgba();
  const test::ImageDiff diff = test::compareImages(from_i420, rgba, 24);
  const auto dir = test::scratchDir("compositor_i420_vs_rgba");
  test::writeRgbaPng((dir / "from_i420.png").string(), from_i420);
  test::writeRgbaPng((dir / "rgba.png").string(), rgba);
  EXPECT_LE(diff.mean_delta, 2.5);
  EXPECT_LE(diff.fraction_over, 0.03) << "only chroma edges may differ (4:2:0)";

  // The slow path (output tagged BT.709, so the BT.601 video must be converted) agrees too.
  CompositorOptions o709 = options601(size);
  o709.output_matrix = YuvMatrix::kBt709;
  Compositor slow(o709);
  slow.beginFrame(i420Frame(picture));
  slow.draw(list);
  slow.composeI420();
  EXPECT_EQ(slow.stats().fast_path_frames, 0);
  I420Readback readback(size, YuvMatrix::kBt709, YuvRange::kLimited, 1);
  Frame planes = *readback.push(slow, 0, 0);
  // Convert BT.709 planes back with our own inverse matrix on the CPU.
  cv::Mat y, u, v;
  planes.yuv.y.convertTo(y, CV_32F, 1 / 255.0);
  cv::resize(planes.yuv.u, u, size, 0, 0, cv::INTER_LINEAR);
  cv::resize(planes.yuv.v, v, size, 0, 0, cv::INTER_LINEAR);
  u.convertTo(u, CV_32F, 1 / 255.0);
  v.convertTo(v, CV_32F, 1 / 255.0);
  cv::Mat rgb709(size, CV_8UC4);
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c) {
      const float yy = (y.at<float>(r, c) - 16 / 255.f) * 255 / 219.f;
      const float cb = (u.at<float>(r, c) - 128 / 255.f) * 255 / 224.f;
      const float cr = (v.at<float>(r, c) - 128 / 255.f) * 255 / 224.f;
      rgb709.at<cv::Vec4b>(r, c) =
          cv::Vec4b(cv::saturate_cast<uchar>(255 * (yy + 1.5748f * cr)),
                    cv::saturate_cast<uchar>(255 * (yy - 0.1873f * cb - 0.4681f * cr)),
                    cv::saturate_cast<uchar>(255 * (yy + 1.8556f * cb)), 255);
    }
  EXPECT_LE(test::compareImages(rgb709, rgba, 24).mean_delta, 2.5);
}

TEST_F(CompositorTest, YuvVideoQuadShowsTheClip) {
  const cv::Size size(128, 128);
  Compositor compositor(options601(size));
  compositor.beginFrame(size);
  cv::Mat blue(32, 32, CV_8UC3, cv::Scalar(220, 40, 10));
  DrawList list;
  QuadItem quad;
  quad.image.key = "clip";
  quad.image.revision = 7;
  quad.image.frame = i420Frame(blue);
  quad.corners = pixelRectCorners(32, 32, 64, 64);
  list.items.push_back(quad);
  compositor.draw(list);
  compositor.composeRgba();
  const cv::Vec4b px = compositor.readRgba().at<cv::Vec4b>(64, 64);
  EXPECT_NEAR(px[0], 10, 3);
  EXPECT_NEAR(px[1], 40, 3);
  EXPECT_NEAR(px[2], 220, 3);
}

TEST_F(CompositorTest, DegenerateQuadIsSkippedAndCounted) {
  const cv::Size size(64, 64);
  Compositor compositor(options601(size));
  compositor.beginFrame(size);
  DrawList list;
  QuadItem quad;
  quad.image = stillImage("x", cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)));
  quad.corners = {cv::Point2f(10, 10), cv::Point2f(50, 50), cv::Point2f(50, 10),
                  cv::Point2f(10, 50)};  // a bow tie
  list.items.push_back(quad);
  compositor.draw(list);
  EXPECT_EQ(compositor.stats().skipped_items, 1);
}

TEST_F(CompositorTest, ReadbackRingKeepsOrderAndTimestamps) {
  const cv::Size size(64, 48);
  Compositor compositor(options601(size));
  I420Readback readback(size, YuvMatrix::kBt601, YuvRange::kLimited, 2);
  std::vector<Frame> out;
  for (int i = 0; i < 5; ++i) {
    compositor.beginFrame(i420Frame(cv::Mat(size, CV_8UC3, cv::Scalar::all(i * 40))));
    compositor.draw({});
    compositor.composeI420();
    if (auto f = readback.push(compositor, i * 1000, i)) out.push_back(*f);
  }
  while (auto f = readback.drain()) out.push_back(*f);
  ASSERT_EQ(out.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(out[i].index, i);
    EXPECT_EQ(out[i].pts_us, i * 1000);
    EXPECT_NEAR(out[i].yuv.y.at<uchar>(10, 10), 16 + i * 40 * 219 / 255.0, 1.5);
  }
}

TEST_F(CompositorTest, VideoQuadsGoStraightIntoThePlanesForExport) {
  const cv::Size size(320, 240);
  const Frame background = i420Frame(testPicture(size, 21));
  cv::Mat clip;
  cv::GaussianBlur(testPicture({96, 64}, 22), clip, cv::Size(0, 0), 1.0);
  DrawList list;
  QuadItem pip;
  pip.image.key = "pip";
  pip.image.revision = 1;
  pip.image.frame = i420Frame(clip);
  pip.corners = {cv::Point2f(150, 20), cv::Point2f(300, 30), cv::Point2f(290, 130),
                 cv::Point2f(160, 120)};
  list.items.push_back(pip);
  PolylineItem border;
  border.points.assign(pip.corners.begin(), pip.corners.end());
  border.closed = true;
  border.width_px = 2;
  list.items.push_back(border);

  auto render = [&](bool rgba_output, const DrawList& items, int64_t* direct) {
    CompositorOptions o = options601(size);
    o.rgba_output = rgba_output;
    Compositor compositor(o);
    compositor.beginFrame(background);
    compositor.uploadBackground();
    compositor.draw(items);
    compositor.composeI420();
    *direct = compositor.stats().direct_quads;
    return toRgba(i420ToBgr(readPlanes(compositor)));
  };
  int64_t direct = 0, through_rgba = 0;
  const cv::Mat a = render(false, list, &direct), b = render(true, list, &through_rgba);
  EXPECT_EQ(direct, 1);
  EXPECT_EQ(through_rgba, 0);
  const test::ImageDiff diff = test::compareImages(a, b, 12);
  EXPECT_LE(diff.mean_delta, 0.6);
  EXPECT_LE(diff.fraction_over, 0.01) << "the same picture, without the RGB round trip";

  // Something drawn before it underneath: the quad must go through the overlay to cover it.
  DrawList covered = list;
  PolylineItem below;
  below.points = {{140, 60}, {310, 60}};
  below.width_px = 6;
  covered.items.insert(covered.items.begin(), below);
  render(false, covered, &direct);
  EXPECT_EQ(direct, 0);
}

TEST_F(CompositorTest, PanelsGoStraightIntoThePlanesForExport) {
  const cv::Size size(320, 240);
  const Frame background = i420Frame(testPicture(size, 23));
  DrawList list;
  RectItem left, right;
  left.rect = cv::Rect2f(10.5f, 12.25f, 120, 80);
  left.fill = Color{0.05f, 0.07f, 0.1f, 0.6f};
  left.corner_radius_px = 9;
  right.rect = cv::Rect2f(181, 140, 127, 91.5f);
  right.fill = Color{0.9f, 0.3f, 0.1f, 0.45f};
  right.corner_radius_px = 14;
  TextItem label;
  label.utf8 = "12.5 mm/s";
  label.position = {20, 50};
  label.size_px = 16;
  list.items = {left, label, right};

  auto render = [&](bool rgba_output, const DrawList& items, int64_t* direct) {
    CompositorOptions o = options601(size);
    o.rgba_output = rgba_output;
    Compositor compositor(o);
    compositor.beginFrame(background);
    compositor.uploadBackground();
    compositor.draw(items);
    compositor.composeI420();
    *direct = compositor.stats().direct_rects;
    return toRgba(i420ToBgr(readPlanes(compositor)));
  };
  int64_t direct = 0, through_rgba = 0;
  const cv::Mat a = render(false, list, &direct), b = render(true, list, &through_rgba);
  EXPECT_EQ(direct, 2);
  EXPECT_EQ(through_rgba, 0);
  const test::ImageDiff diff = test::compareImages(a, b, 12);
  EXPECT_LE(diff.mean_delta, 0.6);
  EXPECT_LE(diff.fraction_over, 0.01) << "the same picture, without the overlay layer";
  // The panel's inside really is the blend of its colour over the video.
  const cv::Vec4b inside = a.at<cv::Vec4b>(200, 250), video = toRgba(testPicture(size, 23)).at<cv::Vec4b>(200, 250);
  EXPECT_NEAR(inside[0], 0.45 * 0.9 * 255 + 0.55 * video[0], 6);

  // Over something drawn before it, the panel must go through the overlay to cover it.
  DrawList covered = list;
  PolylineItem below;
  below.points = {{150, 180}, {300, 180}};
  below.width_px = 6;
  covered.items.insert(covered.items.begin(), below);
  render(false, covered, &direct);
  EXPECT_EQ(direct, 1) << "only the left panel";
}

TEST_F(CompositorTest, ModelsAreDrawnWithTheFramesIntrinsicsAndFade) {
  // A red unlit square 40 mm wide at 100 mm, in front of the camera of a 320x240 frame shown
  // in a 640x480 output (so the model must follow the fit too).
  test::GltfBuilder b;
  b.triangleMesh({-20, -20, 100, 20, -20, 100, 20, 20, 100, -20, 20, 100}, {0, 3, 2, 0, 2, 1});
  b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}},
                          {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}};
  b.primitive()["material"] = 0;
  const std::string file = b.writeGltf(test::scratchDir("Compositor.Model")).string();
  const cv::Size frame(320, 240), out(640, 480);
  ModelItem model;
  model.file = file;
  model.camera_matrix = cv::Matx33d(200, 0, 159.5, 0, 200, 119.5, 0, 0, 1);
  for (bool rgba_output : {true, false}) {
    CompositorOptions o = options601(out);
    o.rgba_output = rgba_output;
    Compositor compositor(o);
    for (float opacity : {1.0f, 0.5f}) {
      model.opacity = opacity;
      compositor.beginFrame(i420Frame(cv::Mat(frame, CV_8UC3, cv::Scalar(0, 255, 0))));
      compositor.draw({0, {model}});
      compositor.composeI420();
      const cv::Mat bgr = i420ToBgr(readPlanes(compositor));
      // Frame pixels 159.5 +- 40 -> output 320 +- 80.
      const cv::Vec3b centre = bgr.at<cv::Vec3b>(240, 320), inside = bgr.at<cv::Vec3b>(240, 245);
      const cv::Vec3b outside = bgr.at<cv::Vec3b>(240, 235);
      EXPECT_NEAR(centre[2], 255 * opacity, 8) << "red, rgba " << rgba_output;
      EXPECT_NEAR(centre[1], 255 * (1 - opacity), 8) << "green video behind";
      EXPECT_NEAR(inside[2], 255 * opacity, 8);
      EXPECT_LT(outside[2], 12) << "outside the square";
    }
  }
}

TEST_F(CompositorTest, ModelsReachingPastTheLensMarkOnlyWhereTheyCanDraw) {
  // A red strip right of and below the axis, from 100 mm in front of the lens to 20 mm behind
  // it (a shaft coming from the camera): its box has corners behind the camera, but what GL
  // keeps of it lies right of x = 219.5 and below y = 139.5 frame px. The fast path must blend
  // all of it and not the whole frame.
  test::GltfBuilder b;
  b.triangleMesh({30, 10, 100, 40, 10, 100, 40, 10, -20, 30, 10, -20}, {0, 1, 2, 0, 2, 3});
  b.json["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}},
                          {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}};
  b.json["materials"][0]["doubleSided"] = true;
  b.primitive()["material"] = 0;
  const std::string file = b.writeGltf(test::scratchDir("Compositor.ModelPastLens")).string();
  const cv::Size size(320, 240);
  ModelItem model;
  model.file = file;
  model.camera_matrix = cv::Matx33d(200, 0, 159.5, 0, 200, 119.5, 0, 0, 1);
  Compositor compositor(options601(size));
  const Frame video = i420Frame(cv::Mat(size, CV_8UC3, cv::Scalar(128, 128, 128)));
  for (float depth_mm : {0.0f, 30.0f}) {  // the second frame further away: depth was cleared
    model.model_to_camera = cv::Matx44f::eye();
    model.model_to_camera(2, 3) = depth_mm;
    const int64_t blended_before = compositor.stats().blended_px;
    compositor.beginFrame(video);
    compositor.draw({0, {model}});
    compositor.composeI420();
    const cv::Mat fast = toRgba(i420ToBgr(readPlanes(compositor)));
    compositor.composeRgba();  // the whole overlay over the video, no dirty region involved
    const cv::Mat full = compositor.readRgba();
    EXPECT_LT(compositor.stats().blended_px - blended_before, size.area() / 4)
        << "only around the part in front of the lens";
    const test::ImageDiff diff = test::compareImages(fast, full, 12);
    EXPECT_LE(diff.fraction_over, 0.005) << "the fast path blended all the model drew";
    int red = 0;  // row 150 meets the strip at z = 65.6 mm: x 251..281 (z 95.6 mm: 222..243)
    for (int x = 200; x < size.width; ++x) red += fast.at<cv::Vec4b>(150, x)[0] > 200;
    EXPECT_GT(red, 15) << "the strip is drawn, moved " << depth_mm << " mm away";
  }
}

TEST_F(CompositorTest, RoundedRectanglesFillTheirPixels) {
  const cv::Size size(100, 80);
  Compositor compositor(options601(size));
  compositor.beginFrame(size);
  DrawList list;
  RectItem panel;
  panel.rect = cv::Rect2f(9.5f, 9.5f, 60, 40);  // the edges of pixels 10..69 x 10..49
  panel.fill = {1, 1, 1, 1};
  panel.corner_radius_px = 10;
  list.items.push_back(panel);
  compositor.draw(list);
  compositor.composeRgba();
  cv::Mat gray;
  cv::cvtColor(compositor.readRgba(), gray, cv::COLOR_RGBA2GRAY);
  EXPECT_GE(gray.at<uchar>(30, 10), 250);   // left edge, middle: inside
  EXPECT_LE(gray.at<uchar>(30, 9), 5);      // just outside
  EXPECT_GE(gray.at<uchar>(49, 40), 250);   // bottom row inside
  EXPECT_LE(gray.at<uchar>(50, 40), 5);
  EXPECT_LE(gray.at<uchar>(10, 10), 5);     // the corner is rounded off
  EXPECT_GE(gray.at<uchar>(20, 20), 250);
}

TEST_F(CompositorTest, ComposedSceneMatchesGolden) {
  const cv::Size size(320, 180);
  Compositor compositor(options601(size));
  compositor.beginFrame(i420Frame(testPicture(size, 11)));
  DrawList list;
  QuadItem pip;
  pip.image = stillImage("pip", testPicture({160, 90}, 12));
  pip.corners = pixelRectCorners(200, 10, 110, 62);
  list.items.push_back(pip);
  PolylineItem outline;
  for (int i = 0; i < 48; ++i)
    outline.points.emplace_back(90 + 50 * std::cos(i * CV_PI / 24), 90 + 40 * std::sin(i * CV_PI / 24));
  outline.closed = true;
  outline.width_px = 3;
  outline.dash_px = 9;
  outline.gap_px = 5;
  outline.color = {0.2f, 1, 0.4f, 1};
  list.items.push_back(outline);
  list.items.push_back(boxedCaption("lapar: cut along the circle", {160, 150}, 14));
  compositor.draw(list);
  compositor.composeRgba();
  EXPECT_TRUE(test::matchesGolden("compositor_scene", compositor.readRgba(), {3, 0.002}));
}

}  // namespace
}  // namespace lapar
