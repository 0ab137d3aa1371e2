// openFrameSource picks the right reader for a spec; CameraSource explains why a path is not a
// usable camera (this machine has none, so only the error paths are tested).

#include "media/frame_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "media/error.h"
#include "media/ffmpeg/camera_source.h"
#include "media/ffmpeg/video_reader.h"
#include "media/image_sequence_reader.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string cameraError(const std::string& device) {
  try {
    CameraSource::open(device);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no lapar::Error)";
}

TEST(CameraSource, MissingDevice) {
  EXPECT_THAT(cameraError("/dev/video9"), HasSubstr("/dev/video9: no such device"));
}

TEST(CameraSource, NotACharacterDevice) {
  const auto path = test::scratchDir("camera_regular_file") / "video0";
  std::ofstream(path) << "x";
  EXPECT_THAT(cameraError(path.string()),
              AllOf(HasSubstr(path.string()), HasSubstr("not a character device")));
  EXPECT_THAT(cameraError(path.parent_path().string()), HasSubstr("not a character device"));
}

TEST(CameraSource, CharacterDeviceThatIsNotACamera) {
  ASSERT_TRUE(std::filesystem::exists("/dev/null"));
  EXPECT_THAT(cameraError("/dev/null"),
              AllOf(HasSubstr("/dev/null"), HasSubstr("not a V4L2 capture device")));
}

TEST(OpenFrameSource, PicksTheReaderForTheSpec) {
  const auto dir = test::scratchDir("open_frame_source");
  test::writePatternVideo(dir / "clip.mkv", {}, 3);
  std::filesystem::create_directories(dir / "frames");
  for (int i = 0; i < 2; ++i) {
    cv::imwrite((dir / "frames" / ("f" + std::to_string(i) + ".png")).string(),
                test::patternImage(i));
  }
  auto video = openFrameSource((dir / "clip.mkv").string());
  EXPECT_NE(dynamic_cast<VideoReader*>(video.get()), nullptr);
  EXPECT_FALSE(video->live());
  auto folder = openFrameSource((dir / "frames").string());
  EXPECT_NE(dynamic_cast<ImageSequenceReader*>(folder.get()), nullptr);
  auto pattern = openFrameSource((dir / "frames" / "f%d.png").string());
  EXPECT_NE(dynamic_cast<ImageSequenceReader*>(pattern.get()), nullptr);
  EXPECT_EQ(pattern->info().frame_count, 2);
  EXPECT_THAT(
      [] {
        try {
          openFrameSource("/dev/video9");
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("no such device"));
  EXPECT_THROW(openFrameSource((dir / "missing.mp4").string()), Error);
}

}  // namespace
}  // namespace lapar
