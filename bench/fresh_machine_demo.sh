#!/usr/bin/env bash
# Times what a new user does on a fresh Debian 12 machine: `git clone` of this repository, then
# `./run demo` (apt included), until out/demo.mp4 exists. The machine is a debootstrap minbase
# chroot with git added, made once (not timed) and copied for each run. Writes the stages
# (clone, packages, build, synth, media, render) to bench/results/setup.json.
#
#   sudo bench/fresh_machine_demo.sh [WORKDIR]     (default /tmp/lapar-fresh; KEEP=1 keeps the
#                                                   used machine for a look afterwards)
#
# Needs root, debootstrap and the Debian archive; the repository's committed HEAD is cloned.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${1:-/tmp/lapar-fresh}
TEMPLATE=$WORK/template
MACHINE=$WORK/machine
[ "$(id -u)" -eq 0 ] || { echo "fresh_machine_demo.sh: needs root (chroot, mounts)" >&2; exit 1; }
command -v debootstrap >/dev/null || { echo "fresh_machine_demo.sh: apt-get install debootstrap" >&2; exit 1; }

if [ ! -x "$TEMPLATE/usr/bin/git" ]; then
  echo "Making a minimal Debian 12 in $TEMPLATE (once)..." >&2
  rm -rf "$TEMPLATE"
  debootstrap --variant=minbase --include=git,ca-certificates bookworm "$TEMPLATE" \
    http://deb.debian.org/debian >"$WORK.debootstrap.log" 2>&1 ||
    { tail -n 20 "$WORK.debootstrap.log" >&2; exit 1; }
  # The same archives as an installed Debian 12 (updates and security), when this host has them.
  if [ -f /etc/apt/sources.list.d/debian.sources ]; then
    cp /etc/apt/sources.list.d/debian.sources "$TEMPLATE/etc/apt/sources.list.d/"
    rm -f "$TEMPLATE/etc/apt/sources.list"
  fi
fi

rm -rf "$MACHINE"
cp -a "$TEMPLATE" "$MACHINE"
cp /etc/resolv.conf "$MACHINE/etc/"
mkdir -p "$MACHINE/mnt/src"
unmount() { for m in mnt/src proc dev sys; do umount "$MACHINE/$m" 2>/dev/null || true; done; }
trap unmount EXIT
mount --bind "$ROOT" "$MACHINE/mnt/src"
mount -t proc proc "$MACHINE/proc"
mount --bind /dev "$MACHINE/dev"
mount --bind /sys "$MACHINE/sys"

# Inside: every output line prefixed with the seconds since the clone began (bash's
# EPOCHREALTIME, no process per line, so the timer never slows the output it reads).
cat >"$MACHINE/root/timed_demo.sh" <<'EOF'
#!/bin/bash
cd /root
git config --global --add safe.directory /mnt/src
start=$EPOCHREALTIME
stamp() { while IFS= read -r line; do echo "$EPOCHREALTIME $start $line"; done; }
{ echo "==> clone"; git clone -q /mnt/src lapar && cd lapar && ./run demo 2>&1; echo "==> exit $?"; } | stamp
EOF
STARTED=$(date -u +%Y-%m-%dT%H:%M:%SZ)
LOAD_START=$(cut -d' ' -f1-3 /proc/loadavg)
LOG=$WORK/demo.log
echo "Timing git clone + ./run demo in $MACHINE (log: $LOG)..." >&2
chroot "$MACHINE" /bin/bash /root/timed_demo.sh >"$LOG" 2>&1 || true
DEMO_SIZE=$(stat -c %s "$MACHINE/root/lapar/out/demo.mp4" 2>/dev/null || echo 0)

python3 - "$LOG" "$DEMO_SIZE" >"$WORK/stages.json" <<'EOF'
import json, sys
log, demo_size = sys.argv[1], int(sys.argv[2])
stages, exit_code, last = [], None, 0.0
for line in open(log, errors="replace"):
    parts = line.rstrip("\n").split(" ", 2)
    if len(parts) < 3:
        continue
    t = float(parts[0]) - float(parts[1])
    last = t
    text = parts[2]
    if text.startswith("==> exit "):
        exit_code = int(text.split()[2])
    elif text.startswith("==> "):
        stages.append({"stage": text[4:], "start_s": round(t, 1)})
for a, b in zip(stages, stages[1:] + [{"start_s": round(last, 1)}]):
    a["seconds"] = round(b["start_s"] - a["start_s"], 1)
json.dump({"stages": stages, "total_s": round(last, 1), "exit_code": exit_code,
           "demo_mp4_bytes": demo_size}, sys.stdout, indent=1)
EOF
python3 "$ROOT/bench/collect_results.py" --area setup --part fresh_demo \
  --command "sudo bench/fresh_machine_demo.sh" --started "$STARTED" --load-start "$LOAD_START" \
  "$WORK/stages.json"
cat "$WORK/stages.json"
[ "${KEEP:-0}" = 1 ] || { unmount; rm -rf "$MACHINE"; }
