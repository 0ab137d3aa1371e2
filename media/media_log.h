#pragma once
// How much FFmpeg prints to stderr (its own log: decoder warnings, x264's statistics).
// lapar routes FFmpeg's log through one process-wide callback (installed the first time media/
// opens anything) so that exception messages can quote FFmpeg's reason, e.g. "moov atom not
// found". It does NOT change what lapar itself throws or prints.

namespace lapar {

enum class MediaLogLevel { kQuiet, kError, kWarning, kInfo, kDebug };

// FFmpeg's default is kInfo.
void setMediaLogLevel(MediaLogLevel level);

}  // namespace lapar
