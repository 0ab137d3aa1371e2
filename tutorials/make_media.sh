#!/usr/bin/env bash
# Makes the bundled tutorials' media with lapar itself (nothing is downloaded or committed):
# the reference frame (frame 0 of `lapar synth --seed 1`, the box-trainer scene the lessons are
# authored on, without instruments), the demonstration clips and images (short synthetic
# scenes with a caption rendered on by `lapar render`) and the 3D instrument models (glTF, made
# by assets/models/make_instruments.py: Python 3's standard library, no download).
#
#   tutorials/make_media.sh LAPAR [DEST [LESSON...]]
#       DEST: where the tutorial folders are (default: here); LESSON: only these lessons' media
#       (default: all three)
#
# Files that exist are kept (delete them, or pass FORCE=1, to make them again); models are made
# again when the script that makes them is newer.
set -euo pipefail
LAPAR=${1:?usage: make_media.sh LAPAR [DEST]}
DEST=${2:-$(cd "$(dirname "$0")" && pwd)}
LESSONS=("${@:3}")
[ ${#LESSONS[@]} -gt 0 ] || LESSONS=(pattern-cutting peg-transfer intracorporeal-suturing)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

missing() { [ "${FORCE:-0}" = 1 ] || [ ! -s "$1" ]; }
# Runs a command quietly; on failure shows what it said.
quiet() {
  "$@" >"$TMP/log" 2>&1 || { cat "$TMP/log" >&2; echo "make_media.sh: failed: $*" >&2; return 1; }
}

# synth_clip OUT SEED MOTION TOOLS SECONDS CAPTION
synth_clip() {
  local out=$1
  missing "$out" || return 0
  mkdir -p "$(dirname "$out")"
  quiet "$LAPAR" synth --output "$TMP/raw.mp4" --truth "$TMP/raw.csv" --size 320x180 --fps 15 \
    --seed "$2" --motion "$3" --tools "$4" --seconds "$5" --preset veryfast
  quiet "$LAPAR" render --input "$TMP/raw.mp4" --output "$out" --text "$6" --preset veryfast
  echo "made $out" >&2
}

# The reference frame: frame 0 of the demo input's scene (./run demo: seed 1, mixed motion).
for lesson in "${LESSONS[@]}"; do
  mkdir -p "$DEST/$lesson"
  if missing "$DEST/$lesson/reference.png"; then
    [ -s "$TMP/reference.png" ] || quiet "$LAPAR" synth --output "$TMP/reference.png" \
      --truth "$TMP/reference.csv" --size 1280x720 --seed 1 --motion mixed --tools 0 \
      --seconds 0.04
    cp "$TMP/reference.png" "$DEST/$lesson/reference.png"
    echo "made $DEST/$lesson/reference.png" >&2
  fi
done

# models LESSON NAME...: the lesson's glTF instrument models, in LESSON/models/.
MODELS_SCRIPT=$(cd "$(dirname "$0")/.." && pwd)/assets/models/make_instruments.py
models() {
  local dir=$DEST/$1/models; shift
  local want=()
  for name in "$@"; do
    if missing "$dir/$name.glb" || [ "$MODELS_SCRIPT" -nt "$dir/$name.glb" ]; then want+=("$name"); fi
  done
  [ ${#want[@]} -eq 0 ] && return 0
  quiet python3 "$MODELS_SCRIPT" --output "$dir" --only "${want[@]}"
  for name in "${want[@]}"; do echo "made $dir/$name.glb" >&2; done
}

media_pattern-cutting() {
  synth_clip "$DEST/pattern-cutting/clips/demo.mp4" 7 zoom 2 3 "Expert demo: cut on the line"
  models pattern-cutting scissors
}

media_peg-transfer() {
  local overview=$DEST/peg-transfer/images/overview.png
  missing "$overview" || return 0
  mkdir -p "$(dirname "$overview")"
  quiet "$LAPAR" synth --output "$TMP/peg.png" --truth "$TMP/peg.csv" --size 376x212 --seed 3 \
    --motion pan --tools 2 --seconds 0.04
  quiet "$LAPAR" render --input "$TMP/peg.png" --output "$overview" \
    --text "Touch the pegs in turn"
  echo "made $overview" >&2
}

media_intracorporeal-suturing() {
  local suture=$DEST/intracorporeal-suturing/clips
  synth_clip "$suture/position.mp4" 11 zoom 1 2 "1. Needle position"
  synth_clip "$suture/drive.mp4" 12 pan 2 2 "2. Driving the needle"
  synth_clip "$suture/pull.mp4" 13 tilt 2 2 "3. Pulling through"
  synth_clip "$suture/knot.mp4" 14 shake 2 2 "4. Knots"
  models intracorporeal-suturing needle_driving
}

for lesson in "${LESSONS[@]}"; do
  declare -F "media_$lesson" >/dev/null || { echo "make_media.sh: no lesson $lesson" >&2; exit 2; }
  "media_$lesson"
done
