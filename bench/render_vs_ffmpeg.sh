#!/usr/bin/env bash
# lapar render against ffmpeg on the same 1080p30 H.264 input.
#   (a) lapar render with a picture-in-picture video overlay and a caption
#   (b) the peer: ffmpeg's overlay + drawtext filters, same overlay and caption
#   (c) the floor: a plain ffmpeg transcode
#   (d) lapar render --lesson tutorials/pattern-cutting: 2 anchors, a clip, the outline, the HUD
#       and tip tracking (target d/b <= 1.25)
# All three use libx264 with the same preset and crf. Each runs REPEATS times; medians are
# reported with fps, peak RSS and the ratios a/b and a/c; runs are interleaved so background
# load falls on all three alike. Results: a table on stdout and one JSON object in
# $OUT/results.json; the outputs' quality is compared with ffmpeg's psnr filter. Both are
# collected into bench/results/render.json (see bench/benchmarks_doc.py).
#
#   bench/render_vs_ffmpeg.sh [--preset medium] [--crf 20] [--repeats 3] [--seconds 10]
set -euo pipefail
cd "$(dirname "$0")/.."
COMMAND="bench/render_vs_ffmpeg.sh $*"
LAPAR=${LAPAR:-build/lapar}
OUT=${OUT:-out/bench}
PRESET=medium CRF=20 REPEATS=3 SECONDS_=10
while [ $# -gt 0 ]; do
  case "$1" in
    --preset) PRESET=$2; shift 2 ;;
    --crf) CRF=$2; shift 2 ;;
    --repeats) REPEATS=$2; shift 2 ;;
    --seconds) SECONDS_=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
STARTED=$(date -u +%Y-%m-%dT%H:%M:%SZ)
LOAD_START=$(cat /proc/loadavg)
COMMIT=${LAPAR_COMMIT:-$(git rev-parse --short HEAD)}  # the source $LAPAR was built from
mkdir -p "$OUT"
[ -x "$LAPAR" ] || { echo "build lapar first (./run build)" >&2; exit 1; }

# Seed 1: the scene the bundled tutorials are authored on, so (d) tracks real anchors.
INPUT=$OUT/input_1080p30_${SECONDS_}s_seed1.mp4
PIP=$OUT/pip_640x360.mp4
if [ ! -f "$INPUT" ]; then
  echo "generating the 1080p input with lapar synth (once)..." >&2
  "$LAPAR" synth --output "$INPUT" --truth "$OUT/input_truth.csv" --size 1920x1080 \
    --seconds "$SECONDS_" --motion mixed --tools 2 --seed 1 --preset veryfast --crf 16
fi
if [ ! -f "$PIP" ]; then
  "$LAPAR" synth --output "$PIP" --truth "$OUT/pip_truth.csv" --size 640x360 --seconds 4 \
    --motion zoom --tools 1 --seed 8 --preset veryfast --crf 18
fi
tutorials/make_media.sh "$LAPAR"  # the lessons' media, made once
CAPTION="Pattern cutting: follow the marked circle"
CAPTION_FF=${CAPTION//:/\\\\:}  # drawtext needs ':' escaped through two parser levels
FONT=$(fc-match -f '%{file}' 'DejaVu Sans')

# One timed run: appends "wall_s peak_rss_kb cpu_s" to $OUT/<name>.runs.
timed() {
  local name=$1; shift
  /usr/bin/time -f "%e %M %U %S" -o "$OUT/time.txt" "$@" >/dev/null 2>"$OUT/last_stderr.txt" || {
    cat "$OUT/last_stderr.txt" >&2; exit 1; }
  awk '{print $1, $2, $3 + $4}' "$OUT/time.txt" >> "$OUT/$name.runs"
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
# Median wall time, largest peak RSS and median CPU time of a run's repeats.
summary() {
  local walls rss cpu
  walls=$(awk '{print $1}' "$OUT/$1.runs" | median)
  rss=$(awk 'BEGIN {m = 0} $2 > m {m = $2} END {print m}' "$OUT/$1.runs")
  cpu=$(awk '{print $3}' "$OUT/$1.runs" | median)
  echo "$walls $rss $cpu"
}

FRAMES=$(ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets \
  -of csv=p=0 "$INPUT")
rm -f "$OUT"/{a,b,c,d}.runs
# Interleaved (a, b, c, d, a, b, c, d, ...) so that background load falls on all three alike.
for r in $(seq "$REPEATS"); do
  echo "round $r of $REPEATS..." >&2
  timed a "$LAPAR" render --input "$INPUT" --output "$OUT/a_lapar.mp4" \
    --overlay "$PIP" --at 1240,40,640,360 --text "$CAPTION" --preset "$PRESET" --crf "$CRF"
  timed b ffmpeg -y -loglevel error -i "$INPUT" -stream_loop -1 -i "$PIP" \
    -filter_complex "[0:v][1:v]overlay=1240:40:shortest=1,drawtext=fontfile=$FONT:text=$CAPTION_FF:fontsize=45:fontcolor=white:box=1:boxcolor=black@0.6:boxborderw=20:x=(w-text_w)/2:y=960" \
    -c:v libx264 -preset "$PRESET" -crf "$CRF" -pix_fmt yuv420p "$OUT/b_ffmpeg_overlay.mp4"
  timed c ffmpeg -y -loglevel error -i "$INPUT" \
    -c:v libx264 -preset "$PRESET" -crf "$CRF" -pix_fmt yuv420p "$OUT/c_ffmpeg_plain.mp4"
  timed d "$LAPAR" render --lesson tutorials/pattern-cutting --input "$INPUT" \
    --output "$OUT/d_lesson.mp4" --preset "$PRESET" --crf "$CRF" --keys 2.5=space,5=space,8=space
done
read -r A_WALL A_RSS A_CPU < <(summary a)
read -r B_WALL B_RSS B_CPU < <(summary b)
read -r C_WALL C_RSS C_CPU < <(summary c)
read -r D_WALL D_RSS D_CPU < <(summary d)

OUT_FRAMES=$(ffprobe -v error -count_packets -select_streams v:0 \
  -show_entries stream=nb_read_packets -of csv=p=0 "$OUT/a_lapar.mp4")
"$LAPAR" render --input "$INPUT" --output "$OUT/a_profile.mp4" --overlay "$PIP" \
  --at 1240,40,640,360 --text "$CAPTION" --preset "$PRESET" --crf "$CRF" --profile \
  2>"$OUT/profile.txt" >/dev/null

awk -v f="$FRAMES" -v of="$OUT_FRAMES" -v a="$A_WALL" -v b="$B_WALL" -v c="$C_WALL" \
    -v ac="$A_CPU" -v bc="$B_CPU" -v cc="$C_CPU" -v d="$D_WALL" -v dc="$D_CPU" -v dr="$D_RSS" \
    -v ar="$A_RSS" -v br="$B_RSS" -v cr="$C_RSS" -v preset="$PRESET" -v crf="$CRF" \
    -v reps="$REPEATS" -v cpu="$(nproc)" -v out="$OUT/results.json" 'BEGIN {
  printf "input: %d frames 1920x1080 30 fps, libx264 preset %s crf %d, %d runs each, %d cores\n",
         f, preset, crf, reps, cpu
  printf "%-34s %9s %8s %10s %9s\n", "run", "wall s", "fps", "peak MB", "CPU s"
  printf "%-34s %9.2f %8.1f %10.0f %9.1f\n", "(a) lapar render (pip + caption)", a, f / a, ar / 1024, ac
  printf "%-34s %9.2f %8.1f %10.0f %9.1f\n", "(b) ffmpeg overlay + drawtext", b, f / b, br / 1024, bc
  printf "%-34s %9.2f %8.1f %10.0f %9.1f\n", "(c) ffmpeg plain transcode", c, f / c, cr / 1024, cc
  printf "%-34s %9.2f %8.1f %10.0f %9.1f\n", "(d) lapar render --lesson", d, f / d, dr / 1024, dc
  printf "a/b = %.3f (target <= 1.0)   a/c = %.3f (target <= 1.10)   lapar output frames: %d\n",
         a / b, a / c, of
  printf "CPU time: a/b = %.3f   a/c = %.3f\n", ac / bc, ac / cc
  printf "lesson: d/b = %.3f (target <= 1.25)   CPU d/b = %.3f\n", d / b, dc / bc
  printf "{\"frames\": %d, \"output_frames\": %d, \"preset\": \"%s\", \"crf\": %d, \"repeats\": %d, " \
         "\"lapar_s\": %.3f, \"ffmpeg_overlay_s\": %.3f, \"ffmpeg_plain_s\": %.3f, " \
         "\"a_over_b\": %.4f, \"a_over_c\": %.4f, \"cpu_a_over_b\": %.4f, \"cpu_a_over_c\": %.4f, " \
         "\"lapar_peak_rss_mb\": %.1f, " \
         "\"ffmpeg_overlay_peak_rss_mb\": %.1f, \"ffmpeg_plain_peak_rss_mb\": %.1f, " \
         "\"lesson_s\": %.3f, \"d_over_b\": %.4f, \"cpu_d_over_b\": %.4f, \"lesson_peak_rss_mb\": %.1f, " \
         "\"lapar_cpu_s\": %.2f, \"ffmpeg_overlay_cpu_s\": %.2f, \"ffmpeg_plain_cpu_s\": %.2f, " \
         "\"lesson_cpu_s\": %.2f}\n",
         f, of, preset, crf, reps, a, b, c, a / b, a / c, ac / bc, ac / cc, ar / 1024, br / 1024,
         cr / 1024, d, d / b, dc / bc, dr / 1024, ac, bc, cc, dc > out
}'
echo "quality against the input, outside the overlay (Y PSNR, dB):"
PSNR_JSON=""
for f in a_lapar b_ffmpeg_overlay c_ffmpeg_plain; do
  psnr=$(ffmpeg -hide_banner -i "$OUT/$f.mp4" -i "$INPUT" \
    -lavfi "[0]crop=1200:900:0:0[x];[1]crop=1200:900:0:0[y];[x][y]psnr" -f null - 2>&1 |
    grep -o 'y:[0-9.]*' | head -1)
  printf '  %-18s %s\n' "$f" "$psnr"
  value=${psnr#y:}
  PSNR_JSON="$PSNR_JSON${PSNR_JSON:+, }\"$f\": ${value:-null}"
done
echo "{\"psnr_y_db\": {$PSNR_JSON}}" > "$OUT/psnr.json"
echo "lapar --profile (one run):"
grep -A9 "^stage" "$OUT/profile.txt" || true
echo "lesson tips against the synthetic truth:"
python3 bench/score_tips.py "$OUT/input_truth.csv" "$OUT/d_lesson_tips.csv" \
  --json "$OUT/lesson_tips.json"
python3 bench/collect_results.py --area render --part render --command "$COMMAND" \
  --started "$STARTED" --load-start "$LOAD_START" --commit "$COMMIT" --set "seconds=$SECONDS_" \
  --set "repeats=$REPEATS" --set "preset=$PRESET" --set "crf=$CRF" \
  "$OUT/results.json" "$OUT/psnr.json" "$OUT/lesson_tips.json"
