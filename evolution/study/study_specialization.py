#!/usr/bin/env python3
"""The specialization study of Auerbach & Bongard (GECCO 2009, figs. 5-7) at small scale.

Runs `bblib-sim evolve --runs 1` for regimes 1-4 (RUNS seeded runs each, BUDGET CPU minutes per
run, THREADS processes at once) round-robin over the regimes (seed S of every regime, then S+1,
...), appending one JSON line per run to OUT as it ends; runs already in OUT are skipped (resume).
Then writes docs/results-specialization.md: per regime the histogram of the specialization
metric, the mean adaptation rate with standard errors, split into specialized (< 5 % of steps
with both front feet touching) and general controllers; with --sensors also the sensor
experiments a-i (fig. 9).

  evolution/study/study_specialization.py --sim build/bin/bblib-sim --runs 5 --budget 2 \
      --threads 2 --out /tmp/spec.jsonl --doc docs/results-specialization.md
  evolution/study/study_specialization.py --report-only --out /tmp/spec.jsonl ...
  ... --stop-starting-at 11:00   # start no run after 11:00 UTC
"""
import argparse
import datetime
import json
import math
import os
import subprocess
import sys
import threading
import time

REGIMES = {
    1: "front segment raised 90 deg, target in front",
    2: "flat, target in front",
    3: "flat, target 2 m away",
    4: "flat, target in front, + 2 body-joint angle sensors",
}
BINS = [0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 1.0001]


def mean_se(values):
    if not values:
        return None, None
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, None
    var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
    return m, math.sqrt(var / len(values))


def fmt(m, se, unit=" m"):
    if m is None:
        return "–"
    return f"{m:.2f}{unit}" + (f" ± {se:.2f}" if se is not None else " (one run)")


def jobs(args):
    """(label, regime, sensors letter, seed) round-robin over the tasks: seed S for every task,
    then S+1, ..., so that a study cut short by the wall clock has runs of every task."""
    tasks = [(f"r{r}", r, "") for r in args.regimes] + [(e, 2, e) for e in args.sensors]
    return [(label, regime, letter, args.seed + i)
            for i in range(args.runs) for (label, regime, letter) in tasks]


def run(args):
    done = set()
    if os.path.exists(args.out):
        for line in open(args.out):
            if line.strip():
                x = json.loads(line)
                done.add((x["task"], x["seed"]))
    todo = [j for j in jobs(args) if (j[0], j[3]) not in done]
    print(f"{len(todo)} runs to do ({len(done)} already in {args.out}), "
          f"{args.budget:g} CPU min each, {args.threads} at once", flush=True)
    deadline = None
    if args.stop_starting_at:
        hh, mm = (int(v) for v in args.stop_starting_at.split(":"))
        now = datetime.datetime.now(datetime.timezone.utc)
        deadline = now.replace(hour=hh, minute=mm, second=0, microsecond=0)
    lock = threading.Lock()
    queue = list(todo)
    failures = []

    def worker():
        while True:
            with lock:
                if not queue:
                    return
                late = deadline and datetime.datetime.now(datetime.timezone.utc) >= deadline
                if late or (args.stop_file and os.path.exists(args.stop_file)):
                    print(f"  {time.strftime('%H:%M:%S', time.gmtime())}: {len(queue)} runs "
                          "not started (--stop-starting-at / --stop-file)", flush=True)
                    queue.clear()
                    return
                label, regime, letter, seed = queue.pop(0)
            cmd = [args.sim, "evolve", "--regime", str(regime), "--runs", "1",
                   "--budget", str(args.budget), "--threads", "1", "--seed", str(seed),
                   "--quiet"]
            if letter:
                cmd += ["--sensors", letter]
            if args.server:
                cmd += ["--server", args.server]
            start = time.time()
            proc = subprocess.run(cmd, capture_output=True, text=True)
            with lock:
                if proc.returncode != 0:
                    failures.append((label, seed))
                    print(f"  {label} seed {seed}: exit {proc.returncode}: {proc.stderr.strip()}",
                          flush=True)
                    continue
                # One JSON line per run, appended as soon as the run ends (a partial file is a
                # valid input for --report-only).
                with open(args.out, "a") as f:
                    f.write(proc.stdout.strip() + "\n")
                x = json.loads(proc.stdout)
                unmeasured = "" if x["specialization_measured"] else " (unmeasured)"
                print(f"  {time.strftime('%H:%M:%S', time.gmtime())} {label} seed {seed}: "
                      f"target {x['adaptation_rate']:.2f} m, specialization "
                      f"{x['specialization']:.3f}{unmeasured}, "
                      f"{x['generations']} generations, {x['cpu_seconds']:.0f} s CPU, "
                      f"{time.time() - start:.0f} s wall", flush=True)

    threads = [threading.Thread(target=worker) for _ in range(args.threads)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if failures:
        print("failed runs:", failures, flush=True)


def report(args):
    rows = [json.loads(line) for line in open(args.out) if line.strip()]
    by_regime = {r: [x for x in rows if x["task"] == f"r{r}"] for r in REGIMES}
    out = []
    budgets = sorted({round(x["cpu_seconds"] / 60, 1) for x in rows})
    out.append("# Results: evolution of functional specialization (small scale)\n")
    out.append("Written by `evolution/study/study_specialization.py` from the JSON lines of "
               "`bblib-sim evolve` (docs/evolution.md has the method and every choice). "
               "The paper ran 100 runs of up to 30 CPU-hours per regime; here each run had "
               f"**{args.budget:g} CPU minutes** (measured: "
               + (f"{budgets[0]:g}" if budgets[0] == budgets[-1] else
                  f"{budgets[0]:g}–{budgets[-1]:g}")
               + f" min), seeds from {args.seed}, "
               "on this 2-core machine "
               "shared with other engineers' builds (the runs per regime are in the tables).\n")
    total_cpu = sum(x["cpu_seconds"] for x in rows)
    n_sensor = sum(1 for x in rows if not x["task"].startswith("r"))
    split = f" ({len(rows) - n_sensor} of regimes 1–4, {n_sensor} sensor experiments)" \
        if n_sensor else ""
    out.append(f"Runs in the file: {len(rows)}{split}; CPU time {total_cpu / 60:.1f} min in "
               "all.\n")
    out.append("## Adaptation rate (target distance at the end of training; figs. 5 and 7)\n")
    out.append("Specialized: < 5 % of the time steps before the grasp with both front touch "
               "sensors firing. Runs that never succeeded have no specialization measure and "
               "are counted as 'never succeeded' (their adaptation rate is the start "
               "distance).\n")
    out.append("| regime | conditions | runs | never succeeded | mean adaptation rate (all) | "
               "specialized: n, mean ± SE | general: n, mean ± SE | generations (mean) |")
    out.append("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r, xs in by_regime.items():
        if not xs:
            continue
        measured = [x for x in xs if x["specialization_measured"]]
        spec = [x["adaptation_rate"] for x in measured if x["specialization"] < 0.05]
        gen = [x["adaptation_rate"] for x in measured if x["specialization"] >= 0.05]
        m_all, se_all = mean_se([x["adaptation_rate"] for x in xs])
        m_s, se_s = mean_se(spec)
        m_g, se_g = mean_se(gen)
        g_mean = sum(x["generations"] for x in xs) / len(xs)
        out.append(f"| {r} | {REGIMES[r]} | {len(xs)} | {len(xs) - len(measured)} | "
                   f"{fmt(m_all, se_all)} | {len(spec)}, {fmt(m_s, se_s)} | "
                   f"{len(gen)}, {fmt(m_g, se_g)} | {g_mean:.0f} |")
    out.append("")
    out.append("## Specialization metric (fig. 6)\n")
    out.append("Share of time steps before the grasp with both front feet touching, per "
               "successful run; counts per bin.\n")
    labels = [f"{BINS[i] * 100:.0f}–{min(BINS[i + 1], 1) * 100:.0f} %"
              for i in range(len(BINS) - 1)]
    header = "| regime | " + " | ".join(labels) + " |"
    out.append(header)
    out.append("| --- " * len(BINS) + "|")
    for r, xs in by_regime.items():
        if not xs:
            continue
        counts = [0] * (len(BINS) - 1)
        for x in xs:
            if not x["specialization_measured"]:
                continue
            for i in range(len(BINS) - 1):
                if BINS[i] <= x["specialization"] < BINS[i + 1]:
                    counts[i] += 1
        out.append(f"| {r} | " + " | ".join(str(c) for c in counts) + " |")
    out.append("")
    sensor_rows = [x for x in rows if not x["task"].startswith("r")]
    if sensor_rows:
        out.append("## Sensor experiments a–i (fig. 9; regime-2 conditions, mutation 10/288; "
                   "see the notes for the scale)\n")
        out.append("| experiment | runs | never succeeded | mean adaptation rate ± SE | "
                   "specialized (< 5 %) | generations (mean) |")
        out.append("| --- | --- | --- | --- | --- | --- |")
        for e in sorted({x["task"] for x in sensor_rows}):
            xs = [x for x in sensor_rows if x["task"] == e]
            measured = [x for x in xs if x["specialization_measured"]]
            m, se = mean_se([x["adaptation_rate"] for x in xs])
            n_spec = sum(1 for x in measured if x["specialization"] < 0.05)
            g_mean = sum(x["generations"] for x in xs) / len(xs)
            out.append(f"| {e} | {len(xs)} | {len(xs) - len(measured)} | {fmt(m, se)} | "
                       f"{n_spec} of {len(measured)} | {g_mean:.0f} |")
        out.append("")
    out.append("## Per run\n")
    out.append("| regime / experiment | seed | adaptation rate | last success | specialization "
               "| generations "
               "| evaluations | eval steps | easings | CPU s |")
    out.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for x in sorted(rows, key=lambda x: (not x["task"].startswith("r"), x["task"], x["seed"])):
        r = x["task"][1:] if x["task"].startswith("r") else x["task"]
        s = f"{x['specialization'] * 100:.1f} %" if x["specialization_measured"] else "–"
        last = f"{x['last_success_distance']:.2f} m" if x["last_success_distance"] >= 0 else "–"
        out.append(f"| {r} | {x['seed']} | {x['adaptation_rate']:.2f} m | "
                   f"{last} | {s} | {x['generations']} | "
                   f"{x['evaluations']} | {x['eval_steps']} | {x['easings']} | "
                   f"{x['cpu_seconds']:.0f} |")
    out.append("")
    if args.notes and os.path.exists(args.notes):
        out.append(open(args.notes).read())
    with open(args.doc, "w") as f:
        f.write("\n".join(out) + "\n")
    print("wrote", args.doc)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--sim", default="build/bin/bblib-sim")
    p.add_argument("--regimes", type=int, nargs="*", default=[1, 2, 3, 4],
                   help="regimes to run (none: only --sensors)")
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--budget", type=float, default=2.0, help="CPU minutes per run")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sensors", nargs="*", default=[],
                   help="sensor experiments a..i (regime-2 conditions) to run as well")
    p.add_argument("--stop-starting-at", default="",
                   help="HH:MM UTC: start no run after this (running runs finish)")
    p.add_argument("--stop-file", default="",
                   help="start no run once this file exists (running runs finish)")
    p.add_argument("--server", default="")
    p.add_argument("--out", default="/tmp/specialization.jsonl")
    p.add_argument("--doc", default="docs/results-specialization.md")
    p.add_argument("--notes", default="", help="a markdown file appended (what the runs show)")
    p.add_argument("--report-only", action="store_true")
    args = p.parse_args()
    if not args.report_only:
        run(args)
    report(args)


if __name__ == "__main__":
    sys.exit(main())
