#!/usr/bin/env bash
# robust.objectives (issue 20 section 3): the front of [aw mean, dtl mean]
# is the comfort - road-holding trade-off (>= 20 feasible points, f1 up as f2
# goes down); every front point's objectives equal the moments `qcar eval
# --taylor` computes for its design on its own (a separate code path: the
# eval document's ride moments, core/ridetrack.c), for moqpso, moqpso2 and
# nsga2, spectral and on K = 2 time-domain roads; the paper's pair spelled
# out normalises to {}'s job; bad lists are refused with their paths.
# Usage: test_objectives.sh PATH/TO/qcar
set -u
QCAR=${1:?usage: test_objectives.sh QCAR}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); [ -n "${QCTEST_VERBOSE:-}" ] && echo "PASS: $1"; return 0; }
ko() { fail=$((fail + 1)); echo "FAIL: $1"; }
check() { if eval "$2"; then ok "$1"; else ko "$1"; fi; }

# check_front NAME JOB MINFEASIBLE: run JOB, then compare every 7th front
# point's objective values with qcar eval --taylor of its design (relative
# 1e-12: the same doubles through two assemblies; measured equal to the bit).
check_front() {
  local name=$1 job=$2 min=$3
  printf '%s' "$job" >"$tmp/$name.json"
  if ! "$QCAR" run "$tmp/$name.json" --quiet >"$tmp/$name.out" 2>"$tmp/$name.err"; then
    # feasible: false exits 0 too; anything else is a failure
    ko "$name: qcar run failed: $(head -c 300 "$tmp/$name.err")"
    return
  fi
  python3 - "$tmp/$name.out" "$min" >"$tmp/$name.check" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); need = int(sys.argv[2])
ob = d.get("objectives")
assert ob and len(ob) == 2, "no objectives block"
n0, n1 = ob[0]["name"], ob[1]["name"]
front = d["pareto"]
feas = [p for p in front if p["feasible"]]
print("feasible", len(feas))
assert len(feas) >= need, "only %d feasible front points" % len(feas)
for p in front:
    assert p[n0] == p["f1"] and p[n1] == p["f2"], "named keys differ from f1, f2"
    assert "aw_std" not in p or "aw_std" in (n0, n1), "aw_std beside objectives of one's choice"
s = sorted(feas, key=lambda p: p["f1"])
for a, b in zip(s, s[1:]):
    assert b["f1"] >= a["f1"] and b["f2"] <= a["f2"], "the feasible front does not trade"
assert s[-1]["f1"] > s[0]["f1"] and s[-1]["f2"] < s[0]["f2"], "no trade-off"
for i, p in enumerate(front):
    if i % 7 == 0:
        x = p["design"]
        print("eval css=%r,kss=%r,cs1=%r,ks1=%r %s %s %r %r" % (x["css"], x["kss"], x["cs1"], x["ks1"],
              n0, n1, p["f1"], p["f2"]))
PY
  if [ $? -ne 0 ]; then ko "$name: $(tail -1 "$tmp/$name.check")"; return; fi
  ok "$name: $(head -1 "$tmp/$name.check") front points, they trade"
  local bad=0
  while read -r _ design n0 n1 f1 f2; do
    "$QCAR" eval "$tmp/$name.json" --design "$design" --taylor >"$tmp/e.json" 2>/dev/null || { bad=1; break; }
    python3 - "$tmp/e.json" "$n0" "$n1" "$f1" "$f2" <<'PY' || bad=1
import json, sys
t = json.load(open(sys.argv[1]))["taylor"]
def val(name):
    out, stat = name.rsplit("_", 1)
    if stat == "mean": return t[out + "_mean"]
    s = t[out + "_std"]
    return s if stat == "std" else s * s
for name, f in ((sys.argv[2], float(sys.argv[4])), (sys.argv[3], float(sys.argv[5]))):
    v = val(name)
    if abs(v - f) > 1e-12 * abs(v):
        sys.exit("%s: front %r, eval %r" % (name, f, v))
PY
  done < <(grep '^eval ' "$tmp/$name.check")
  check "$name: front objectives equal qcar eval --taylor of the designs" '[ $bad -eq 0 ]'
}

OBJ='"objectives":[{"output":"aw","stat":"mean"},{"output":"dtl","stat":"mean"}]'
# The bar: spectral, the paper's budgets otherwise (a few seconds).
check_front spectral "{\"evaluation\":\"spectral\",\"robust\":{$OBJ},\"monte_carlo\":{\"samples\":500}}" 20
check_front moqpso2 "{\"evaluation\":\"spectral\",\"robust\":{\"algorithm\":\"moqpso2\",\"budget\":40000,$OBJ},\"deterministic\":{\"budget\":5000},\"monte_carlo\":{\"samples\":200}}" 5
check_front nsga2 "{\"evaluation\":\"spectral\",\"robust\":{\"algorithm\":\"nsga2\",\"budget\":40000,$OBJ},\"deterministic\":{\"budget\":5000},\"monte_carlo\":{\"samples\":200}}" 5
# Time domain, two roads, a std and a ride figure's variance.
check_front time "{\"road\":{\"realisations\":2,\"duration\":2},\"robust\":{\"particles\":12,\"budget\":4000,\"objectives\":[{\"output\":\"aw\",\"stat\":\"std\"},{\"output\":\"dtl_max\",\"stat\":\"variance\"}]},\"deterministic\":{\"particles\":10,\"budget\":1000},\"monte_carlo\":{\"samples\":100}}" 2

# The result's block and the normalised job.
python3 - "$tmp/spectral.out" <<'PY' && ok "objectives block and normalised job" || ko "objectives block and normalised job"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["objectives"] == [{"output": "aw", "stat": "mean", "name": "aw_mean", "unit": "m/s^2"},
                           {"output": "dtl", "stat": "mean", "name": "dtl_mean", "unit": ""}], d["objectives"]
assert d["job"]["robust"]["objectives"] == [{"output": "aw", "stat": "mean"}, {"output": "dtl", "stat": "mean"}]
assert "dtl" in d["designs"]["robust"], "a ride objective brings the ride figures"
PY
python3 - "$tmp/time.out" <<'PY' && ok "units of a std and a variance" || ko "units of a std and a variance"
import json, sys
d = json.load(open(sys.argv[1]))
assert [o["unit"] for o in d["objectives"]] == ["m/s^2", ""], d["objectives"]
assert [o["name"] for o in d["objectives"]] == ["aw_std", "dtl_max_variance"]
PY
echo '{}' | "$QCAR" validate - >"$tmp/empty.norm"
echo '{"robust":{"objectives":[{"output":"aw","stat":"mean"},{"output":"aw","stat":"variance"}]}}' |
  "$QCAR" validate - >"$tmp/paper.norm"
check "the paper's pair spelled out normalises to {}'s job" 'cmp -s "$tmp/empty.norm" "$tmp/paper.norm"'

# Refusals: exit 2, the path and the rule.
refuse() { # refuse NAME JOB PATH
  echo "$2" | "$QCAR" validate - >"$tmp/r.out" 2>/dev/null
  local rc=$?
  if [ $rc -eq 2 ] && grep -q "\"path\":\"$3\"" "$tmp/r.out"; then ok "refused: $1"; else
    ko "refused: $1 (rc $rc): $(head -c 300 "$tmp/r.out")"; fi
}
refuse "three objectives" '{"robust":{"objectives":[{"output":"aw"},{"output":"dtl"},{"output":"vdv"}]}}' /robust/objectives
refuse "one objective" '{"robust":{"objectives":[{"output":"aw"}]}}' /robust/objectives
refuse "an unknown output" '{"robust":{"objectives":[{"output":"aw"},{"output":"comfort"}]}}' /robust/objectives/1/output
refuse "an unknown stat" '{"robust":{"objectives":[{"output":"aw"},{"output":"dtl","stat":"median"}]}}' /robust/objectives/1/stat
refuse "an unknown key" '{"robust":{"objectives":[{"output":"aw","weight":2},{"output":"dtl"}]}}' /robust/objectives/0/weight
refuse "no output" '{"robust":{"objectives":[{"stat":"mean"},{"output":"dtl"}]}}' /robust/objectives/0/output
refuse "the same twice" '{"robust":{"objectives":[{"output":"dtl"},{"output":"dtl","stat":"mean"}]}}' /robust/objectives/1
refuse "std and variance of one output" '{"robust":{"objectives":[{"output":"aw","stat":"std"},{"output":"aw","stat":"variance"}]}}' /robust/objectives/1
refuse "mtvv spectral" '{"evaluation":"spectral","robust":{"objectives":[{"output":"aw"},{"output":"mtvv"}]}}' /robust/objectives/1/output
refuse "mtvv on a short road" '{"road":{"duration":0.5},"robust":{"objectives":[{"output":"aw"},{"output":"mtvv"}]}}' /robust/objectives/1/output
refuse "a benchmark problem" '{"problem":"zdt1","robust":{"objectives":[{"output":"aw"},{"output":"dtl"}]}}' /robust/objectives

echo "test_objectives: $pass passed, $fail failed"
[ $fail -eq 0 ]
