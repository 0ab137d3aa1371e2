#!/usr/bin/env python3
"""Collects one bench run's JSON files into bench/results/<area>.json (one part of the area).

    collect_results.py --area AREA --part PART --command CMD [--started ISO] [--load-start L]
                       [--commit HASH] [--set KEY=VALUE ...] FILE...

Each FILE is a program's --json output, Google Benchmark's --benchmark_out JSON, or any JSON
object. The part gets a run header (the driver's command, start time, commit, machine) and the
files' contents; other parts of the area's file are kept. Google Benchmark's per-machine noise
(caches, host name) is dropped to keep the file small. Python standard library only.
"""
import argparse
import datetime
import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
GBENCH_DROPPED = {"family_index", "per_family_instance_index", "threads", "repetition_index",
                  "run_name"}


def cpu_model():
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def load_average():
    try:
        return [float(x) for x in pathlib.Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return []


def git_commit():
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def slim(doc):
    """Google Benchmark output without what only describes the host's caches and name."""
    if not isinstance(doc, dict) or "benchmarks" not in doc:
        return doc
    context = {k: v for k, v in doc.get("context", {}).items() if k not in ("caches", "host_name")}
    benches = [{k: v for k, v in b.items() if k not in GBENCH_DROPPED} for b in doc["benchmarks"]]
    return {"program": pathlib.Path(context.get("executable", "")).name, "context": context,
            "benchmarks": benches}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--area", required=True)
    ap.add_argument("--part", required=True)
    ap.add_argument("--command", required=True, help="the driver's command line")
    ap.add_argument("--started", help="UTC start time (default: now)")
    ap.add_argument("--load-start", help="/proc/loadavg at the start (default: now)")
    ap.add_argument("--commit", help="default: git rev-parse --short HEAD")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting of the run to record (plan, repeats...)")
    ap.add_argument("--results", default=str(ROOT / "bench" / "results"))
    ap.add_argument("files", nargs="+")
    args = ap.parse_args(argv)

    runs = []
    for name in args.files:
        try:
            runs.append(slim(json.loads(pathlib.Path(name).read_text())))
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"collect_results: {name}: {e}")
    settings = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            sys.exit(f"collect_results: --set {item}: expected KEY=VALUE")
        settings[key] = value
    load = ([float(x) for x in args.load_start.split()[:3]] if args.load_start
            else load_average())
    started = args.started or datetime.datetime.now(datetime.timezone.utc).strftime(
        "%Y-%m-%dT%H:%M:%SZ")
    header = {"command": args.command, "date_utc": started,
              "commit": args.commit if args.commit is not None else git_commit(),
              "machine": {"nproc": os.cpu_count(), "cpu": cpu_model(),
                          "load_average_start": load},
              "settings": settings}

    out = pathlib.Path(args.results) / f"{args.area}.json"
    area = {"area": args.area, "parts": {}}
    if out.exists():
        try:
            area = json.loads(out.read_text())
        except json.JSONDecodeError as e:
            sys.exit(f"collect_results: {out}: {e}")
    area["parts"][args.part] = {"run": header, "runs": runs}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(area, indent=1, sort_keys=True) + "\n")
    print(f"collect_results: {out} ({args.part}: {len(runs)} files, "
          f"{out.stat().st_size // 1024} KB)", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
