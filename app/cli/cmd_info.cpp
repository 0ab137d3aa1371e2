// `lapar info FILE`: what a video holds (streams, codec, size, rate, duration, frame count).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "app/cli/commands.h"
#include "media/ffmpeg/video_reader.h"
#include "media/frame_source.h"

namespace lapar {
namespace {

struct InfoArgs {
  std::string path;
  bool count = false;
  bool json = false;
};

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out;
}

int runInfo(const InfoArgs& args) {
  SourceOptions options;
  options.want_image = false;
  auto reader = VideoReader::open(args.path, options);
  const StreamInfo& in = reader->info();
  int64_t frames = in.frame_count;
  DecodeStats stats;
  if (args.count) {
    frames = 0;
    while (reader->read()) ++frames;
    stats = reader->stats();
  }
  const char* matrix = in.matrix == YuvMatrix::kBt709 ? "bt709" : "bt601";
  const char* range = in.range == YuvRange::kFull ? "full" : "limited";
  if (args.json) {
    std::printf(
        "{\"path\": \"%s\", \"container\": \"%s\", \"codec\": \"%s\", \"pixel_format\": \"%s\", "
        "\"width\": %d, \"height\": %d, \"rotation_deg\": %d, \"frame_rate\": %.6f, "
        "\"duration_s\": %.6f, \"frame_count\": %lld, \"frame_count_exact\": %s, "
        "\"bit_rate\": %lld, \"audio_streams\": %d, \"matrix\": \"%s\", \"range\": \"%s\"",
        jsonEscape(in.path).c_str(), jsonEscape(in.container).c_str(), in.codec.c_str(),
        in.pixel_format.c_str(), in.width, in.height, in.rotation_deg, in.frame_rate.toDouble(),
        in.duration_us / 1e6, static_cast<long long>(frames), args.count ? "true" : "false",
        static_cast<long long>(in.bit_rate), in.audio_streams, matrix, range);
    if (args.count)
      std::printf(", \"damaged_packets\": %lld, \"damaged_frames\": %lld",
                  static_cast<long long>(stats.damaged_packets),
                  static_cast<long long>(stats.damaged_frames));
    std::printf("}\n");
    return 0;
  }
  std::printf("file:        %s\n", in.path.c_str());
  std::printf("container:   %s\n", in.container.c_str());
  std::printf("video:       %s, %dx%d, %s, %s %s", in.codec.c_str(), in.width, in.height,
              in.pixel_format.c_str(), matrix, range);
  if (in.rotation_deg != 0) std::printf(", rotated %d deg", in.rotation_deg);
  std::printf("\nframe rate:  %.3f fps (%d/%d)\n", in.frame_rate.toDouble(), in.frame_rate.num,
              in.frame_rate.den);
  if (in.duration_us >= 0) std::printf("duration:    %.3f s\n", in.duration_us / 1e6);
  std::printf("frames:      %lld (%s)\n", static_cast<long long>(frames),
              args.count ? "decoded and counted" : "from the container; --count-frames to count");
  if (in.bit_rate > 0) std::printf("bit rate:    %.0f kb/s\n", in.bit_rate / 1000.0);
  std::printf("audio:       %d stream(s)\n", in.audio_streams);
  if (args.count && (stats.damaged_packets || stats.damaged_frames))
    std::printf("damaged:     %lld packets, %lld frames\n",
                static_cast<long long>(stats.damaged_packets),
                static_cast<long long>(stats.damaged_frames));
  return 0;
}

}  // namespace

CommandRunner addInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Show a video's streams, codec, size, rate and length");
  cmd->add_option("file", args->path, "Video file")->required();
  cmd->add_flag("--count-frames", args->count, "Decode every frame to count them exactly");
  cmd->add_flag("--json", args->json, "Print one JSON object");
  return [args] { return runInfo(*args); };
}

}  // namespace lapar
