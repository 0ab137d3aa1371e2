#!/usr/bin/env bash
# Instrument-tip evaluation: the shaft and trained detectors and the full tracker, on
#   - `lapar synth` sequences (exact tips, two instruments, mixed camera motion), the trained
#     detector trained on a sequence of its own seed;
#   - the real cholecystectomy footage (../shared/data/cholec-train, 384x288, labels at the
#     instrument's joint), both ways round: trained on frames 0..199 and scored on 220..399,
#     then trained on 220..399 and scored on 0..179 (never trained on; 20 frames kept apart
#     so that neighbours of a training frame are not scored);
#   - time per frame of detector and tracker at 384x288, 1280x720 and 1920x1080 on one core.
# Prints markdown rows (see eval_tips.cpp for the columns) and leaves CSVs and models in OUT;
# the runs' JSON is collected into bench/results/tips.json (part "accuracy", see
# bench/benchmarks_doc.py, which makes docs/BENCHMARKS.md from it).
#
#   bench/eval_tips.sh [BUILD_DIR] [OUT_DIR]        (env: LAPAR_DATA, EVAL_SECONDS, EVAL_SIZE)
#
# The data is read from ../shared/data (LAPAR_DATA overrides); the project's tests never do.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=${2:-$BUILD/eval_tips}
DATA=${LAPAR_DATA:-$ROOT/../shared/data}
SECS=${EVAL_SECONDS:-6}
SIZE=${EVAL_SIZE:-640x360}
LAPAR=$BUILD/lapar
EVAL=$BUILD/bench/eval_tips
[ -x "$LAPAR" ] && [ -x "$EVAL" ] || {
  echo "build lapar and eval_tips first: cmake --build $BUILD --target lapar eval_tips" >&2
  exit 1
}
CHOLEC=$DATA/cholec-train
[ -f "$CHOLEC/video.mp4" ] || { echo "no $CHOLEC/video.mp4 (set LAPAR_DATA)" >&2; exit 1; }
STARTED=$(date -u +%Y-%m-%dT%H:%M:%SZ)
LOAD_START=$(cat /proc/loadavg)
COMMIT=${LAPAR_COMMIT:-$(git -C "$ROOT" rev-parse --short HEAD)}  # the binaries' source
mkdir -p "$OUT/json"
rm -f "$OUT/results.csv" "$OUT"/json/*.json
RUN=0
# eval_tips with its JSON written to the next numbered file in $OUT/json.
eval_tips() {
  RUN=$((RUN + 1))
  "$EVAL" "$@" --json "$(printf '%s/json/%02d.json' "$OUT" "$RUN")" --commit "$COMMIT"
}

# synth truth (left_x_px,left_y_px,left_visible,...) -> labels (frame,tool,x_px,y_px)
truth_to_labels() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; print "frame,tool,x_px,y_px"; next }
           { for (t = 0; t < 2; t++) { n = t ? "right" : "left";
               if ($col[n "_visible"] == 1) print $1 "," n "," $col[n "_x_px"] "," $col[n "_y_px"] } }' "$1"
}

for seed in 1 2 3; do
  [ -f "$OUT/synth$seed.mp4" ] ||
    "$LAPAR" synth --output "$OUT/synth$seed.mp4" --truth "$OUT/synth$seed.csv" \
      --seconds "$SECS" --size "$SIZE" --motion mixed --tools 2 --seed "$seed" 2>/dev/null
done
truth_to_labels "$OUT/synth3.csv" > "$OUT/synth3_labels.csv"
"$LAPAR" train-detector --video "$OUT/synth3.mp4" --labels "$OUT/synth3_labels.csv" \
  --output "$OUT/synth_model.yml" 2> "$OUT/train_synth.log"
"$LAPAR" train-detector --video "$CHOLEC/video.mp4" --labels "$CHOLEC/labels.csv" \
  --frames 0:200 --output "$OUT/cholec_model.yml" 2> "$OUT/train_cholec.log"
"$LAPAR" train-detector --video "$CHOLEC/video.mp4" --labels "$CHOLEC/labels.csv" \
  --frames 220:400 --output "$OUT/cholec_late_model.yml" 2> "$OUT/train_cholec_late.log"

echo "| data | mode | frames | tips | RMSE x | RMSE y | median px | r: TPR / PPV | 10 px | 20 px | 30 px | id switches | ms/frame |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for seed in 1 2; do
  for det in shaft "$OUT/synth_model.yml"; do
    name="synth$seed $( [ "$det" = shaft ] && echo shaft || echo trained)"
    eval_tips --video "$OUT/synth$seed.mp4" --truth "$OUT/synth$seed.csv" --detector "$det" \
      --name "$name" --csv "$OUT/results.csv"
  done
done
for det in shaft "$OUT/cholec_model.yml"; do
  name="cholec 220-399 $( [ "$det" = shaft ] && echo shaft || echo trained)"
  eval_tips --video "$CHOLEC/video.mp4" --labels "$CHOLEC/labels.csv" --frames 220:400 \
    --detector "$det" --name "$name" --csv "$OUT/results.csv" --dump "$OUT/cholec_$(basename "$det" .yml).csv"
done
eval_tips --video "$CHOLEC/video.mp4" --labels "$CHOLEC/labels.csv" --frames 0:180 \
  --detector "$OUT/cholec_late_model.yml" --name "cholec 0-179 trained (on 220-399)" \
  --csv "$OUT/results.csv" --dump "$OUT/cholec_late_model.csv"

echo
echo "| detector | size | frames | detector ms/frame | tracker ms/frame | tracker p95 ms |"
echo "|---|---|---|---|---|---|"
eval_tips --timing --video "$CHOLEC/video.mp4" --detector shaft --timing-frames 60
eval_tips --timing --video "$CHOLEC/video.mp4" --detector "$OUT/cholec_model.yml" \
  --timing-frames 30

python3 "$ROOT/bench/collect_results.py" --area tips --part accuracy \
  --command "bench/eval_tips.sh $*" --started "$STARTED" --load-start "$LOAD_START" \
  --commit "$COMMIT" --set "seconds=$SECS" --set "size=$SIZE" "$OUT"/json/*.json
