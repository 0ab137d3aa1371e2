// `lapar render` and `lapar info` end to end: the real binary on real files.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <iterator>
#include <sstream>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

// A test clip whose frames differ (moving gradient + frame number blocks).
void writeClip(const std::filesystem::path& path, cv::Size size, int frames, VideoCodec codec,
               const std::string& preset = "ultrafast") {
  WriterOptions o;
  o.width = size.width;
  o.height = size.height;
  o.codec = codec;
  o.preset = preset;
  o.matrix = YuvMatrix::kBt601;
  auto writer = VideoWriter::open(path, o);
  for (int i = 0; i < frames; ++i) {
    Frame f;
    f.index = i;
    f.pts_us = static_cast<int64_t>(i) * 1000000 / 30;
    f.image = cv::Mat(size, CV_8UC3);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        f.image.at<cv::Vec3b>(y, x) = cv::Vec3b((x + 3 * i) % 256, (y * 2) % 256, 90);
    for (int bit = 0; bit < 10; ++bit)
      cv::rectangle(f.image, cv::Rect(8 + bit * 12, 8, 10, 10),
                    cv::Scalar::all((i >> bit) & 1 ? 255 : 0), cv::FILLED);
    writer->write(f);
  }
  writer->close();
}

std::vector<Frame> decodeAll(const std::filesystem::path& path) {
  auto reader = VideoReader::open(path);
  std::vector<Frame> frames;
  while (auto f = reader->read()) frames.push_back(*f);
  return frames;
}

std::vector<std::string> lapar(std::vector<std::string> args) {
  args.insert(args.begin(), test::laparBinary().string());
  return args;
}

TEST(RenderCommand, KeepsEveryFrameAndItsTimestamp) {
  const auto dir = test::scratchDir("render_frames");
  writeClip(dir / "in.mp4", {320, 240}, 45, VideoCodec::kH264);
  const auto r = test::runCommand(lapar({"render", "--input", (dir / "in.mp4").string(),
                                         "--output", (dir / "out.mp4").string(), "--text",
                                         "caption"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto in = decodeAll(dir / "in.mp4"), out = decodeAll(dir / "out.mp4");
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_NEAR(out[i].pts_us, in[i].pts_us, 1000) << i;
  EXPECT_NE(r.output.find("wrote 45 frames"), std::string::npos) << r.output;
}

TEST(RenderCommand, UntouchedPixelsPassThroughLosslessly) {
  const auto dir = test::scratchDir("render_lossless");
  writeClip(dir / "in.mkv", {320, 240}, 10, VideoCodec::kFfv1);
  cv::imwrite((dir / "red.png").string(), cv::Mat(30, 40, CV_8UC3, cv::Scalar(0, 0, 255)));
  const auto r = test::runCommand(
      lapar({"render", "--input", (dir / "in.mkv").string(), "--output",
             (dir / "out.mkv").string(), "--codec", "ffv1", "--overlay",
             (dir / "red.png").string(), "--at", "200,120,80,60"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto in = decodeAll(dir / "in.mkv"), out = decodeAll(dir / "out.mkv");
  ASSERT_EQ(out.size(), 10u);
  for (size_t i = 0; i < in.size(); ++i) {
    cv::Mat outside = cv::Mat::ones(in[i].image.size(), CV_8U) * 255;
    outside(cv::Rect(196, 116, 88, 68)).setTo(0);  // the overlay, its border and soft edge
    cv::Mat diff;
    cv::absdiff(in[i].image, out[i].image, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    double max_outside = 0;
    cv::minMaxLoc(diff, nullptr, &max_outside, nullptr, nullptr, outside);
    EXPECT_EQ(max_outside, 0.0) << "frame " << i;
    const cv::Vec3b inside = out[i].image.at<cv::Vec3b>(150, 240);
    EXPECT_GT(inside[2], 230);
    EXPECT_LT(inside[1], 25);
  }
}

TEST(RenderCommand, FitsIntoAnotherSizeAndWritesImages) {
  const auto dir = test::scratchDir("render_size");
  writeClip(dir / "in.mp4", {320, 240}, 12, VideoCodec::kH264);
  auto r = test::runCommand(lapar({"render", "--input", (dir / "in.mp4").string(), "--output",
                                   (dir / "wide.mp4").string(), "--size", "640x240"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto wide = decodeAll(dir / "wide.mp4");
  ASSERT_EQ(wide.size(), 12u);
  EXPECT_EQ(wide[0].image.size(), cv::Size(640, 240));
  EXPECT_LT(cv::mean(wide[5].image(cv::Rect(0, 0, 150, 240)))[0], 6) << "letterbox left";
  r = test::runCommand(lapar({"render", "--input", (dir / "in.mp4").string(), "--output",
                              (dir / "still.png").string(), "--start", "0.2", "--frames", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(cv::imread((dir / "still.png").string()).size(), cv::Size(320, 240));
}

TEST(RenderCommand, CtrlCLeavesAPlayableFile) {
  const auto dir = test::scratchDir("render_interrupt");
  writeClip(dir / "in.mp4", {640, 360}, 900, VideoCodec::kH264);
  const auto r = test::runCommandAndSignal(
      lapar({"render", "--input", (dir / "in.mp4").string(), "--output",
             (dir / "out.mp4").string(), "--preset", "medium"}),
      "render ", SIGINT);
  EXPECT_EQ(r.exit_code, 130) << r.output;
  EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
  const auto out = decodeAll(dir / "out.mp4");
  EXPECT_GT(out.size(), 0u);
  EXPECT_LT(out.size(), 900u);
}

TEST(RenderCommand, ReportsBadInputAndUsage) {
  const auto dir = test::scratchDir("render_errors");
  auto r = test::runCommand(lapar({"render", "--input", (dir / "missing.mp4").string(),
                                   "--output", (dir / "o.mp4").string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.mp4"), std::string::npos) << r.output;
  writeClip(dir / "in.mp4", {64, 48}, 3, VideoCodec::kH264);
  const std::string in = (dir / "in.mp4").string();
  r = test::runCommand(lapar({"render", "--input", in, "--output", (dir / "o.mp4").string(),
                              "--codec", "h266"}));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = test::runCommand(lapar({"render", "--input", in, "--output", (dir / "o.mp4").string(),
                              "--at", "1,2,3,4"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--at needs --overlay"), std::string::npos) << r.output;
  r = test::runCommand(lapar({"render", "--input", in, "--output", (dir / "o.mp4").string(),
                              "--size", "99x10"}));
  EXPECT_EQ(r.exit_code, 2);
  r = test::runCommand(lapar({"render", "--input", in}));
  EXPECT_EQ(r.exit_code, 2) << "--output is required";
  r = test::runCommand(lapar({"render", "--input", in, "--output",
                              (dir / "no" / "such" / "dir.mp4").string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("dir.mp4"), std::string::npos) << r.output;
}

// A cut file is rendered as far as it can be read, exit code 0, with one warning of lapar's
// own naming the file and the last good frame; FFmpeg's log stays quiet without --verbose.
TEST(RenderCommand, RendersATruncatedInputAsFarAsItGoesAndSaysSo) {
  const auto dir = test::scratchDir("render_truncated");
  writeClip(dir / "whole.mkv", {160, 120}, 60, VideoCodec::kH264);
  std::ifstream whole(dir / "whole.mkv", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(whole)), {});
  const std::string cut = (dir / "cut.mkv").string();
  std::ofstream(cut, std::ios::binary).write(bytes.data(), bytes.size() / 2);
  const auto r = test::runCommand(
      lapar({"render", "--input", cut, "--output", (dir / "out.mp4").string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: " + cut + ": the input ends early"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the last good frame is frame "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\n["), std::string::npos) << "FFmpeg's own log line:\n" << r.output;
  EXPECT_NE(r.output.rfind("[", 0), 0u) << r.output;
  const size_t rendered = decodeAll(dir / "out.mp4").size();
  EXPECT_GT(rendered, 5u);
  EXPECT_LT(rendered, 60u);
}

TEST(RenderCommand, ReadsImageSequencesAndReportsMissingCameras) {
  const auto dir = test::scratchDir("render_sources");
  std::filesystem::create_directories(dir / "shots");
  for (int i = 0; i < 5; ++i) {
    cv::Mat image(120, 160, CV_8UC3, cv::Scalar(i * 50, 80, 200 - i * 40));
    writePng(dir / "shots" / ("shot_" + std::to_string(i) + ".png"), image);
  }
  auto r = test::runCommand(lapar({"render", "--input", (dir / "shots").string(), "--output",
                                   (dir / "out.mp4").string(), "--text", "sequence"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(decodeAll(dir / "out.mp4").size(), 5u);
  r = test::runCommand(lapar({"render", "--input", "/dev/video97", "--output",
                              (dir / "cam.mp4").string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/dev/video97"), std::string::npos) << r.output;
}

TEST(RenderCommand, AttachedOverlayFollowsThePlate) {
  const auto dir = test::scratchDir("render_attach");
  auto r = test::runCommand(lapar({"synth", "--output", (dir / "in.mp4").string(), "--truth",
                                   (dir / "truth.csv").string(), "--seconds", "2", "--size",
                                   "640x360", "--tools", "0", "--motion", "pan"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  writePng(dir / "red.png", cv::Mat(20, 20, CV_8UC3, cv::Scalar(0, 0, 255)));
  r = test::runCommand(lapar({"render", "--input", (dir / "in.mp4").string(), "--output",
                              (dir / "out.mp4").string(), "--anchor", "320,180,50", "--overlay",
                              (dir / "red.png").string(), "--attach", "--at", "300,160,40,40"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto frames = decodeAll(dir / "out.mp4");
  ASSERT_EQ(frames.size(), 60u);
  // Where the overlay's centre (320, 180 on frame 0) is on the last frame, from the truth.
  std::ifstream truth(dir / "truth.csv");
  std::string line, first, last;
  std::getline(truth, line);
  std::getline(truth, first);
  while (std::getline(truth, line)) last = line;
  auto homography = [](const std::string& row) {
    std::stringstream s(row);
    std::string cell;
    std::vector<double> v;
    while (std::getline(s, cell, ',')) v.push_back(std::stod(cell));
    return cv::Matx33d(v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]);
  };
  const cv::Matx33d h = homography(last) * homography(first).inv();
  const cv::Vec3d q = h * cv::Vec3d(320, 180, 1);
  const cv::Point expected(cvRound(q[0] / q[2]), cvRound(q[1] / q[2]));
  ASSERT_GT(cv::norm(expected - cv::Point(320, 180)), 30) << "the camera must have moved";
  const cv::Vec3b px = frames.back().image.at<cv::Vec3b>(expected);
  EXPECT_GT(px[2], 200) << "red overlay at the plate point " << expected;
  EXPECT_LT(px[1], 60);
}

TEST(RenderCommand, ShowsFramesInAWindow) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const auto dir = test::scratchDir("render_window");
  writeClip(dir / "in.mp4", {320, 240}, 15, VideoCodec::kH264);
  const auto r = test::runCommand(lapar({"render", "--input", (dir / "in.mp4").string(),
                                         "--output", (dir / "out.mp4").string(), "--window"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(decodeAll(dir / "out.mp4").size(), 15u);
}

TEST(InfoCommand, DescribesAVideo) {
  const auto dir = test::scratchDir("info");
  writeClip(dir / "in.mp4", {320, 240}, 20, VideoCodec::kH264);
  auto r = test::runCommand(lapar({"info", (dir / "in.mp4").string(), "--count-frames"}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("320x240"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames:      20 (decoded"), std::string::npos) << r.output;
  r = test::runCommand(lapar({"info", (dir / "in.mp4").string(), "--json"}));
  EXPECT_NE(r.output.find("\"frame_count\": 20"), std::string::npos) << r.output;
  r = test::runCommand(lapar({"info", dir.string()}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("directory"), std::string::npos) << r.output;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"render", "info", "synth"}) {
    const auto r = test::runCommand(lapar({sub, "--help"}));
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("--"), std::string::npos) << sub;
  }
  EXPECT_EQ(test::runCommand(lapar({})).exit_code, 2);
  EXPECT_EQ(test::runCommand(lapar({"frobnicate"})).exit_code, 2);
}

}  // namespace
}  // namespace lapar
