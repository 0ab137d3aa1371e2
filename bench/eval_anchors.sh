#!/usr/bin/env bash
# Anchor accuracy evaluation: lapar's anchors against the 2014 thesis's point LK, CSRT
# and KCF, on
#   - `lapar synth` scenes, one per camera motion (pan tilt diagonal zoom roll shake mixed), with
#     two instruments, glints, vignetting, motion blur and H.264;
#   - real textures (the EndoVis'17 frame, the SurgT tissue video's first frame, OpenCV's sample
#     pictures) warped along known camera paths: pans, zoom, roll, shake up to 60 px/frame at
#     1080p, lighting +-40 %, blur, noise,
#     instruments over up to half of a region, full occlusion, leaving the view and returning,
#     60 s back to the start pose (drift);
#   - graf1 -> graf3 with its true homography H1to3p.
# Prints one markdown table (group x method) and leaves per-run CSVs and an error-vs-time plot;
# the runs' JSON is collected into bench/results/anchors.json (part "accuracy", see
# bench/benchmarks_doc.py).
#
#   bench/eval_anchors.sh [BUILD_DIR] [OUT_DIR]      (env: LAPAR_DATA, EVAL_SECONDS, EVAL_SIZE,
#                                                     EVAL_METHODS, EVAL_TEXTURES, EVAL_PLAN,
#                                                     EVAL_SYNTH_MOTIONS)
#
# The data is read from ../shared/data (LAPAR_DATA overrides); the project's tests never do.
# Two evaluation processes run side by side (six with EVAL_PLAN=shared, see below); timings
# are per thread (CPU time).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=${2:-$BUILD/eval_anchors}
DATA=${LAPAR_DATA:-$ROOT/../shared/data}
SECS=${EVAL_SECONDS:-10}
SIZE=${EVAL_SIZE:-1920x1080}
METHODS=${EVAL_METHODS:-lapar,thesis,csrt,kcf}
TEXTURES=${EVAL_TEXTURES:-endovis,opencv,surgt}
SYNTH_SIZE=${EVAL_SYNTH_SIZE:-1280x720}
LAPAR=$BUILD/lapar
EVAL=$BUILD/bench/eval_anchors
[ -x "$LAPAR" ] && [ -x "$EVAL" ] || {
  echo "build lapar and eval_anchors first: cmake --build $BUILD --target lapar eval_anchors" >&2
  exit 1
}
[ -d "$DATA" ] || { echo "no data folder $DATA (set LAPAR_DATA)" >&2; exit 1; }
STARTED=$(date -u +%Y-%m-%dT%H:%M:%SZ)
LOAD_START=$(cat /proc/loadavg)
COMMIT=${LAPAR_COMMIT:-$(git -C "$ROOT" rev-parse --short HEAD)}  # the binaries' source
mkdir -p "$OUT"

# The synthetic scenes, made once (seed 1, two instruments; the truth CSV is exact). Making them
# is the costliest step on a busy machine: EVAL_SYNTH_MOTIONS picks fewer.
SYNTH_MOTIONS=${EVAL_SYNTH_MOTIONS:-pan tilt diagonal zoom roll shake mixed}
SYNTH_GROUPS=$(for m in $SYNTH_MOTIONS; do printf 'synth-%s,' "$m"; done)
SYNTH_GROUPS=${SYNTH_GROUPS%,}
[ "${EVAL_PLAN:-full}" = tissue ] && SYNTH_MOTIONS=""  # the tissue plan uses no synth video
for motion in $SYNTH_MOTIONS; do
  if [ ! -s "$OUT/synth_$motion.csv" ]; then
    echo "lapar synth --motion $motion ($SYNTH_SIZE, $SECS s)" >&2
    "$LAPAR" synth --output "$OUT/partial_$motion.mp4" --truth "$OUT/partial_$motion.csv" \
      --seconds "$SECS" --size "$SYNTH_SIZE" --motion "$motion" --tools 2 --seed 1 2>/dev/null
    mv "$OUT/partial_$motion.mp4" "$OUT/synth_$motion.mp4"
    mv "$OUT/partial_$motion.csv" "$OUT/synth_$motion.csv"  # last: marks the pair complete
  fi
done

common=(--data "$DATA" --synth-dir "$OUT" --synth-size "$SYNTH_SIZE" --synth-seconds "$SECS"
        --size "$SIZE" --log-failures --commit "$COMMIT")
rm -f "$OUT"/part*.csv "$OUT"/part*.json
TISSUE_GROUPS=tissue-mixed,tissue-shake,tissue-breathing,tissue-sweep,tissue-light,tissue-exit,tissue-fast,tissue-specular
if [ "${EVAL_PLAN:-full}" = tissue ]; then
  # The independent evaluation's conditions on real tissue (640x480, radius 40, every frame with
  # the anchor's point in view). Held out: EndoVis and SurgT tissue, every method side by side.
  # Tuning: the cholec-train mosaic, lapar with each rule on and off (the ablation).
  tissue=(--data "$DATA" --seconds "$SECS" --groups "$TISSUE_GROUPS" --log-failures --commit "$COMMIT")
  # The held-out part also renders a lesson of rings pinned to the anchors (the render measure).
  "$EVAL" "${tissue[@]}" --textures endovis,surgt --methods "${EVAL_METHODS:-lapar,thesis,csrt}" \
    --render-with "$LAPAR" --render-dir "$OUT/render" --csv "$OUT/part1.csv" --json "$OUT/part1.json" > "$OUT/part1.md" 2> "$OUT/part1.log" &
  {
    n=2
    for rule in "" glare relative-texture background-prediction carry carry-by-appearance \
        register-from-background keep-features; do
      label=" [tuning${rule:+ without $rule}]"
      "$EVAL" "${tissue[@]}" --textures cholec --methods lapar ${rule:+--ablate $rule} \
        --label "$label" --csv "$OUT/part$n.csv" --json "$OUT/part$n.json" \
        > "$OUT/part$n.md" 2> "$OUT/part$n.log"
      n=$((n + 1))
    done
  } &
elif [ "${EVAL_PLAN:-full}" = full ]; then
  # Two halves of about equal cost (CSRT dominates), one core each.
  all=(--seconds "$SECS" --methods "$METHODS" --textures "$TEXTURES")
  "$EVAL" "${common[@]}" "${all[@]}" --csv "$OUT/part1.csv" --json "$OUT/part1.json" \
    --groups pan,tilt,diagonal,zoom,roll,shake,occlusion,full-occlusion,out-of-view,"$SYNTH_GROUPS" \
    > "$OUT/part1.md" 2> "$OUT/part1.log" &
  "$EVAL" "${common[@]}" "${all[@]}" --csv "$OUT/part2.csv" --json "$OUT/part2.json" --plot "$OUT/drift60.png" \
    --groups light,blur,noise,drift60,graf \
    > "$OUT/part2.md" 2> "$OUT/part2.log" &
else
  # EVAL_PLAN=shared, for a busy machine (about a fifth of the full run's CPU time): every
  # method on the EndoVis texture only, 6 s per warped sequence (10 s where an event needs it);
  # CSRT (150 ms per frame) only on the warped camera motions, lighting, blur, noise, partial
  # occlusion and graf. EVAL_PLAN=quick: the same without CSRT on lighting, blur, noise and
  # partial occlusion.
  one=(--textures endovis --methods lapar,thesis,csrt,kcf)
  cheap=(--textures endovis --methods lapar,thesis,kcf)
  second=("${one[@]}")
  [ "${EVAL_PLAN}" = quick ] && second=("${cheap[@]}")
  "$EVAL" "${common[@]}" "${one[@]}" --seconds 6 --csv "$OUT/part1.csv" --json "$OUT/part1.json" \
    --groups pan,tilt,diagonal,zoom,roll,shake,graf > "$OUT/part1.md" 2> "$OUT/part1.log" &
  "$EVAL" "${common[@]}" "${second[@]}" --seconds 6 --csv "$OUT/part2.csv" --json "$OUT/part2.json" \
    --groups light,blur,noise,occlusion > "$OUT/part2.md" 2> "$OUT/part2.log" &
  "$EVAL" "${common[@]}" "${cheap[@]}" --csv "$OUT/part3.csv" --json "$OUT/part3.json" \
    --groups "$SYNTH_GROUPS" \
    > "$OUT/part3.md" 2> "$OUT/part3.log" &
  "$EVAL" "${common[@]}" "${cheap[@]}" --seconds 10 --csv "$OUT/part5.csv" --json "$OUT/part5.json" \
    --groups full-occlusion,out-of-view > "$OUT/part5.md" 2> "$OUT/part5.log" &
  "$EVAL" "${common[@]}" "${cheap[@]}" --csv "$OUT/part6.csv" --json "$OUT/part6.json" --plot "$OUT/drift60.png" \
    --groups drift60 > "$OUT/part6.md" 2> "$OUT/part6.log" &
  # lapar alone on the other two textures (rows labelled [opencv+surgt]).
  "$EVAL" "${common[@]}" --textures opencv,surgt --methods lapar --seconds 6 \
    --label " [opencv+surgt]" --csv "$OUT/part4.csv" --json "$OUT/part4.json" \
    --groups pan,tilt,diagonal,zoom,roll,shake,light,blur,noise,occlusion \
    > "$OUT/part4.md" 2> "$OUT/part4.log" &
fi
wait

# One table, in the evaluation's group order.
{
  echo "| group | method | within 24 px | median px | p95 px | δ_avg | tracking while > 24 px off | re-acquire frames (median / max) | drift px (median / max) | ms / frame |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  tail -q -n +2 "$OUT"/part*.csv | sort -t, -k1,1n | awk -F, '{
    median = ($8 == "nan" ? "-" : sprintf("%.2f", $8)); p95 = ($9 == "nan" ? "-" : sprintf("%.2f", $9))
    printf "| %s%s | %s | %.2f %% | %s | %s | %.3f | %.2f %% (%d) | %s | %s | %.2f |\n",
      $2, ($3 == 1 ? " *" : ""), $4, 100 * $7, median, p95, $10, 100 * $12, $11, $13, $14, $15
  }'
} | tee "$OUT/table.md"
echo "(* camera-motion class: the accuracy targets for camera motion apply)" | tee -a "$OUT/table.md"
PART=accuracy
if [ "${EVAL_PLAN:-full}" = tissue ]; then PART=tissue SIZE=640x480 SYNTH_SIZE=- SYNTH_MOTIONS=-; fi
python3 "$ROOT/bench/collect_results.py" --area anchors --part "$PART" \
  --command "EVAL_PLAN=${EVAL_PLAN:-full} bench/eval_anchors.sh $*" --started "$STARTED" \
  --load-start "$LOAD_START" --commit "$COMMIT" --set "plan=${EVAL_PLAN:-full}" \
  --set "seconds=$SECS" --set "size=$SIZE" --set "synth_size=$SYNTH_SIZE" \
  --set "synth_motions=$SYNTH_MOTIONS" "$OUT"/part*.json
echo "results in $OUT (table.md, part*.csv, part*.log with every failing anchor-frame, drift60.png)" >&2
