// VideoWriter: encode -> decode round trips for every codec and container, exact timestamps,
// colour tags, image outputs, usage errors and a crash-safe fragmented recording.

#include "media/ffmpeg/video_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "media/image_sequence_reader.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using test::kHeight;
using test::kWidth;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr Rational kRate{30, 1};
constexpr int kFrames = 30;

struct RoundTripCase {
  std::string name;
  VideoCodec codec;
  std::string extension;
  bool yuv_input;   // write frame.yuv (the export hot path) or frame.image (BGR)
  double min_psnr;  // 0: bit-exact; else the Y plane (yuv input) or BGR after 4:2:0 (image input)
  bool lossless_rgb = false;
};

std::ostream& operator<<(std::ostream& os, const RoundTripCase& c) { return os << c.name; }

class RoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(RoundTrip, EveryFrameComesBackInOrderWithItsTimestampAndPixels) {
  const RoundTripCase& c = GetParam();
  const auto path = test::scratchDir("round_trip_" + c.name) / ("out" + c.extension);
  WriterOptions options;
  options.codec = c.codec;
  options.crf = 20;
  options.lossless_rgb = c.lossless_rgb;
  options.matrix = YuvMatrix::kBt601;  // what OpenCV's BGR -> I420 produced
  if (c.codec == VideoCodec::kH265) options.preset = "fast";
  test::writePatternVideo(path, options, kFrames, c.yuv_input);

  SourceOptions read_options;
  read_options.want_yuv = true;
  const auto frames = test::readAll(path, read_options);
  ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Frame& frame = frames[i];
    EXPECT_EQ(frame.index, i);
    EXPECT_NEAR(frame.pts_us, test::ptsForIndex(i, kRate), 1000);
    EXPECT_EQ(test::readBarcode(frame.image), i);
    EXPECT_EQ(test::readBarcode(frame.yuv.y), i);
    const cv::Mat original = test::patternImage(i);
    if (c.yuv_input) {
      const YuvPlanes expected = test::toPlanes(original);
      if (c.min_psnr == 0) {
        EXPECT_EQ(cv::norm(frame.yuv.y, expected.y, cv::NORM_INF), 0);
        EXPECT_EQ(cv::norm(frame.yuv.u, expected.u, cv::NORM_INF), 0);
        EXPECT_EQ(cv::norm(frame.yuv.v, expected.v, cv::NORM_INF), 0);
      } else {
        EXPECT_GE(test::psnr(frame.yuv.y, expected.y), c.min_psnr);
      }
    } else if (c.min_psnr == 0) {
      EXPECT_EQ(cv::norm(frame.image, original, cv::NORM_INF), 0);
    } else {
      EXPECT_GE(test::psnr(frame.image, original), c.min_psnr);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Codecs, RoundTrip,
    ::testing::Values(
        RoundTripCase{"x264_mp4_yuv", VideoCodec::kH264, ".mp4", true, 45},
        RoundTripCase{"x264_mp4_bgr", VideoCodec::kH264, ".mp4", false, 35},
        RoundTripCase{"x264_mkv_yuv", VideoCodec::kH264, ".mkv", true, 45},
        RoundTripCase{"x264_mov_bgr", VideoCodec::kH264, ".mov", false, 35},
        RoundTripCase{"x265_mp4_yuv", VideoCodec::kH265, ".mp4", true, 45},
        RoundTripCase{"x265_mkv_bgr", VideoCodec::kH265, ".mkv", false, 35},
        RoundTripCase{"mpeg4_mp4_yuv", VideoCodec::kMpeg4, ".mp4", true, 45},
        RoundTripCase{"mpeg4_avi_bgr", VideoCodec::kMpeg4, ".avi", false, 35},
        RoundTripCase{"ffv1_mkv_yuv", VideoCodec::kFfv1, ".mkv", true, 0},
        RoundTripCase{"ffv1_mov_yuv", VideoCodec::kFfv1, ".mov", true, 0},
        RoundTripCase{"ffv1_mkv_lossless_rgb", VideoCodec::kFfv1, ".mkv", false, 0, true},
        RoundTripCase{"ffv1_avi_lossless_rgb", VideoCodec::kFfv1, ".avi", false, 0, true}),
    [](const auto& test_info) { return test_info.param.name; });

// Irregular timestamps survive when the time base is fine enough (mp4: 1/90000, mkv: 1 ms).
TEST(VideoWriter, KeepsVariableFrameRateTimestamps) {
  const std::vector<int64_t> pts_us{0,      33000,  50000,  100000, 133000,
                                    200000, 210000, 400000, 433000, 466000};
  for (const std::string ext : {".mp4", ".mkv"}) {
    SCOPED_TRACE(ext);
    const auto path = test::scratchDir("vfr") / ("vfr" + ext);
    WriterOptions options;
    options.width = kWidth;
    options.height = kHeight;
    options.time_base = ext == ".mp4" ? Rational{1, 90000} : Rational{1, 1000};
    auto writer = VideoWriter::open(path, options);
    for (size_t i = 0; i < pts_us.size(); ++i)
      writer->write(test::patternFrame(i, pts_us[i], true));
    writer->close();
    const auto frames = test::readAll(path);
    ASSERT_EQ(frames.size(), pts_us.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      EXPECT_NEAR(frames[i].pts_us, pts_us[i], 12) << "frame " << i;
      EXPECT_EQ(test::readBarcode(frames[i].image), static_cast<int64_t>(i));
    }
  }
}

TEST(VideoWriter, RejectsTimestampsThatDoNotIncrease) {
  const auto path = test::scratchDir("pts_order") / "out.mp4";
  auto writer = VideoWriter::open(path, {.width = kWidth, .height = kHeight});
  writer->write(test::patternFrame(0, 0, true));
  writer->write(test::patternFrame(1, 33333, true));
  try {
    writer->write(test::patternFrame(2, 33333, true));
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("out.mp4"), HasSubstr("frame 2 (index 2, pts_us 33333)"),
                                HasSubstr("timestamps must increase")));
  }
  try {  // later in time, but the same tick of 1/30 s
    writer->write(test::patternFrame(2, 40000, true));
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("pts_us 40000"), HasSubstr("time base 1/30")));
  }
  writer->write(test::patternFrame(2, 66667, true));  // the writer is still usable
  writer->close();
  EXPECT_EQ(test::readAll(path).size(), 3u);
}

TEST(VideoWriter, UnknownExtensionIsAUsageErrorListingTheSupportedOnes) {
  const auto path = test::scratchDir("bad_ext") / "out.xyz";
  try {
    VideoWriter::open(path, {.width = kWidth, .height = kHeight});
    FAIL() << "expected lapar::UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("out.xyz"), HasSubstr("\".xyz\""),
                                HasSubstr(".mp4, .mkv, .mov, .avi, .png")));
  }
}

TEST(VideoWriter, UsageErrorsSayWhatIsWrong) {
  const auto dir = test::scratchDir("usage_errors");
  auto message = [&](const std::string& name, WriterOptions options) -> std::string {
    try {
      VideoWriter::open(dir / name, options);
    } catch (const UsageError& e) {
      return e.what();
    }
    return "(no UsageError)";
  };
  EXPECT_THAT(message("odd.mp4", {.width = 321, .height = 240}),
              HasSubstr("even width and height (got 321x240)"));
  EXPECT_THAT(message("zero.mp4", {}), HasSubstr("positive (got 0x0)"));
  EXPECT_THAT(message("ffv1.mp4", {.width = 64, .height = 64, .codec = VideoCodec::kFfv1}),
              HasSubstr("ffv1 cannot be stored in .mp4"));
  EXPECT_THAT(message("frag.mkv", {.width = 64, .height = 64, .fragmented = true}),
              HasSubstr("fragmented output needs a .mp4 or .mov"));
  EXPECT_THAT(message("rgb.mp4", {.width = 64, .height = 64, .lossless_rgb = true}),
              HasSubstr("lossless_rgb needs the ffv1 codec"));
  EXPECT_THAT(message("crf.mp4", {.width = 64, .height = 64, .crf = 60}),
              HasSubstr("crf must be in 0..51"));
  EXPECT_THROW(parseVideoCodec("vp9"), UsageError);
  EXPECT_EQ(parseVideoCodec("x264"), VideoCodec::kH264);
  EXPECT_EQ(parseVideoCodec("HEVC"), VideoCodec::kH265);
  EXPECT_EQ(parseVideoCodec("ffv1"), VideoCodec::kFfv1);
  EXPECT_EQ(videoCodecName(VideoCodec::kMpeg4), "mpeg4");
}

TEST(VideoWriter, BadPresetAndMissingFolderNameTheCause) {
  const auto dir = test::scratchDir("open_errors");
  try {
    VideoWriter::open(dir / "preset.mp4", {.width = 64, .height = 64, .preset = "warp9"});
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("preset.mp4"), HasSubstr("libx264: avcodec_open2"),
                                HasSubstr("preset/tune warp9")));
  }
  try {
    VideoWriter::open(dir / "no_such_folder" / "out.mp4", {.width = 64, .height = 64});
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("avio_open"), HasSubstr("No such file or directory")));
  }
}

TEST(VideoWriter, RejectsFramesOfTheWrongSize) {
  const auto path = test::scratchDir("wrong_size") / "out.mkv";
  auto writer = VideoWriter::open(path, {.width = kWidth, .height = kHeight});
  try {
    writer->write(test::patternFrame(0, 0, false, 160, 120));
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("frame 0"), HasSubstr("is 160x120"),
                                HasSubstr("opened for 320x240")));
  }
}

TEST(VideoWriter, CloseIsIdempotentAndTheDestructorCloses) {
  const auto dir = test::scratchDir("close");
  {
    auto writer = VideoWriter::open(dir / "twice.mp4", {.width = kWidth, .height = kHeight});
    writer->write(test::patternFrame(0, 0, true));
    writer->close();
    EXPECT_NO_THROW(writer->close());
    EXPECT_THROW(writer->write(test::patternFrame(1, 33333, true)), UsageError);
    EXPECT_EQ(writer->framesWritten(), 1);
  }
  {
    auto writer = VideoWriter::open(dir / "dtor.mkv", {.width = kWidth, .height = kHeight});
    for (int i = 0; i < 5; ++i)
      writer->write(test::patternFrame(i, test::ptsForIndex(i, kRate), true));
  }  // no close(): the destructor flushes the encoder and writes the trailer
  EXPECT_EQ(test::readAll(dir / "twice.mp4").size(), 1u);
  EXPECT_EQ(test::readAll(dir / "dtor.mkv").size(), 5u);
}

// Colour tags: the matrix changes the Y of pure red (BT.709: 63, BT.601: 82) and the reader
// honours the tag, so the colour comes back as red either way.
TEST(VideoWriter, WritesAndHonoursColourTags) {
  const auto dir = test::scratchDir("colour_tags");
  for (const YuvMatrix matrix : {YuvMatrix::kBt709, YuvMatrix::kBt601}) {
    const auto path = dir / (matrix == YuvMatrix::kBt709 ? "bt709.mkv" : "bt601.mkv");
    auto writer = VideoWriter::open(
        path, {.width = 64, .height = 64, .codec = VideoCodec::kFfv1, .matrix = matrix});
    Frame red;
    red.image = cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));
    writer->write(red);
    writer->close();

    auto reader = VideoReader::open(path, {.want_yuv = true});
    EXPECT_EQ(reader->info().matrix, matrix);
    EXPECT_EQ(reader->info().range, YuvRange::kLimited);
    const auto frame = reader->read();
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->yuv.matrix, matrix);
    EXPECT_NEAR(cv::mean(frame->yuv.y)[0], matrix == YuvMatrix::kBt709 ? 63 : 82, 1.5);
    const cv::Scalar bgr = cv::mean(frame->image);
    EXPECT_NEAR(bgr[0], 0, 3);
    EXPECT_NEAR(bgr[1], 0, 3);
    EXPECT_NEAR(bgr[2], 255, 3);
  }
}

TEST(VideoWriter, WritesPngSequencesAndSingleImages) {
  const auto dir = test::scratchDir("png_out");
  test::writePatternVideo(dir / "img_%04d.png", {}, 3, false);
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "img_%04d.png", i);
    const cv::Mat image = cv::imread((dir / name).string());
    ASSERT_FALSE(image.empty()) << name;
    EXPECT_EQ(cv::norm(image, test::patternImage(i), cv::NORM_INF), 0) << name;
  }
  auto sequence = ImageSequenceReader::open((dir / "img_%04d.png").string());
  EXPECT_EQ(sequence->info().frame_count, 3);

  test::writePatternVideo(dir / "snapshot.png", {}, 3, false);  // overwritten by every frame
  const cv::Mat snapshot = cv::imread((dir / "snapshot.png").string());
  ASSERT_FALSE(snapshot.empty());
  EXPECT_EQ(cv::norm(snapshot, test::patternImage(2), cv::NORM_INF), 0);
}

// A recording killed with SIGKILL (no close(), no trailer) keeps every finished fragment.
TEST(VideoWriterFragmented, SurvivesSigkill) {
  const auto dir = test::scratchDir("fragmented_kill");
  std::vector<Frame> frames;  // made before fork(): the child only encodes
  for (int i = 0; i < 150; ++i)
    frames.push_back(test::patternFrame(i, test::ptsForIndex(i, kRate), true));

  auto recordAndDie = [&](const std::filesystem::path& path, bool fragmented) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        auto writer = VideoWriter::open(
            path,
            {.width = kWidth, .height = kHeight, .preset = "veryfast", .fragmented = fragmented});
        for (const Frame& frame : frames) writer->write(frame);
        raise(SIGKILL);  // while the writer is open: no close(), no trailer
      } catch (...) {
        _exit(3);
      }
      _exit(4);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), SIGKILL);
  };

  recordAndDie(dir / "fragmented.mp4", true);
  const auto decoded = test::readAll(dir / "fragmented.mp4");
  EXPECT_GE(decoded.size(), 60u);  // at least the first 2 s fragment
  EXPECT_LT(decoded.size(), 150u);
  for (size_t i = 0; i < decoded.size(); ++i) {
    EXPECT_EQ(test::readBarcode(decoded[i].image), static_cast<int64_t>(i));
    if (i > 0) {
      EXPECT_GT(decoded[i].pts_us, decoded[i - 1].pts_us);
    }
  }

  // The contrast: a plain mp4 keeps its index (moov) for the end, so a crash loses everything.
  recordAndDie(dir / "plain.mp4", false);
  EXPECT_THROW(VideoReader::open(dir / "plain.mp4"), Error);
}

}  // namespace
}  // namespace lapar
