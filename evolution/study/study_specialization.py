#!/usr/bin/env python3
"""The specialization study of Auerbach & Bongard (GECCO 2009, figs. 5-7) at small scale.

Runs `bblib-sim evolve` for regimes 1-4 (RUNS seeded runs each, BUDGET CPU minutes per run,
THREADS at once), appending one JSON line per run to OUT, then writes docs/results-
specialization.md: per regime the histogram of the specialization metric, the mean adaptation
rate with standard errors, split into specialized (< 5 % of steps with both front feet touching)
and general controllers.

  evolution/study/study_specialization.py --sim build/bin/bblib-sim --runs 5 --budget 2 \
      --threads 2 --out /tmp/spec.jsonl --doc docs/results-specialization.md
  evolution/study/study_specialization.py --report-only --out /tmp/spec.jsonl ...
"""
import argparse
import json
import math
import os
import subprocess
import sys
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


def run(args):
    for regime in args.regimes:
        cmd = [args.sim, "evolve", "--regime", str(regime), "--runs", str(args.runs),
               "--budget", str(args.budget), "--threads", str(args.threads),
               "--seed", str(args.seed), "--out", args.out, "--quiet"]
        if args.server:
            cmd += ["--server", args.server]
        print("+", " ".join(cmd), flush=True)
        start = time.time()
        subprocess.run(cmd, check=True)
        print(f"  regime {regime}: {time.time() - start:.0f} s wall", flush=True)


def report(args):
    rows = [json.loads(line) for line in open(args.out) if line.strip()]
    by_regime = {r: [x for x in rows if x["task"] == f"r{r}"] for r in REGIMES}
    out = []
    out.append("# Results: evolution of functional specialization (small scale)\n")
    out.append("Written by `evolution/study/study_specialization.py` from the JSON lines of "
               "`bblib-sim evolve` (docs/evolution.md has the method and every choice). "
               "The paper ran 100 runs of up to 30 CPU-hours per regime; here each run had "
               f"**{args.budget:g} CPU minutes**, seeds from {args.seed}, on this 2-core machine "
               "shared with other engineers' builds (the runs per regime are in the tables).\n")
    total_cpu = sum(x["cpu_seconds"] for x in rows)
    out.append(f"Runs in the file: {len(rows)}; CPU time {total_cpu / 60:.1f} min in all.\n")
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
    header = "| regime | " + " | ".join(
        f"{BINS[i] * 100:.0f}–{min(BINS[i + 1], 1) * 100:.0f} %" for i in range(len(BINS) - 1)) + " |"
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
    out.append("## Per run\n")
    out.append("| regime | seed | adaptation rate | last success | specialization | generations "
               "| evaluations | eval steps | easings | CPU s |")
    out.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r, xs in by_regime.items():
        for x in sorted(xs, key=lambda x: x["seed"]):
            s = f"{x['specialization'] * 100:.1f} %" if x["specialization_measured"] else "–"
            out.append(f"| {r} | {x['seed']} | {x['adaptation_rate']:.2f} m | "
                       f"{x['last_success_distance']:.2f} m | {s} | {x['generations']} | "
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
    p.add_argument("--regimes", type=int, nargs="+", default=[1, 2, 3, 4])
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--budget", type=float, default=2.0, help="CPU minutes per run")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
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
