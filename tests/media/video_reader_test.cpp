// VideoReader: Debian's sample videos, timestamps and indexes, seeking, rotation metadata,
// pixel formats and the lifetime of zero-copy I420 planes.

#include "media/ffmpeg/video_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "media/error.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using test::kHeight;
using test::kWidth;

constexpr Rational kRate{30, 1};

// ---- Debian opencv-doc's samples (counts verified with `ffprobe -count_frames`) ----

struct Sample {
  std::string file;
  int64_t frames;            // ffprobe's nb_read_frames
  int64_t container_frames;  // the container's own count (tree.avi indexes 376 empty chunks)
  int width;
  int height;
  std::string codec;
  Rational rate;
  bool has_audio;
  int64_t first_pts_us;  // Megamind.avi: B-frames in AVI, FFmpeg's guess puts frame 0 at tick 1
};

std::ostream& operator<<(std::ostream& os, const Sample& s) { return os << s.file; }

class SampleVideo : public ::testing::TestWithParam<Sample> {};

TEST_P(SampleVideo, DecodesEveryFrameWithIncreasingTimestamps) {
  const Sample& s = GetParam();
  const auto path = test::opencvSampleDir() / s.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " (Debian package opencv-doc)";
  auto reader = VideoReader::open(path, {.want_image = false, .want_yuv = true});
  const StreamInfo& info = reader->info();
  EXPECT_EQ(info.codec, s.codec);
  EXPECT_EQ(info.container, "avi");
  EXPECT_EQ(info.width, s.width);
  EXPECT_EQ(info.height, s.height);
  EXPECT_EQ(info.frame_rate.num, s.rate.num);
  EXPECT_EQ(info.frame_rate.den, s.rate.den);
  EXPECT_EQ(info.frame_count, s.container_frames);
  EXPECT_EQ(info.has_audio, s.has_audio);
  EXPECT_EQ(info.audio_streams, s.has_audio ? 1 : 0);
  EXPECT_GT(info.duration_us, 0);

  int64_t count = 0;
  int64_t previous_pts = -1;
  while (auto frame = reader->read()) {
    EXPECT_EQ(frame->index, count);
    if (count == 0) {
      EXPECT_EQ(frame->pts_us, s.first_pts_us);
    }
    EXPECT_GT(frame->pts_us, previous_pts) << "frame " << count;
    EXPECT_EQ(frame->yuv.y.cols, s.width);
    EXPECT_EQ(frame->yuv.y.rows, s.height);
    EXPECT_EQ(frame->yuv.u.cols, s.width / 2);
    previous_pts = frame->pts_us;
    ++count;
  }
  EXPECT_EQ(count, s.frames);
  EXPECT_LE(previous_pts, info.duration_us);
  EXPECT_EQ(reader->stats().frames_decoded, s.frames);
  EXPECT_EQ(reader->stats().damaged_packets, 0);
  EXPECT_FALSE(reader->stats().truncated);
  EXPECT_FALSE(reader->read());  // stays at the end
}

INSTANTIATE_TEST_SUITE_P(
    OpencvDoc, SampleVideo,
    ::testing::Values(Sample{"vtest.avi", 795, 795, 768, 576, "msmpeg4v3", {10, 1}, false, 0},
                      Sample{"Megamind.avi", 270, 270, 720, 528, "mpeg4", {2997, 125}, true, 41708},
                      Sample{"tree.avi", 68, 444, 320, 240, "cinepak", {1000000, 66667}, false, 0}),
    [](const auto& test_info) {
      std::string name = test_info.param.file;
      return name.substr(0, name.find('.'));
    });

// tree.avi is cinepak in rgb24 with gaps between its frames: timestamps follow the gaps (its
// second frame is at tick 11 of 1/15 s) and the I420 planes are converted, not views.
TEST(VideoReader, TreeAviTimestampsFollowTheStreamAndPlanesAreConverted) {
  auto reader = VideoReader::open(test::opencvSampleDir() / "tree.avi", {.want_yuv = true});
  EXPECT_EQ(reader->info().pixel_format, "rgb24");
  const auto first = reader->read();
  const auto second = reader->read();
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->pts_us, 0);
  EXPECT_EQ(second->pts_us, 11 * 66667);
  EXPECT_EQ(second->index, 1);
  EXPECT_EQ(first->image.type(), CV_8UC3);
  EXPECT_GT(cv::mean(first->image)[1], 20);         // a real picture, not black
  EXPECT_EQ(first->yuv.owner, nullptr);             // converted: the Mats own their pixels
  EXPECT_EQ(first->yuv.matrix, YuvMatrix::kBt601);  // untagged, < 720 lines
  EXPECT_GT(cv::mean(first->yuv.y)[0], 20);
}

// ---- timestamps, info, threads ----

TEST(VideoReader, FirstFrameIsAtZeroAndInfoDescribesTheStream) {
  const auto dir = test::scratchDir("reader_info");
  for (const std::string ext : {".mp4", ".mkv"}) {
    SCOPED_TRACE(ext);
    const auto path = dir / ("b_frames" + ext);
    test::writePatternVideo(path, {.matrix = YuvMatrix::kBt709}, 30);  // x264 medium: B-frames
    auto reader = VideoReader::open(path);
    const StreamInfo& info = reader->info();
    EXPECT_EQ(info.codec, "h264");
    EXPECT_EQ(info.pixel_format, "yuv420p");
    EXPECT_EQ(info.width, kWidth);
    EXPECT_EQ(info.height, kHeight);
    EXPECT_EQ(info.rotation_deg, 0);
    EXPECT_EQ(info.frame_rate.num, 30);
    EXPECT_EQ(info.frame_rate.den, 1);
    EXPECT_NEAR(info.duration_us, 1000000, 40000);
    EXPECT_NEAR(info.frame_count, 30, 1);
    EXPECT_GT(info.bit_rate, 0);
    EXPECT_FALSE(info.has_audio);
    EXPECT_EQ(info.matrix, YuvMatrix::kBt709);
    const auto first = reader->read();
    ASSERT_TRUE(first);
    EXPECT_EQ(first->pts_us, 0);
    EXPECT_EQ(first->index, 0);
  }
  auto mp4 = VideoReader::open(dir / "b_frames.mp4");
  EXPECT_EQ(mp4->info().container, "mov,mp4,m4a,3gp,3g2,mj2");
  EXPECT_EQ(mp4->info().frame_count, 30);
}

TEST(VideoReader, SingleAndMultiThreadedDecodingAgree) {
  const auto path = test::scratchDir("threads") / "clip.mp4";
  test::writePatternVideo(path, {}, 20);
  const auto single = test::readAll(path, {.want_image = false, .want_yuv = true, .threads = 1});
  const auto multi = test::readAll(path, {.want_image = false, .want_yuv = true, .threads = 4});
  ASSERT_EQ(single.size(), 20u);
  ASSERT_EQ(multi.size(), 20u);
  for (size_t i = 0; i < single.size(); ++i) {
    EXPECT_EQ(single[i].pts_us, multi[i].pts_us);
    EXPECT_EQ(cv::norm(single[i].yuv.y, multi[i].yuv.y, cv::NORM_INF), 0) << i;
  }
}

TEST(VideoReader, GivesRgbaWhenAsked) {
  const auto path = test::scratchDir("rgba") / "red.mkv";
  auto writer = VideoWriter::open(path, {.width = 64, .height = 64, .codec = VideoCodec::kFfv1});
  Frame red;
  red.image = cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));
  writer->write(red);
  writer->close();
  auto reader = VideoReader::open(path, {.image_format = PixelFormat::kRgba8});
  const auto frame = reader->read();
  ASSERT_TRUE(frame);
  ASSERT_EQ(frame->image.type(), CV_8UC4);
  const cv::Scalar rgba = cv::mean(frame->image);
  EXPECT_NEAR(rgba[0], 255, 3);
  EXPECT_NEAR(rgba[1], 0, 3);
  EXPECT_NEAR(rgba[2], 0, 3);
  EXPECT_EQ(rgba[3], 255);
}

// ---- zero-copy planes ----

TEST(VideoReader, YuvPlanesStayValidAfterTheReaderIsGone) {
  const auto path = test::scratchDir("plane_lifetime") / "clip.mp4";
  test::writePatternVideo(path, {}, 12);
  std::vector<YuvPlanes> planes;
  {
    auto reader = VideoReader::open(path, {.want_image = false, .want_yuv = true});
    while (auto frame = reader->read()) planes.push_back(frame->yuv);
  }  // reader, decoder and its buffer pool are gone; only the planes' owners remain
  ASSERT_EQ(planes.size(), 12u);
  for (size_t i = 0; i < planes.size(); ++i) {
    EXPECT_NE(planes[i].owner, nullptr) << "yuv420p should be handed out zero-copy";
    EXPECT_EQ(test::readBarcode(planes[i].y), static_cast<int64_t>(i));
    EXPECT_GE(test::psnr(planes[i].y, test::toPlanes(test::patternImage(i)).y), 35);
    EXPECT_NEAR(cv::mean(planes[i].u)[0], cv::mean(test::toPlanes(test::patternImage(i)).u)[0], 2);
  }
  // Frames are distinct pictures, not one buffer reused.
  EXPECT_NE(planes[0].y.data, planes[1].y.data);
}

// ---- pixel formats other than yuv420p are converted to I420 ----

struct FormatCase {
  std::string name;
  std::vector<std::string> codec_args;
  std::string ext;
  double min_psnr;        // Y plane against the yuv420p reference
  double image_min_psnr;  // BGR image (its chroma differs by format)
  bool zero_copy;
  YuvRange range;
};

std::ostream& operator<<(std::ostream& os, const FormatCase& c) { return os << c.name; }

class PixelFormatConversion : public ::testing::TestWithParam<FormatCase> {};

TEST_P(PixelFormatConversion, GivesI420AndImages) {
  const FormatCase& c = GetParam();
  const auto dir = test::scratchDir("pix_fmt_" + c.name);
  const auto reference = dir / "reference.mkv";
  test::writePatternVideo(reference, {.codec = VideoCodec::kFfv1, .matrix = YuvMatrix::kBt601}, 5);
  const auto converted = dir / ("converted" + c.ext);
  std::vector<std::string> args{"-i", reference.string()};
  args.insert(args.end(), c.codec_args.begin(), c.codec_args.end());
  args.push_back(converted.string());
  const auto result = test::runFfmpeg(args);
  ASSERT_EQ(result.exit_code, 0) << result.output;

  const auto expected = test::readAll(reference, {.want_yuv = true});
  const auto frames = test::readAll(converted, {.want_yuv = true});
  ASSERT_EQ(frames.size(), 5u);
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const YuvPlanes& yuv = frames[i].yuv;
    EXPECT_EQ(yuv.y.size(), cv::Size(kWidth, kHeight));
    EXPECT_EQ(yuv.u.size(), cv::Size(kWidth / 2, kHeight / 2));
    EXPECT_EQ(yuv.v.size(), cv::Size(kWidth / 2, kHeight / 2));
    EXPECT_EQ(yuv.owner != nullptr, c.zero_copy);
    EXPECT_EQ(yuv.range, c.range);
    EXPECT_EQ(test::readBarcode(yuv.y), static_cast<int64_t>(i));
    EXPECT_EQ(test::readBarcode(frames[i].image), static_cast<int64_t>(i));
    if (c.range == YuvRange::kLimited) {
      EXPECT_GE(test::psnr(yuv.y, expected[i].yuv.y), c.min_psnr);
    }
    EXPECT_GE(test::psnr(frames[i].image, expected[i].image), c.image_min_psnr);
  }
}

// clang-format off
INSTANTIATE_TEST_SUITE_P(
    Formats, PixelFormatConversion,
    ::testing::Values(
        FormatCase{"yuv444p", {"-c:v", "ffv1", "-pix_fmt", "yuv444p"}, ".mkv", 60, 35, false, YuvRange::kLimited},
        FormatCase{"yuv422p", {"-c:v", "ffv1", "-pix_fmt", "yuv422p"}, ".mkv", 60, 35, false, YuvRange::kLimited},
        FormatCase{"yuv420p10le", {"-c:v", "ffv1", "-pix_fmt", "yuv420p10le"}, ".mkv", 45, 35, false, YuvRange::kLimited},
        FormatCase{"rgb24", {"-c:v", "png", "-pix_fmt", "rgb24"}, ".mkv", 38, 35, false, YuvRange::kLimited},
        FormatCase{"pal8", {"-c:v", "png", "-pix_fmt", "pal8"}, ".mkv", 20, 20, false, YuvRange::kLimited},
        FormatCase{"yuvj420p", {"-c:v", "mjpeg", "-q:v", "2", "-pix_fmt", "yuvj420p"}, ".avi", 30, 30, true, YuvRange::kFull}),
    [](const auto& test_info) { return test_info.param.name; });
// clang-format on

// ---- seeking ----

class Seek : public ::testing::TestWithParam<std::string> {
 protected:
  static constexpr int kCount = 90;
  void SetUp() override {
    path_ = test::scratchDir("seek_" + GetParam().substr(1)) / ("clip" + GetParam());
    WriterOptions options{.gop = 15};
    if (GetParam() == ".avi") options.codec = VideoCodec::kMpeg4;
    test::writePatternVideo(path_, options, kCount);
  }
  // Seeks and checks that the next frame is `expected` by its bar code, index and time.
  static void expectSeekLandsOn(VideoReader& reader, int64_t target_us, int64_t expected) {
    SCOPED_TRACE("seek to " + std::to_string(target_us) + " us");
    reader.seek(target_us);
    const auto frame = reader.read();
    ASSERT_TRUE(frame);
    EXPECT_EQ(test::readBarcode(frame->image), expected);
    EXPECT_EQ(frame->index, expected);
    EXPECT_NEAR(frame->pts_us, test::ptsForIndex(expected, kRate), 1000);
  }
  std::filesystem::path path_;
};

TEST_P(Seek, LandsOnTheFirstFrameAtOrAfterTheTarget) {
  auto reader = VideoReader::open(path_);
  expectSeekLandsOn(*reader, test::ptsForIndex(47, kRate), 47);  // fresh reader, mid-GOP
  const auto next = reader->read();                              // then reads on in order
  ASSERT_TRUE(next);
  EXPECT_EQ(test::readBarcode(next->image), 48);
  EXPECT_EQ(next->index, 48);
  expectSeekLandsOn(*reader, test::ptsForIndex(20, kRate) + 2000, 21);  // between two frames
  expectSeekLandsOn(*reader, test::ptsForIndex(30, kRate), 30);         // a keyframe
  expectSeekLandsOn(*reader, 0, 0);
  expectSeekLandsOn(*reader, -5000, 0);
  expectSeekLandsOn(*reader, test::ptsForIndex(89, kRate), 89);  // the last frame
  EXPECT_FALSE(reader->read());
  expectSeekLandsOn(*reader, test::ptsForIndex(60, kRate), 60);  // back from the end
  reader->seek(10 * 1000000);                                    // past the end
  EXPECT_FALSE(reader->read());
  expectSeekLandsOn(*reader, test::ptsForIndex(5, kRate), 5);
}

INSTANTIATE_TEST_SUITE_P(Containers, Seek, ::testing::Values(".mp4", ".mkv", ".avi"),
                         [](const auto& test_info) { return test_info.param.substr(1); });

// Where frames were read from the start, the index after a seek is exact even for irregular
// timestamps; elsewhere it is estimated from the nominal frame rate.
TEST(VideoReaderSeek, IndexIsExactWhereTheFileWasReadAndEstimatedElsewhere) {
  const auto path = test::opencvSampleDir() / "tree.avi";
  std::vector<int64_t> pts;
  {
    auto reader = VideoReader::open(path, {.want_image = false});
    while (auto frame = reader->read()) pts.push_back(frame->pts_us);
  }
  ASSERT_EQ(pts.size(), 68u);
  auto reader = VideoReader::open(path, {.want_image = false});
  reader->seek(pts[30]);
  auto estimated = reader->read();
  ASSERT_TRUE(estimated);
  EXPECT_EQ(estimated->pts_us, pts[30]);
  EXPECT_EQ(estimated->index, std::llround(pts[30] / 66667.0));  // pts x nominal frame rate

  while (reader->read()) {
  }
  reader->seek(0);
  while (reader->read()) {
  }  // now every frame has been seen from the start
  reader->seek(pts[30]);
  const auto exact = reader->read();
  ASSERT_TRUE(exact);
  EXPECT_EQ(exact->pts_us, pts[30]);
  EXPECT_EQ(exact->index, 30);
  const auto after = reader->read();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->index, 31);
  EXPECT_EQ(after->pts_us, pts[31]);
}

// ---- rotation metadata ----

class Rotation : public ::testing::TestWithParam<int> {};

// The stream is remuxed by the ffmpeg tool with `-metadata:s:v:0 rotate=N`; FFmpeg 5.1 stores that
// as a display matrix of N degrees counter-clockwise (ffprobe: "rotation=N"), so a player turns
// the picture (360 - N) degrees clockwise. ffmpeg's own autorotated output is the reference for
// the direction; a phone's portrait video (matrix -90) comes out turned 90 degrees clockwise.
TEST_P(Rotation, RotatesImagesAndPlanesLikeFfmpeg) {
  const int tag = GetParam();
  const int clockwise = (360 - tag) % 360;
  const auto dir = test::scratchDir("rotation_" + std::to_string(tag));
  const auto plain = dir / "plain.mp4";
  const auto rotated = dir / "rotated.mp4";
  test::writePatternVideo(plain, {}, 3);
  auto result = test::runFfmpeg({"-i", plain.string(), "-c", "copy", "-metadata:s:v:0",
                                 "rotate=" + std::to_string(tag), rotated.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto ffmpeg_png = dir / "ffmpeg_frame0.png";
  result = test::runFfmpeg({"-i", rotated.string(), "-frames:v", "1", ffmpeg_png.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;

  const auto reference = test::readAll(plain, {.want_yuv = true});
  auto reader = VideoReader::open(rotated, {.want_yuv = true});
  const bool swapped = clockwise == 90 || clockwise == 270;
  EXPECT_EQ(reader->info().rotation_deg, clockwise);
  EXPECT_EQ(reader->info().width, swapped ? kHeight : kWidth);
  EXPECT_EQ(reader->info().height, swapped ? kWidth : kHeight);
  const auto frame = reader->read();
  ASSERT_TRUE(frame);

  const int code = clockwise == 90    ? cv::ROTATE_90_CLOCKWISE
                   : clockwise == 180 ? cv::ROTATE_180
                                      : cv::ROTATE_90_COUNTERCLOCKWISE;
  auto rotate = [&](const cv::Mat& m) {
    cv::Mat out;
    cv::rotate(m, out, code);
    return out;
  };
  EXPECT_EQ(cv::norm(frame->image, rotate(reference[0].image), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(frame->yuv.y, rotate(reference[0].yuv.y), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(frame->yuv.u, rotate(reference[0].yuv.u), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(frame->yuv.v, rotate(reference[0].yuv.v), cv::NORM_INF), 0);
  EXPECT_EQ(frame->yuv.owner, nullptr);  // rotated planes are copies

  const cv::Mat ffmpeg_frame = cv::imread(ffmpeg_png.string());
  ASSERT_EQ(ffmpeg_frame.size(), frame->image.size());
  EXPECT_GE(test::psnr(ffmpeg_frame, frame->image), 35) << "turned another way than ffmpeg";

  auto unrotated = VideoReader::open(rotated, {.apply_rotation = false});
  EXPECT_EQ(unrotated->info().rotation_deg, 0);
  EXPECT_EQ(unrotated->info().width, kWidth);
  const auto raw = unrotated->read();
  ASSERT_TRUE(raw);
  EXPECT_EQ(cv::norm(raw->image, reference[0].image, cv::NORM_INF), 0);
}

INSTANTIATE_TEST_SUITE_P(MetadataTag, Rotation, ::testing::Values(90, 180, 270));

}  // namespace
}  // namespace lapar
