#include "media/ffmpeg/video_reader.h"

#include <algorithm>
#include <fstream>
#include <vector>

#include "media/error.h"
#include "media/ffmpeg/frame_converter.h"
#include "media/ffmpeg/stream_decoder.h"
#include "media/message_text.h"

namespace lapar {

namespace {

constexpr int64_t kSecondUs = 1000000;
constexpr int kMaxSeekRetries = 4;
constexpr std::chrono::milliseconds kFileOpenTimeout{30000};

bool isUrl(const std::string& path) { return path.find("://") != std::string::npos; }


// The cheap reasons first, in words FFmpeg does not have.
void checkInputFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw Error("cannot open video " + inQuotes(path) + ": no such file");
  if (fs::is_directory(status)) {
    throw Error("cannot open video " + inQuotes(path) + ": is a directory, not a video file");
  }
  if (fs::is_regular_file(status) && fs::file_size(path, ec) == 0 && !ec) {
    throw Error("cannot open video " + inQuotes(path) + ": empty file (0 bytes)");
  }
}

// Whether the first bytes look like any format FFmpeg knows (ignoring the file name).
bool contentLooksLikeMedia(const std::filesystem::path& path) {
  constexpr size_t kProbeBytes = 1 << 16;
  std::vector<unsigned char> buffer(kProbeBytes + AVPROBE_PADDING_SIZE, 0);
  std::ifstream file(path, std::ios::binary);
  file.read(reinterpret_cast<char*>(buffer.data()), kProbeBytes);
  AVProbeData probe{};
  probe.filename = "";
  probe.buf = buffer.data();
  probe.buf_size = static_cast<int>(file.gcount());
  int score = 0;
  const AVInputFormat* format = av_probe_input_format3(&probe, 1, &score);
  return format != nullptr && score > AVPROBE_SCORE_EXTENSION / 2;
}

std::string openFailure(const std::filesystem::path& path, const OpenedInput& input) {
  std::string reason;
  if (input.error == AVERROR_INVALIDDATA && !isUrl(path.string())) {
    reason = contentLooksLikeMedia(path)
                 ? "damaged or truncated file: "
                 : "not a video file (its contents match no format FFmpeg knows): ";
  }
  return "cannot open video " + inQuotes(path) + ": " + reason +
         ff::avError("avformat_open_input", path.string(), input.error) +
         (input.log.empty() ? "" : " (" + input.log + ")");
}

}  // namespace

struct VideoReader::Impl {
  Impl(std::unique_ptr<StreamDecoder> stream_decoder, const SourceOptions& source_options)
      : decoder(std::move(stream_decoder)),
        options(source_options),
        rotation(options.apply_rotation ? decoder->rotationClockwise() : 0),
        info(decoder->describe(rotation)),
        converter(options, rotation, info.matrix, info.range),
        pending(ff::allocFrame()) {
    const AVStream& stream = decoder->stream();
    time_base = stream.time_base;
    start_ts = stream.start_time != AV_NOPTS_VALUE ? stream.start_time : 0;
    fps = info.frame_rate.valid() ? info.frame_rate.toDouble() : 25.0;
    frame_duration_us = std::max<int64_t>(1, std::llround(1e6 / fps));
  }

  // pts_us of a decoded frame before the strictly-increasing rule.
  int64_t rawPtsUs(const AVFrame& frame) const {
    const int64_t ts = frame.best_effort_timestamp;
    if (ts == AV_NOPTS_VALUE) return last_pts_us == ff::kUnset ? 0 : last_pts_us + frame_duration_us;
    return av_rescale_q(ts - start_ts, time_base, ff::kMicroseconds);
  }

  int64_t nextPtsUs(const AVFrame& frame) {
    int64_t pts_us = rawPtsUs(frame);
    if (last_pts_us != ff::kUnset && pts_us <= last_pts_us) pts_us = last_pts_us + frame_duration_us;
    last_pts_us = pts_us;
    return pts_us;
  }

  // Exact where frames were read from the start, else estimated from the nominal frame rate.
  int64_t indexForPts(int64_t pts_us) {
    const auto it = std::lower_bound(known_pts_us.begin(), known_pts_us.end(), pts_us);
    if (it != known_pts_us.end()) {
      index_exact = true;
      return it - known_pts_us.begin();
    }
    index_exact = false;
    if (known_pts_us.empty()) return std::llround(pts_us * fps / 1e6);
    const int64_t after_last = std::llround((pts_us - known_pts_us.back()) * fps / 1e6);
    return static_cast<int64_t>(known_pts_us.size()) - 1 + std::max<int64_t>(1, after_last);
  }

  void remember(int64_t index, int64_t pts_us) {
    if (index == static_cast<int64_t>(known_pts_us.size())) known_pts_us.push_back(pts_us);
  }

  Frame emit(const AVFrame& decoded) {
    Frame frame;
    frame.pts_us = nextPtsUs(decoded);
    frame.index = next_index++;
    if (index_exact) remember(frame.index, frame.pts_us);
    if (!(decoded.flags & AV_FRAME_FLAG_CORRUPT) && decoded.decode_error_flags == 0) {
      last_good_index = frame.index;
      last_good_pts_us = frame.pts_us;
    }
    converter.convert(decoded, frame);
    return frame;
  }

  std::optional<Frame> read() {
    if (has_pending) {
      has_pending = false;
      return emit(*pending);
    }
    const AVFrame* decoded = decoder->next();
    if (decoded == nullptr) return std::nullopt;
    return emit(*decoded);
  }

  void seek(int64_t target_us) {
    target_us = std::max<int64_t>(0, target_us);
    has_pending = false;
    int64_t backoff_us = 0;
    for (int attempt = 0;; ++attempt) {
      const int64_t seek_us = std::max<int64_t>(0, target_us - backoff_us);
      decoder->seek(start_ts + av_rescale_q(seek_us, ff::kMicroseconds, time_base));
      last_pts_us = ff::kUnset;
      AVFrame* decoded = decoder->next();
      // A keyframe index that points past the target (B-frames, sparse indexes): back off.
      const bool overshot = decoded != nullptr && seek_us > 0 && attempt < kMaxSeekRetries &&
                            rawPtsUs(*decoded) >= target_us + frame_duration_us;
      if (overshot) {
        backoff_us = backoff_us == 0 ? kSecondUs : 2 * backoff_us;
        continue;
      }
      // Decoding from the very start counts the frames, so their indexes are exact.
      const bool from_start = seek_us == 0;
      int64_t skipped = 0;
      while (decoded != nullptr && rawPtsUs(*decoded) < target_us) {
        if (from_start) remember(skipped, rawPtsUs(*decoded));
        ++skipped;
        decoded = decoder->next();
      }
      if (decoded == nullptr) return;  // past the end: read() returns nullopt
      av_frame_unref(pending.get());
      av_frame_move_ref(pending.get(), decoded);
      has_pending = true;
      if (from_start) {
        next_index = skipped;
        index_exact = true;
      } else {
        next_index = indexForPts(rawPtsUs(*pending));
      }
      return;
    }
  }

  std::unique_ptr<StreamDecoder> decoder;
  SourceOptions options;
  int rotation;
  StreamInfo info;
  FrameConverter converter;
  AVRational time_base{};
  int64_t start_ts = 0;
  double fps = 25.0;
  int64_t frame_duration_us = 40000;
  int64_t last_pts_us = ff::kUnset;
  int64_t last_good_index = -1, last_good_pts_us = -1;
  int64_t next_index = 0;
  bool index_exact = true;
  std::vector<int64_t> known_pts_us;  // pts_us of frames 0..n-1, read contiguously from the start
  ff::FramePtr pending;               // the frame seek() decoded, returned by the next read()
  bool has_pending = false;
};

std::unique_ptr<VideoReader> VideoReader::open(const std::filesystem::path& path,
                                               const SourceOptions& options) {
  if (!isUrl(path.string())) checkInputFile(path);
  OpenedInput input = openInput(path.string(), nullptr, nullptr, kFileOpenTimeout);
  if (input.error < 0) throw Error(openFailure(path, input));
  StreamDecoder::Options decoder_options;
  decoder_options.threads = options.threads;
  auto decoder = std::make_unique<StreamDecoder>(std::move(input), path.string(), decoder_options);
  return std::unique_ptr<VideoReader>(
      new VideoReader(std::make_unique<Impl>(std::move(decoder), options)));
}

VideoReader::VideoReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoReader::~VideoReader() = default;

std::optional<Frame> VideoReader::read() { return impl_->read(); }
const StreamInfo& VideoReader::info() const { return impl_->info; }
DecodeStats VideoReader::stats() const {
  DecodeStats stats = impl_->decoder->stats();
  stats.last_good_index = impl_->last_good_index;
  stats.last_good_pts_us = impl_->last_good_pts_us;
  return stats;
}
void VideoReader::seek(int64_t target_us) { impl_->seek(target_us); }

}  // namespace lapar
