#!/usr/bin/env bash
# "preset" (issue 21 section 2): "recommended" expands into its explicit
# fields, which the normalised job shows, a field of the document wins over
# the preset's, the normalised job parses back to itself, "paper" is {}
# (the same normalised job but for the record, the same result bytes but
# for that record and cost), a bad name is refused at /preset, and the
# recommended setup gives the same A on road seeds 1..N with Pf(A) on fresh
# roads <= 11.5 %. Usage: test_preset.sh PATH/TO/qcar [N]   (N road seeds, default 4)
set -u
QCAR=${1:?usage: test_preset.sh QCAR [N]}
N=${2:-4}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); [ -n "${QCTEST_VERBOSE:-}" ] && echo "PASS: $1"; return 0; }
ko() { fail=$((fail + 1)); echo "FAIL: $1"; }
py() { # py NAME FILE... <<< script: ok when the script exits 0
  local name=$1; shift
  if python3 - "$@" >"$tmp/py.out" 2>&1; then ok "$name"; else ko "$name: $(tail -1 "$tmp/py.out")"; fi
}

echo '{"preset": "recommended"}' | "$QCAR" validate - >"$tmp/rec.json"
py "recommended expands into its fields" "$tmp/rec.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["preset"] == "recommended"
assert d["evaluation"] == "spectral", d.get("evaluation")
assert d["uq"]["method"] == "unscented", d.get("uq")
assert d["robust"]["algorithm"] == "moqpso2"
assert d["robust"]["verify"] == {"candidates": 8, "samples": 5000, "rounds": 1}, d["robust"].get("verify")
assert d["monte_carlo"]["roads"] == "fresh"
PY
"$QCAR" validate "$tmp/rec.json" >"$tmp/rec2.json"
if cmp -s "$tmp/rec.json" "$tmp/rec2.json"; then ok "the normalised job parses back to itself"; else ko "round trip"; fi

echo '{"preset": "recommended", "uq": {"method": "taylor"}, "robust": {"particles": 20, "verify": {"candidates": 4}}, "monte_carlo": {"roads": "job"}}' |
  "$QCAR" validate - >"$tmp/own.json"
py "the document's own fields win over the preset's" "$tmp/own.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert "uq" not in d, "uq.method taylor is the default, omitted"
assert d["robust"]["particles"] == 20 and d["robust"]["algorithm"] == "moqpso2"
assert d["robust"]["verify"]["candidates"] == 4
assert "roads" not in d["monte_carlo"], d["monte_carlo"]
assert d["evaluation"] == "spectral"
PY

echo '{}' | "$QCAR" validate - >"$tmp/empty.json"
echo '{"preset": "paper"}' | "$QCAR" validate - >"$tmp/paper.json"
py "paper is {} but for the record" "$tmp/empty.json" "$tmp/paper.json" <<'PY'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert b.pop("preset") == "paper"
assert a == b
PY

echo '{"preset": "fast"}' | "$QCAR" validate - >"$tmp/bad.json" 2>/dev/null
rc=$?
if [ $rc -eq 2 ] && grep -q '"path":"/preset"' "$tmp/bad.json"; then ok "an unknown preset is refused at /preset"; else ko "bad preset (rc $rc)"; fi
echo '{"preset": "recommended", "uq": {"method": "fourth"}}' | "$QCAR" validate - >"$tmp/bad.json" 2>/dev/null
if grep -q '"path":"/uq/method"' "$tmp/bad.json"; then ok "an error in a merged object names its field"; else ko "merged error: $(cat "$tmp/bad.json")"; fi

# The bar: the same A on road seeds 1..N, Pf(A) on fresh roads <= 11.5 %.
for s in $(seq 1 "$N"); do
  echo "{\"preset\": \"recommended\", \"road\": {\"seed\": $s}}" >"$tmp/seed$s.json"
  "$QCAR" run "$tmp/seed$s.json" --quiet >"$tmp/seed$s.out" 2>/dev/null || ko "run road seed $s"
done
py "recommended: the same A on road seeds 1..$N, Pf(A) on fresh roads <= 11.5 %" "$N" "$tmp" <<'PY'
import json, sys
n, tmp = int(sys.argv[1]), sys.argv[2]
runs = [json.load(open("%s/seed%d.out" % (tmp, s))) for s in range(1, n + 1)]
a0 = runs[0]["designs"]["robust"]["design"]
for r in runs:
    assert r["designs"]["robust"]["design"] == a0, "A differs between road seeds"
    mc = r["designs"]["robust"]["monte_carlo"]
    assert mc["p_fail"] <= 0.115, mc["p_fail"]
    assert r["job"]["monte_carlo"]["roads"] == "fresh"
print("A", a0, "Pf", [r["designs"]["robust"]["monte_carlo"]["p_fail"] for r in runs])
PY
[ -n "${QCTEST_VERBOSE:-}" ] && cat "$tmp/py.out"

echo "test_preset: $pass passed, $fail failed"
[ $fail -eq 0 ]
