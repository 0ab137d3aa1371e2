// ImageSequenceReader: printf patterns with any start number, folders sorted by name, frame
// timing, pixel formats and the errors that name the offending file.

#include "media/image_sequence_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path writeNumbered(const std::filesystem::path& dir, int number) {
  char name[32];
  std::snprintf(name, sizeof(name), "img_%04d.png", number);
  const auto path = dir / name;
  cv::imwrite(path.string(), test::patternImage(number));
  return path;
}

std::vector<Frame> readAllFrames(FrameSource& source) {
  std::vector<Frame> frames;
  while (auto frame = source.read()) frames.push_back(std::move(*frame));
  return frames;
}

std::string openError(const std::string& spec) {
  try {
    ImageSequenceReader::open(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no lapar::Error)";
}

TEST(ImageSequenceReader, ReadsAPatternInOrderAtThirtyFramesPerSecond) {
  const auto dir = test::scratchDir("seq_pattern");
  for (int i = 0; i < 5; ++i) writeNumbered(dir, i);
  auto reader = ImageSequenceReader::open((dir / "img_%04d.png").string());
  EXPECT_EQ(reader->info().frame_count, 5);
  EXPECT_EQ(reader->info().width, test::kWidth);
  EXPECT_EQ(reader->info().frame_rate.num, 30);
  EXPECT_EQ(reader->info().duration_us, 166667);
  const auto frames = readAllFrames(*reader);
  ASSERT_EQ(frames.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].pts_us, test::ptsForIndex(i, {30, 1}));
    EXPECT_EQ(cv::norm(frames[i].image, test::patternImage(i), cv::NORM_INF), 0);
  }
}

TEST(ImageSequenceReader, FindsTheStartNumber) {
  for (const int start : {1, 7}) {
    const auto dir = test::scratchDir("seq_start_" + std::to_string(start));
    for (int i = start; i < start + 3; ++i) writeNumbered(dir, i);
    auto reader =
        ImageSequenceReader::open((dir / "img_%04d.png").string(), {.frame_rate = {25, 1}});
    const auto frames = readAllFrames(*reader);
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_EQ(frames[0].index, 0);
    EXPECT_EQ(test::readBarcode(frames[0].image), start);
    EXPECT_EQ(frames[2].pts_us, 80000);  // 2 / 25 s
  }
}

TEST(ImageSequenceReader, ReadsAFolderOfPngAndJpegSortedByName) {
  const auto dir = test::scratchDir("seq_folder");
  cv::imwrite((dir / "b.jpg").string(), test::patternImage(1), {cv::IMWRITE_JPEG_QUALITY, 98});
  cv::imwrite((dir / "a.png").string(), test::patternImage(0));
  cv::imwrite((dir / "c.PNG").string(), test::patternImage(2));
  std::ofstream(dir / "notes.txt") << "not an image";
  auto reader = ImageSequenceReader::open(dir.string());
  const auto frames = readAllFrames(*reader);
  ASSERT_EQ(frames.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(test::readBarcode(frames[i].image), i);
}

TEST(ImageSequenceReader, GivesRgbaAndHonestlyTaggedI420) {
  const auto dir = test::scratchDir("seq_formats");
  cv::Mat image(17, 33, CV_8UC3, cv::Scalar(255, 255, 255));   // odd size on purpose
  image(cv::Rect(0, 0, 16, 17)).setTo(cv::Scalar(0, 0, 255));  // left: pure red
  cv::imwrite((dir / "frame.png").string(), image);
  auto reader = ImageSequenceReader::open(dir.string(),
                                          {.image_format = PixelFormat::kRgba8, .want_yuv = true});
  const auto frame = reader->read();
  ASSERT_TRUE(frame);
  ASSERT_EQ(frame->image.type(), CV_8UC4);
  EXPECT_EQ(frame->image.at<cv::Vec4b>(0, 0), cv::Vec4b(255, 0, 0, 255));
  const YuvPlanes& yuv = frame->yuv;
  EXPECT_EQ(yuv.y.size(), cv::Size(33, 17));
  EXPECT_EQ(yuv.u.size(), cv::Size(17, 9));
  EXPECT_EQ(yuv.v.size(), cv::Size(17, 9));
  // OpenCV's BGR -> I420 is BT.601 limited range: white 235, red Y = 16 + 0.257 * 255 = 81.5.
  EXPECT_EQ(yuv.matrix, YuvMatrix::kBt601);
  EXPECT_EQ(yuv.range, YuvRange::kLimited);
  EXPECT_NEAR(yuv.y.at<uint8_t>(8, 30), 235, 1);
  EXPECT_NEAR(yuv.u.at<uint8_t>(4, 15), 128, 1);
  EXPECT_NEAR(yuv.y.at<uint8_t>(8, 4), 82, 1);
  EXPECT_NEAR(yuv.v.at<uint8_t>(4, 2), 240, 1);  // Cr of red: 128 + 0.439 * 255
}

TEST(ImageSequenceReader, ErrorsNameThePatternAndTheFile) {
  const auto dir = test::scratchDir("seq_errors");
  EXPECT_THAT(openError((dir / "img_%04d.png").string()),
              AllOf(HasSubstr("img_%04d.png"), HasSubstr("no file matches the pattern")));
  EXPECT_THAT(openError(dir.string()),
              AllOf(HasSubstr(dir.string()), HasSubstr("no PNG or JPEG images")));
  EXPECT_THAT(openError((dir / "missing" / "%d.png").string()), HasSubstr("does not exist"));
  EXPECT_THROW(ImageSequenceReader::open((dir / "img_%s.png").string()), UsageError);
  EXPECT_THROW(ImageSequenceReader::open((dir / "%d_%d.png").string()), UsageError);
}

TEST(ImageSequenceReader, UndecodableImageIsNamed) {
  const auto dir = test::scratchDir("seq_undecodable");
  writeNumbered(dir, 0);
  writeNumbered(dir, 1);
  std::ofstream(dir / "img_0002.png") << "this is not a PNG";
  auto reader = ImageSequenceReader::open((dir / "img_%04d.png").string());
  EXPECT_TRUE(reader->read());
  EXPECT_TRUE(reader->read());
  try {
    reader->read();
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("cannot decode image"),
                                HasSubstr((dir / "img_0002.png").string()), HasSubstr("frame 2")));
  }
}

TEST(ImageSequenceReader, SizeMismatchNamesBothFiles) {
  const auto dir = test::scratchDir("seq_size_mismatch");
  writeNumbered(dir, 0);
  cv::imwrite((dir / "img_0001.png").string(), test::patternImage(1, 160, 120));
  auto reader = ImageSequenceReader::open((dir / "img_%04d.png").string());
  EXPECT_TRUE(reader->read());
  try {
    reader->read();
    FAIL() << "expected lapar::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr((dir / "img_0001.png").string()), HasSubstr("160x120"),
                                HasSubstr((dir / "img_0000.png").string()), HasSubstr("320x240")));
  }
}

}  // namespace
}  // namespace lapar
