#!/usr/bin/env python3
"""Robust to the road: the paper's case over road seeds, per evaluation mode.

For each road.seed and each mode (one road as the paper, 16 roads, spectral)
run the paper's case with `qcar run`, take the reference (nominal) and robust
(A) designs, and measure A's reduction of mu(a_w) against the nominal design:

  - by the run's own Monte Carlo ("run" columns: on the job's road(s), or the
    spectral model for the spectral mode), and
  - on a yardstick common to every seed and mode ("fresh" columns): when the
    job schema accepts monte_carlo.roads = "fresh", the runs use it and the
    run's Monte Carlo is the yardstick; otherwise each design is evaluated
    with `qcar eval --mc N` on 64 time-domain roads that no optimisation saw
    (road.seed 4242, sample i on road i mod 64).

Prints the README table "Robust to the road" (markdown) and the coefficient
of variation of the reduction over seeds 1-4 and over all seeds.

Usage: bench/road_seeds.py [QCAR] [--seeds 1-8] [--mc 10000] [--k16-budget B]
Python 3 standard library only. A K = 16 run with budgets x 16 takes about
15-40 s on two cores; the whole table a few minutes.
"""
import json
import statistics
import subprocess
import sys

QCAR = "build/qcar"
SEEDS = list(range(1, 9))
MC = 10000
K16_BUDGET = 200460 * 16  # the paper's budgets x 16: the same optimizer iterations
YARD_SEED, YARD_ROADS = 4242, 64


def qcar(args, doc):
    p = subprocess.run([QCAR] + args, input=json.dumps(doc), capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("qcar %s failed: %s" % (" ".join(args), p.stderr.strip()))
    return json.loads(p.stdout)


def accepts(doc):
    p = subprocess.run([QCAR, "validate", "-"], input=json.dumps(doc), capture_output=True,
                       text=True)
    return p.returncode == 0


def merge(a, b):
    out = json.loads(json.dumps(a))
    for k, v in b.items():
        out[k] = merge(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


def design_arg(d):
    return ",".join("%s=%.17g" % (k, d[k]) for k in ("css", "kss", "cs1", "ks1"))


def cv(xs):
    return statistics.stdev(xs) / abs(statistics.mean(xs)) if len(xs) > 1 else float("nan")


def main():
    global QCAR, SEEDS, MC, K16_BUDGET
    args = sys.argv[1:]
    i = 0
    while i < len(args):
        if args[i] == "--seeds":
            lo, _, hi = args[i + 1].partition("-")
            SEEDS = list(range(int(lo), int(hi or lo) + 1))
            i += 2
        elif args[i] == "--mc":
            MC = int(args[i + 1])
            i += 2
        elif args[i] == "--k16-budget":
            K16_BUDGET = int(args[i + 1])
            i += 2
        else:
            QCAR = args[i]
            i += 1
    fresh = accepts({"monte_carlo": {"roads": "fresh"}})
    modes = [
        ("K = 1", {}),
        ("K = 16", {"road": {"realisations": 16}, "robust": {"budget": K16_BUDGET},
                    "deterministic": {"budget": K16_BUDGET}}),
        ("spectral", {"evaluation": "spectral"}),
    ]
    yard = {"road": {"seed": YARD_SEED, "realisations": YARD_ROADS}}
    rows = {}
    for name, extra in modes:
        for s in SEEDS:
            job = merge(extra, {"road": {"seed": s}})
            if fresh:
                job = merge(job, {"monte_carlo": {"roads": "fresh"}})
            res = qcar(["run", "-", "--quiet"], job)
            ref, rob = res["designs"]["reference"], res["designs"]["robust"]
            run_gain = 1 - rob["monte_carlo"]["aw_mean"] / ref["monte_carlo"]["aw_mean"]
            if fresh:
                gain, pf = run_gain, rob["monte_carlo"]["p_fail"]
                # In brackets: the same designs on the job's own road(s) (the
                # spectral model for spectral), as the paper would measure.
                own = dict(job)
                own["monte_carlo"] = {}
                ev = [qcar(["eval", "-", "--mc", str(MC), "--design", design_arg(d["design"])], own)
                      for d in (ref, rob)]
                run_gain = 1 - ev[1]["monte_carlo"]["aw_mean"] / ev[0]["monte_carlo"]["aw_mean"]
            else:
                ev = [qcar(["eval", "-", "--mc", str(MC), "--design", design_arg(d["design"])], yard)
                      for d in (ref, rob)]
                gain = 1 - ev[1]["monte_carlo"]["aw_mean"] / ev[0]["monte_carlo"]["aw_mean"]
                pf = ev[1]["monte_carlo"]["p_fail"]
            rows[(name, s)] = dict(gain=gain, run_gain=run_gain, pf=pf,
                                   run_pf=rob["monte_carlo"]["p_fail"], a=rob["design"],
                                   sims=res["cost"]["simulations"],
                                   secs=res["cost"]["wall_seconds"])
            print("%-9s seed %d: gain %.1f %% (run %.1f %%), Pf(A) %.1f %%, %d sims, %.1f s" % (
                name, s, 100 * gain, 100 * run_gain, 100 * pf, rows[(name, s)]["sims"],
                rows[(name, s)]["secs"]), file=sys.stderr)
    yard_text = ("run's own %d-sample Monte Carlo on fresh time-domain roads (monte_carlo.roads = "
                 "\"fresh\": a pool of 256 roads no optimizer saw) [%d samples on the job's own "
                 "road(s), the spectral model for spectral]" % (MC, MC) if fresh else
                 "%d-sample Monte Carlo on %d time-domain roads no run saw (road.seed %d) "
                 "[by the run's own Monte Carlo]" % (MC, YARD_ROADS, YARD_SEED))
    print("Reduction of mu(a_w) by A against the nominal design, measured by the %s; "
          "A's css / cs1; Pf(A) on the first yardstick." % yard_text)
    print()
    print("| road.seed | " + " | ".join(n for n, _ in modes) + " |")
    print("|---|" + "---|" * len(modes))
    for s in SEEDS:
        cells = []
        for name, _ in modes:
            r = rows[(name, s)]
            cells.append("%.1f %% [%.1f %%]; %.0f / %.0f; Pf %.1f %%" % (
                100 * r["gain"], 100 * r["run_gain"], r["a"]["css"], r["a"]["cs1"], 100 * r["pf"]))
        print("| %d | %s |" % (s, " | ".join(cells)))
    for label, seeds in (("CV, seeds 1-4", [s for s in SEEDS if s <= 4]), ("CV, all seeds", SEEDS)):
        cells = []
        for name, _ in modes:
            g = [rows[(name, s)]["gain"] for s in seeds]
            rg = [rows[(name, s)]["run_gain"] for s in seeds]
            cells.append("%.2f [%.2f]" % (cv(g), cv(rg)))
        print("| %s | %s |" % (label, " | ".join(cells)))
    cells = []
    for name, _ in modes:
        cells.append("%.0f sims, %.1f s" % (statistics.mean(rows[(name, s)]["sims"] for s in SEEDS),
                                            statistics.mean(rows[(name, s)]["secs"] for s in SEEDS)))
    print("| cost per run (mean) | %s |" % " | ".join(cells))


if __name__ == "__main__":
    main()
