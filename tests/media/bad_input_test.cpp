// Bad input never crashes or hangs: each case throws a lapar::Error naming the file and the
// reason, or (for damage inside a readable file) decodes what it can and says so in stats().

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string openError(const std::filesystem::path& path) {
  try {
    VideoReader::open(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no lapar::Error)";
}

TEST(BadInput, MissingFile) {
  const auto path = test::scratchDir("bad_missing") / "nothing_here.mp4";
  EXPECT_THAT(openError(path), AllOf(HasSubstr(path.string()), HasSubstr("no such file")));
}

TEST(BadInput, Directory) {
  const auto dir = test::scratchDir("bad_directory");
  EXPECT_THAT(openError(dir), AllOf(HasSubstr(dir.string()), HasSubstr("is a directory")));
}

TEST(BadInput, EmptyFile) {
  const auto path = test::scratchDir("bad_empty") / "empty.mp4";
  std::ofstream(path).close();
  EXPECT_THAT(openError(path), AllOf(HasSubstr(path.string()), HasSubstr("empty file")));
}

TEST(BadInput, TextFileNamedMp4) {
  const auto path = test::scratchDir("bad_text") / "notes.mp4";
  std::ofstream(path) << "These are my notes about the laparoscopy course, not a video.\n";
  EXPECT_THAT(openError(path),
              AllOf(HasSubstr(path.string()), HasSubstr("not a video file"),
                    HasSubstr("avformat_open_input(\"" + path.string() + "\"): Invalid data")));
}

// The moov index of a plain mp4 sits at the end: cut in half, nothing can be decoded.
TEST(BadInput, TruncatedMp4WithIndexAtTheEnd) {
  const auto dir = test::scratchDir("bad_truncated_moov");
  test::writePatternVideo(dir / "faststart.mp4", {}, 60);
  const auto plain = dir / "moov_at_end.mp4";
  const auto remux = test::runFfmpeg({"-i", (dir / "faststart.mp4").string(), "-c", "copy",
                                      plain.string()});  // no +faststart: moov last
  ASSERT_EQ(remux.exit_code, 0) << remux.output;
  const auto cut = dir / "cut.mp4";
  test::truncateTo(plain, cut, std::filesystem::file_size(plain) / 2);
  EXPECT_THAT(openError(cut), AllOf(HasSubstr(cut.string()), HasSubstr("damaged or truncated"),
                                    HasSubstr("moov atom not found")));
}

// With the index first (faststart), a cut file decodes the frames that are there.
TEST(BadInput, TruncatedFaststartMp4DecodesWhatIsThere) {
  const auto dir = test::scratchDir("bad_truncated_faststart");
  const auto whole = dir / "whole.mp4";
  test::writePatternVideo(whole, {}, 60);
  const auto cut = dir / "cut.mp4";
  test::truncateTo(whole, cut, std::filesystem::file_size(whole) / 2);
  auto reader = VideoReader::open(cut);
  EXPECT_EQ(reader->info().frame_count, 60);  // what the index promises
  std::vector<Frame> frames;
  EXPECT_NO_THROW(while (auto frame = reader->read()) frames.push_back(std::move(*frame)));
  EXPECT_GT(frames.size(), 5u);
  EXPECT_LT(frames.size(), 60u);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i + 1 < frames.size()) {  // the last one may be half there
      EXPECT_EQ(test::readBarcode(frames[i].image), static_cast<int64_t>(i));
    }
  }
  const DecodeStats stats = reader->stats();
  EXPECT_TRUE(stats.truncated);
  EXPECT_GT(stats.damaged_packets + stats.damaged_frames, 0);
  // The last frame read whole is one of those read, and the reason says how the file ended.
  EXPECT_GE(stats.last_good_index, static_cast<int64_t>(frames.size()) - 2);
  EXPECT_LT(stats.last_good_index, static_cast<int64_t>(frames.size()));
  EXPECT_EQ(stats.last_good_pts_us, frames[stats.last_good_index].pts_us);
  EXPECT_THAT(stats.reason, HasSubstr("the file ends"));
  EXPECT_THAT(decodeWarning(cut.string(), stats),
              AllOf(HasSubstr(cut.string()), HasSubstr("ends early"),
                    HasSubstr("last good frame is frame " + std::to_string(stats.last_good_index)),
                    HasSubstr("reason: the file ends")));
}

// Matroska cut short ends with a clean EOF; the header's duration tells that frames are missing.
TEST(BadInput, TruncatedMatroskaEndsBeforeItsDuration) {
  const auto dir = test::scratchDir("bad_truncated_mkv");
  test::writePatternVideo(dir / "whole.mkv", {}, 60);
  const auto cut = dir / "cut.mkv";
  test::truncateTo(dir / "whole.mkv", cut, std::filesystem::file_size(dir / "whole.mkv") / 2);
  auto reader = VideoReader::open(cut);
  int64_t count = 0;
  while (reader->read()) ++count;
  EXPECT_GT(count, 5);
  EXPECT_LT(count, 60);
  const DecodeStats stats = reader->stats();
  EXPECT_TRUE(stats.truncated);
  EXPECT_THAT(stats.reason, HasSubstr("its header gives"));
  EXPECT_THAT(decodeWarning(cut.string(), stats), HasSubstr("ends early"));
}

// The rule reads the video stream's own length: a longer audio track is not a cut video.
TEST(BadInput, AnAudioTrackLongerThanTheVideoIsNotACut) {
  const auto path = test::scratchDir("bad_long_audio") / "long_audio.mkv";
  const auto made = test::runFfmpeg(
      {"-f", "lavfi", "-i", "testsrc=duration=1:size=64x48:rate=30", "-f", "lavfi", "-i",
       "sine=frequency=440:duration=3", "-c:v", "libx264", "-preset", "ultrafast", "-c:a", "aac",
       path.string()});
  ASSERT_EQ(made.exit_code, 0) << made.output;
  auto reader = VideoReader::open(path);
  int64_t count = 0;
  while (reader->read()) ++count;
  EXPECT_EQ(count, 30);
  EXPECT_FALSE(reader->stats().truncated) << reader->stats().reason;
}

TEST(BadInput, AWholeFileGivesNoWarning) {
  for (const char* name : {"whole.mp4", "whole.mkv"}) {
    const auto path = test::scratchDir("bad_whole") / name;
    test::writePatternVideo(path, {}, 10);
    auto reader = VideoReader::open(path);
    int64_t count = 0;
    while (reader->read()) ++count;
    EXPECT_EQ(reader->stats().last_good_index, count - 1) << name;
    EXPECT_EQ(decodeWarning(path.string(), reader->stats()), "") << name;
  }
}

TEST(BadInput, AudioOnlyFileListsWhatItHas) {
  const auto path = test::scratchDir("bad_audio_only") / "tone.m4a";
  const auto made = test::runFfmpeg(
      {"-f", "lavfi", "-i", "sine=frequency=440:duration=0.5", "-c:a", "aac", path.string()});
  ASSERT_EQ(made.exit_code, 0) << made.output;
  EXPECT_THAT(openError(path), AllOf(HasSubstr(path.string()), HasSubstr("has no video stream"),
                                     HasSubstr("#0 audio aac")));
}

// Garbage in the middle of the media data: every frame that can be decoded comes back.
TEST(BadInput, CorruptPacketsInTheMiddleAreCountedAndSkipped) {
  const auto path = test::scratchDir("bad_corrupt") / "corrupt.mp4";
  test::writePatternVideo(path, {.gop = 10}, 60);
  const auto size = static_cast<int64_t>(std::filesystem::file_size(path));
  test::overwriteBytes(path, size / 2, 4000);
  auto reader = VideoReader::open(path);
  std::vector<Frame> frames;
  EXPECT_NO_THROW(while (auto frame = reader->read()) frames.push_back(std::move(*frame)));
  EXPECT_GE(frames.size(), 50u);
  const DecodeStats stats = reader->stats();
  EXPECT_GT(stats.damaged_packets + stats.damaged_frames, 0)
      << "packets " << stats.damaged_packets << ", frames " << stats.damaged_frames;
  EXPECT_FALSE(stats.truncated);
  EXPECT_THAT(decodeWarning(path.string(), stats),
              AllOf(HasSubstr(path.string()), HasSubstr("is damaged"), HasSubstr("reason: ")));
  int64_t readable = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(frames[i].pts_us, frames[i - 1].pts_us);
    }
    // Frames lost to the damage leave a gap: index counts frames, the timestamp tells which.
    readable += test::readBarcode(frames[i].image) == std::llround(frames[i].pts_us * 30 / 1e6);
  }
  EXPECT_GE(readable, 40);  // the first keyframe after the damage brings the picture back
}

// A real damaged sample from opencv-doc: its audio is broken, its video decodes whole.
TEST(BadInput, MegamindBugyDecodesAllItsVideo) {
  auto reader =
      VideoReader::open(test::opencvSampleDir() / "Megamind_bugy.avi", {.want_image = false});
  int64_t count = 0;
  while (reader->read()) ++count;
  EXPECT_EQ(count, 270);  // ffprobe -count_frames: 270
}

}  // namespace
}  // namespace lapar
