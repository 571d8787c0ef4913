#!/usr/bin/env bash
# bench/optimizers.sh - the robust-phase optimizers side by side (README,
# "Optimizers"): moqpso, moqpso2 and nsga2 on ZDT1, 2, 3, 4, 6 (ZDT5 is a
# binary-string problem, which qcar does not offer) with 25,000 evaluations
# (NSGA-II: population 100; MOQPSO: its default swarm of 40), over the job
# seeds 1000-1004, through `qcar run`.
# Prints per problem and algorithm the median (min-max) over the seeds of the
# hypervolume (raw objectives, reference (1, 1)) and of the IGD against the
# 1000-point true front (qc_zdt_front) - the numbers the result document's
# "indicators" block carries.
#
#   bench/optimizers.sh [--quick] [--suspension] [--pagmo] [--seeds N]
#
#   --quick       2 seeds, ZDT1 and ZDT4 only (a smoke run)
#   --seeds N     the first N seeds of 1000.. (default 5)
#   --suspension  also the paper's case: {} with road.seed 1 and the job seed
#                 varied, default budget (200,460 simulations per robust
#                 phase); prints the best feasible mean a_w (min f1 over the
#                 feasible front) and the hypervolume of the feasible front
#                 with both objectives scaled by the range of all runs'
#                 feasible fronts together (reference (1.1, 1.1)), so the
#                 column is comparable between algorithms.
#   --pagmo       also pagmo2's nsga2 (Deb settings: cr 0.9, eta_c 20,
#                 m 1/n, eta_m 20) on the same problems and seeds, built from
#                 bench/pagmo_zdt.cpp against libpagmo-dev
#                 (apt-get install libpagmo-dev) and qccore's indicators.
#
# Needs a build (scripts/build.sh; QCAR_BUILD=dir to use another) and
# python3 for the statistics. Runs one job at a time (ZDT runs are serial and
# take well under a second each).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${QCAR_BUILD:-build}
qcar=$build/qcar
[ -x "$qcar" ] || { echo "no $qcar: run scripts/build.sh first" >&2; exit 1; }

quick=0 susp=0 pagmo=0 nseeds=5
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --suspension) susp=1 ;;
    --pagmo) pagmo=1 ;;
    --seeds) nseeds=$2; shift ;;
    -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
problems="zdt1 zdt2 zdt3 zdt4 zdt6"
if [ $quick = 1 ]; then problems="zdt1 zdt4"; nseeds=2; fi
seeds=$(seq 1000 $((1000 + nseeds - 1)))
algs="moqpso moqpso2 nsga2"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for p in $problems; do
  for a in $algs; do
    for s in $seeds; do
      # NSGA-II: population 100 (the issue's setting); MOQPSO: its default
      # swarm of 40 (the issue's "MOQPSO today" column), the same budget.
      np=40; [ "$a" = nsga2 ] && np=100
      echo "{\"problem\":\"$p\",\"seed\":$s,\"robust\":{\"algorithm\":\"$a\",\"particles\":$np,\"budget\":25000}}" |
        "$qcar" run - --quiet --threads 1 > "$tmp/zdt.$p.$a.$s.json"
    done
  done
done

if [ $pagmo = 1 ]; then
  exe=$build/bench/pagmo_zdt
  mkdir -p "$build/bench"
  if [ ! -x "$exe" ] || [ bench/pagmo_zdt.cpp -nt "$exe" ] || [ "$build/core/libqccore.a" -nt "$exe" ]; then
    if [ ! -e /usr/include/pagmo/pagmo.hpp ]; then
      echo "--pagmo: pagmo2 headers not found (apt-get install -y libpagmo-dev)" >&2
      exit 1
    fi
    g++ -std=c++17 -O2 -Icore bench/pagmo_zdt.cpp "$build/core/libqccore.a" -lpagmo -ltbb \
      -lboost_serialization -lpthread -o "$exe"
  fi
  for p in $problems; do
    for s in $seeds; do "$exe" "$p" "$s" >> "$tmp/pagmo.tsv"; done
  done
fi

if [ $susp = 1 ]; then
  for a in $algs; do
    for s in $seeds; do
      echo "{\"seed\":$s,\"road\":{\"seed\":1}}" |
        python3 -c "import json,sys; j=json.load(sys.stdin); j['robust']={'algorithm':'$a'}; print(json.dumps(j))" |
        "$qcar" run - --quiet > "$tmp/susp.$a.$s.json" 2>> "$tmp/susp.err" # warnings
    done
  done
fi

python3 - "$tmp" "$problems" "$algs" "$nseeds" <<'EOF'
import glob, json, os, statistics, sys
tmp, problems, algs, nseeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), int(sys.argv[4])

def cell(v, fmt):
    if not v:
        return "-"
    return f"{fmt % statistics.median(v)} ({fmt % min(v)}-{fmt % max(v)})"

def runs(kind, p, a):
    out = []
    for f in sorted(glob.glob(f"{tmp}/{kind}.{p}.{a}.*.json") if p else glob.glob(f"{tmp}/{kind}.{a}.*.json")):
        out.append(json.load(open(f)))
    return out

pag = {}
if os.path.exists(f"{tmp}/pagmo.tsv"):
    for line in open(f"{tmp}/pagmo.tsv"):
        p, s, hv, igd = line.split()
        pag.setdefault(p, []).append((float(hv), float(igd)))

cols = algs + (["pagmo nsga2"] if pag else [])
print(f"ZDT, 25,000 evaluations (NSGA-II population 100, MOQPSO 40 particles), seeds 1000-{999 + nseeds}: median (min-max)")
print("HV: raw objectives, reference (1, 1); IGD: against the 1000-point true front.")
print("ZDT5 is binary-coded and not offered.")
same2 = None
for what, key, fmt in (("HV", "hypervolume", "%.4f"), ("IGD", "igd", "%.5f")):
    print()
    print("| problem | " + " | ".join(f"{c} {what}" for c in cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for p in problems:
        row = [p.upper()]
        for a in algs:
            rs = runs("zdt", p, a)
            row.append(cell([r["indicators"][key] for r in rs], fmt))
            if a == "moqpso2":
                base = runs("zdt", p, "moqpso")
                s = [x["pareto"] == y["pareto"] for x, y in zip(rs, base)]
                same2 = (same2 if same2 is not None else True) and all(s)
        if pag:
            row.append(cell([v[0 if key == "hypervolume" else 1] for v in pag.get(p, [])], fmt))
        print("| " + " | ".join(row) + " |")
if same2:
    print("\nmoqpso2 gave exactly the fronts of moqpso: the improved variant is not in this build.")

if glob.glob(f"{tmp}/susp.*.json"):
    allr = {a: runs("susp", None, a) for a in algs}
    feas = [q for a in algs for r in allr[a] for q in r["pareto"] if q["feasible"]]
    lo = [min(q["f1"] for q in feas), min(q["f2"] for q in feas)]
    hi = [max(q["f1"] for q in feas), max(q["f2"] for q in feas)]

    def hv(front):
        pts = sorted(((q["f1"] - lo[0]) / (hi[0] - lo[0]), (q["f2"] - lo[1]) / (hi[1] - lo[1]))
                     for q in front if q["feasible"])
        area, best2 = 0.0, 1.1
        for x, y in pts:
            if x < 1.1 and y < best2:
                area += (1.1 - x) * (best2 - y)
                best2 = y
        return area

    print()
    print(f"Suspension ({{}} with road.seed 1, default budget), seeds 1000-{999 + nseeds}: median (min-max)")
    print("best mu(a_w): min f1 over the feasible front (m/s^2); HV: feasible front scaled by the")
    print("range of every run's feasible front together, reference (1.1, 1.1).")
    print()
    print("| algorithm | best feasible mu(a_w) | HV | front size | robust simulations |")
    print("|---|---|---|---|---|")
    for a in algs:
        rs = allr[a]
        best = [min(q["f1"] for q in r["pareto"] if q["feasible"]) for r in rs if any(q["feasible"] for q in r["pareto"])]
        sims = [r["history"][-1]["simulations"] for r in rs] if rs and "history" in rs[0] else []
        print(f"| {a} | {cell(best, '%.5f')} | {cell([hv(r['pareto']) for r in rs], '%.4f')} | "
              f"{cell([len(r['pareto']) for r in rs], '%d')} | {cell(sims, '%d')} |")
EOF
