#!/usr/bin/env bash
# The micro-benchmarks and the data checks that are not driven by eval_*.sh or
# render_vs_ffmpeg.sh, each area's JSON collected into bench/results/<area>.json:
#   motion   metrics_bench, hud_bench (1080p, single-threaded llvmpipe)
#   anchors  anchor_bench (one core)                                  -> part "cost"
#   tips     tips_bench (the tracker's working frame)                 -> part "bench"
#   gltf     gltf_conformance on the shared set, model_bench (1080p, single-threaded llvmpipe)
#   stereo   lapar calibrate on opencv-doc's chessboards (against OpenCV's own results), and
#            stereo_check on them and on SurgT
#
#   bench/run_benchmarks.sh [BUILD_DIR] [AREA...]     (env: MIN_TIME, default 0.3 s a benchmark;
#                                                      WARMUP, default 0.2 s; LAPAR_DATA)
# The warm-up keeps first-frame costs (shader compiles, llvmpipe's JIT) out of the GL figures.
# The GL benchmarks need a display: run under xvfb-run -a. Then python3 bench/benchmarks_doc.py.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
shift || true
AREAS=("$@")
[ ${#AREAS[@]} -gt 0 ] || AREAS=(motion anchors tips gltf stereo)
DATA=${LAPAR_DATA:-$ROOT/../shared/data}
MIN_TIME=${MIN_TIME:-0.3}
WARMUP=${WARMUP:-0.2}
WORK=$BUILD/bench_results
COMMIT=${LAPAR_COMMIT:-$(git -C "$ROOT" rev-parse --short HEAD)}  # the binaries' source
mkdir -p "$WORK"

need() {
  for t in "$@"; do
    [ -x "$BUILD/$t" ] || { echo "build $(basename "$t") first: cmake --build $BUILD --target $(basename "$t")" >&2; exit 1; }
  done
}

# gbench NAME [ENV...]: runs $BUILD/bench/NAME into $WORK/NAME.json.
gbench() {
  local name=$1; shift
  # shellcheck disable=SC2086
  env "$@" "$BUILD/bench/$name" $GBFLAGS --benchmark_out="$WORK/$name.json" --benchmark_out_format=json
}

# collect AREA PART COMMAND [--set K=V]... FILE...: the part's JSON with the run header.
collect() {
  local area=$1 part=$2 command=$3; shift 3
  python3 "$ROOT/bench/collect_results.py" --area "$area" --part "$part" --command "$command" \
    --started "$STARTED" --load-start "$LOAD_START" --commit "$COMMIT" \
    "$@"
}

GB=(--set "min_time=$MIN_TIME" --set "warmup=$WARMUP")  # a Google Benchmark part's settings
GBFLAGS="--benchmark_min_time=$MIN_TIME --benchmark_min_warmup_time=$WARMUP"
start() { STARTED=$(date -u +%Y-%m-%dT%H:%M:%SZ); LOAD_START=$(cat /proc/loadavg); }

motion() {
  need bench/metrics_bench bench/hud_bench
  start; gbench metrics_bench
  collect motion metrics "metrics_bench $GBFLAGS" "${GB[@]}" "$WORK/metrics_bench.json"
  start; gbench hud_bench LP_NUM_THREADS=0
  collect motion hud "LP_NUM_THREADS=0 xvfb-run -a hud_bench $GBFLAGS" \
    "${GB[@]}" "$WORK/hud_bench.json"
}

anchors() {
  need bench/anchor_bench
  start; gbench anchor_bench
  collect anchors cost "anchor_bench $GBFLAGS" "${GB[@]}" "$WORK/anchor_bench.json"
}

tips() {
  need bench/tips_bench
  start; gbench tips_bench
  collect tips bench "tips_bench $GBFLAGS" "${GB[@]}" "$WORK/tips_bench.json"
}

gltf() {
  need bench/gltf_conformance bench/model_bench
  start
  "$BUILD/bench/gltf_conformance" --root "$DATA/gltf-samples" --json "$WORK/gltf_conformance.json" \
    --commit "$COMMIT" > "$WORK/gltf_conformance.txt"
  collect gltf conformance "gltf_conformance --root ../shared/data/gltf-samples" \
    "$WORK/gltf_conformance.json"
  start; gbench model_bench LP_NUM_THREADS=0
  collect gltf drawing "LP_NUM_THREADS=0 xvfb-run -a model_bench $GBFLAGS" \
    "${GB[@]}" "$WORK/model_bench.json"
}

stereo() {
  need lapar bench/stereo_check
  local d=$DATA/opencv-samples s=$DATA/surgt-stereo
  start
  mkdir -p "$WORK/stereo"
  "$BUILD/lapar" calibrate --images "$d/left[0-9][0-9].jpg" --board 9x6 --square-mm 25 \
    -o "$WORK/stereo/mono.yml" > "$WORK/stereo/calibrate.txt" 2>&1
  "$BUILD/lapar" calibrate --images "$d/left[0-9][0-9].jpg" --right "$d/right[0-9][0-9].jpg" \
    --board 9x6 --square-mm 25 -o "$WORK/stereo/stereo.yml" >> "$WORK/stereo/calibrate.txt" 2>&1
  python3 "$ROOT/bench/calibration_json.py" "mono=$WORK/stereo/mono.yml" \
    "stereo=$WORK/stereo/stereo.yml" "opencv_left=$d/left_intrinsics.yml" \
    "opencv_stereo=$d/intrinsics.yml" > "$WORK/stereo/calibrations.json"
  "$BUILD/bench/stereo_check" "$WORK/stereo/stereo.yml" "$d/left01.jpg" --right "$d/right01.jpg" \
    --out "$WORK/stereo" > "$WORK/stereo/opencv01.json"
  "$BUILD/bench/stereo_check" "$WORK/stereo/stereo.yml" "$d/left03.jpg" --right "$d/right03.jpg" \
    --out "$WORK/stereo" > "$WORK/stereo/opencv03.json"
  for f in 0 9; do
    "$BUILD/bench/stereo_check" "$s/calibration.yaml" "$s/video.mp4" --frame "$f" \
      --out "$WORK/stereo" > "$WORK/stereo/surgt$f.json"
  done
  collect stereo calibration "lapar calibrate --images 'left[0-9][0-9].jpg' [--right \
'right[0-9][0-9].jpg'] --board 9x6 --square-mm 25 (opencv-doc)" "$WORK/stereo/calibrations.json"
  collect stereo rectification "stereo_check CALIB VIDEO [--right VIDEO2] [--frame N]" \
    "$WORK/stereo/opencv01.json" "$WORK/stereo/opencv03.json" "$WORK/stereo/surgt0.json" \
    "$WORK/stereo/surgt9.json"
}

for area in "${AREAS[@]}"; do
  case "$area" in
    motion|anchors|tips|gltf|stereo) "$area" ;;
    *) echo "unknown area $area (motion anchors tips gltf stereo)" >&2; exit 2 ;;
  esac
done
