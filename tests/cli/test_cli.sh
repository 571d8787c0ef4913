#!/usr/bin/env bash
# CLI tests of qcar: exit codes, error paths, reproducibility across runs and
# thread counts, eval/run consistency. Usage: test_cli.sh PATH/TO/qcar
set -u
QCAR=${1:?usage: test_cli.sh QCAR}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); [ -n "${QCTEST_VERBOSE:-}" ] && echo "PASS: $1"; return 0; }
ko() { fail=$((fail + 1)); echo "FAIL: $1"; }
strip_cost() { sed 's/,"cost":{[^}]*}//' "$1"; }

# validate: {} is the paper's case, with every default written out.
if "$QCAR" validate - <<<'{}' >"$tmp/v.json"; then ok "validate {} exits 0"; else ko "validate {} exits 0"; fi
grep -q '"amplitude":"paper"' "$tmp/v.json" && grep -q '"ws_reference":"unloaded"' "$tmp/v.json" &&
  grep -q '"ks1":\[10000' "$tmp/v.json" && ok "normalised {} holds the paper's conventions" ||
  ko "normalised {} holds the paper's conventions"
# The normalised job validates again to itself.
"$QCAR" validate "$tmp/v.json" >"$tmp/v2.json" && cmp -s "$tmp/v.json" "$tmp/v2.json" &&
  ok "normalised job is a fixed point of validate" || ko "normalised job is a fixed point of validate"

# validate: errors name the field by JSON pointer; exit 2.
"$QCAR" validate - <<<'{"road":{"speed":-1},"bogus":1}' >"$tmp/e.json" 2>"$tmp/e.err"
rc=$?
[ $rc -eq 2 ] && ok "invalid job exits 2" || ko "invalid job exits 2 (got $rc)"
grep -q '"/road/speed"\|"/speed"' "$tmp/e.json" && grep -q '"/bogus"' "$tmp/e.json" &&
  ok "errors name /speed and /bogus" || ko "errors name the fields: $(cat "$tmp/e.json")"
"$QCAR" validate - <<<'{"seed": 1,' >/dev/null 2>&1
[ $? -eq 2 ] && ok "truncated JSON exits 2" || ko "truncated JSON exits 2"

# study: a bad child exits 2 naming its value; a zip of two children prints
# the table (JSON and CSV with units), each child's result as qcar run's.
"$QCAR" study - <<<'{"vary":{"/speed":[20,-1]}}' >"$tmp/st.json" 2>/dev/null
rc=$?
[ $rc -eq 2 ] && grep -q '"path":"/vary/~1speed/1"' "$tmp/st.json" && grep -q 'child 1 ' "$tmp/st.json" &&
  ok "study: a bad child exits 2 at /vary/~1speed/1" || ko "study: bad child (exit $rc): $(cat "$tmp/st.json")"
st='{"base":{"problem":"zdt1","robust":{"budget":2000}},"vary":{"/seed":[1,2],"/robust/budget":[2000,2400]},"mode":"zip"}'
mkdir -p "$tmp/res"
"$QCAR" study - --quiet --results "$tmp/res" <<<"$st" >"$tmp/st.json" &&
  grep -q '"fields":\["/seed","/robust/budget"\]' "$tmp/st.json" &&
  [ "$(grep -o '"status":"succeeded"' "$tmp/st.json" | wc -l)" -eq 2 ] &&
  ok "study: a zip of two children, both succeeded" || ko "study: $(head -c 300 "$tmp/st.json")"
"$QCAR" run - --quiet <<<'{"problem":"zdt1","robust":{"budget":2400},"seed":2,"name":"#1"}' >"$tmp/st1.json" &&
  [ "$(strip_cost "$tmp/st1.json")" = "$(strip_cost "$tmp/res/child-1.json")" ] &&
  ok "study: child 1's result is qcar run's" || ko "study: child 1 differs from qcar run"
"$QCAR" study - --quiet --csv <<<"$st" | head -1 | grep -q '^job,/seed,/robust/budget,status,p_fail_a \[1\],aw_mean_ref \[m/s^2\]' &&
  ok "study --csv: the header with units" || ko "study --csv header"

# eval: deterministic and thread-independent, Taylor and Monte Carlo parts.
job='{"road":{"duration":2}}'
"$QCAR" eval - --taylor --mc 2000 --threads 1 <<<"$job" >"$tmp/e1.json" &&
  "$QCAR" eval - --taylor --mc 2000 --threads 2 <<<"$job" >"$tmp/e2.json" &&
  cmp -s "$tmp/e1.json" "$tmp/e2.json" && ok "eval: --threads 1 and 2 byte-identical" ||
  ko "eval: --threads 1 and 2 byte-identical"
for k in '"design"' '"aw"' '"ws_max"' '"taylor"' '"aw_std"' '"p_fail"' '"monte_carlo"' '"p_fail_ci"' '"samples":2000' '"conventions"'; do
  grep -q "$k" "$tmp/e1.json" || { ko "eval output has $k"; continue; }
  ok "eval output has $k"
done
"$QCAR" eval - --design css=2000,ks1=25000 <<<"$job" >"$tmp/e3.json" &&
  grep -q '"css":2000' "$tmp/e3.json" && grep -q '"ks1":25000' "$tmp/e3.json" &&
  grep -q '"kss":100000' "$tmp/e3.json" && ! grep -q '"taylor":{"aw_mean"' "$tmp/e3.json" &&
  ok "eval --design overrides named variables only" || ko "eval --design: $(cat "$tmp/e3.json")"
"$QCAR" eval - --design css=-5 <<<"$job" >/dev/null 2>&1
[ $? -ne 0 ] && ok "eval rejects a negative design value" || ko "eval rejects a negative design value"

# run: same job and seed give the same document whatever the thread count;
# a different seed gives a different one (the check can fail).
small='{"road":{"duration":1},"robust":{"particles":10,"budget":3000},"deterministic":{"particles":10,"budget":2000},"monte_carlo":{"samples":500}}'
"$QCAR" run - --threads 1 --quiet <<<"$small" >"$tmp/r1.json" &&
  "$QCAR" run - --threads 2 --quiet <<<"$small" >"$tmp/r2.json" &&
  [ "$(strip_cost "$tmp/r1.json")" = "$(strip_cost "$tmp/r2.json")" ] &&
  ok "run: --threads 1 and 2 identical (cost aside)" || ko "run: --threads 1 and 2 identical"
grep -q '"cost":{"simulations":[0-9]*,"wall_seconds":[0-9.e-]*,"threads":2}' "$tmp/r2.json" &&
  ok "run: cost block" || ko "run: cost block"
"$QCAR" run - --threads 2 --quiet <<<"${small%\}},\"seed\":7}" >"$tmp/r3.json"
[ "$(strip_cost "$tmp/r2.json")" != "$(strip_cost "$tmp/r3.json")" ] &&
  ok "run: another seed, another result" || ko "run: another seed, another result"
"$QCAR" run - --threads 1 <<<"$small" >/dev/null 2>"$tmp/progress.txt"
grep -q '^progress phase=robust' "$tmp/progress.txt" && grep -q 'phase=done fraction=1.000' "$tmp/progress.txt" &&
  ok "run: plain progress lines on a non-terminal stderr" || ko "run: progress lines"

# The Monte Carlo of `eval --mc N` at the nominal design equals the run's
# reference-design Monte Carlo (same sample stream).
"$QCAR" eval - --mc 500 <<<"$small" >"$tmp/en.json"
ref_mc=$(grep -o '"reference":{.*' "$tmp/r1.json" | grep -o '"monte_carlo":{[^}]*}' | head -1)
ev_mc=$(grep -o '"monte_carlo":{[^}]*}' "$tmp/en.json" | head -1)
[ -n "$ref_mc" ] && [ "$ref_mc" = "$ev_mc" ] && ok "eval --mc at nominal = run's reference Monte Carlo" ||
  ko "eval --mc at nominal = run's reference Monte Carlo: $ref_mc vs $ev_mc"

# Every command explains itself; an unknown one is named.
for c in validate eval run bench; do
  "$QCAR" "$c" --help >"$tmp/h.txt" 2>&1 && grep -q "^usage: qcar $c" "$tmp/h.txt" &&
    ok "qcar $c --help" || ko "qcar $c --help: $(head -2 "$tmp/h.txt")"
done
"$QCAR" frobnicate >/dev/null 2>"$tmp/u.txt"
[ $? -eq 1 ] && grep -q "unknown command 'frobnicate'" "$tmp/u.txt" && ok "unknown command named" ||
  ko "unknown command: $(cat "$tmp/u.txt")"
# --pretty: the same document, indented.
"$QCAR" eval - --pretty <<<'{"road":{"duration":1}}' >"$tmp/p1.json" &&
  "$QCAR" eval - <<<'{"road":{"duration":1}}' >"$tmp/p2.json" &&
  [ "$(wc -l <"$tmp/p1.json")" -gt 5 ] && [ "$(tr -d ' \n' <"$tmp/p1.json")" = "$(tr -d ' \n' <"$tmp/p2.json")" ] &&
  ok "--pretty indents the same document" || ko "--pretty"
# eval's request rules are the API's: mc 1 is refused with its pointer.
"$QCAR" eval - --mc 1 <<<'{}' >"$tmp/m.json" 2>/dev/null
[ $? -eq 2 ] && grep -q '"/mc"' "$tmp/m.json" && ok "eval --mc 1 refused at /mc" || ko "eval --mc 1: $(cat "$tmp/m.json")"
# Evaluation modes and moment methods (issues 11, 12): eval and run accept
# the same job fields, give the same bytes with 1 and 2 threads, and
# `eval --mc N` at the nominal design reproduces the run's reference Monte
# Carlo (same samples, same sample-to-road assignment, same road-spread draws).
for mode in '"evaluation":"spectral"' '"road":{"duration":1,"realisations":3}' '"uq":{"method":"unscented"}' '"uq":{"method":"taylor_sigma","k":1.5}'; do
  case $mode in
    *realisations*) mjob="{$mode,\"robust\":{\"particles\":10,\"budget\":9000},\"deterministic\":{\"particles\":10,\"budget\":6000},\"monte_carlo\":{\"samples\":500}}" ;;
    *) mjob="{$mode,\"road\":{\"duration\":1},\"robust\":{\"particles\":10,\"budget\":3000},\"deterministic\":{\"particles\":10,\"budget\":2000},\"monte_carlo\":{\"samples\":500}}" ;;
  esac
  "$QCAR" eval - --taylor --mc 500 --threads 1 <<<"$mjob" >"$tmp/m1.json" &&
    "$QCAR" eval - --taylor --mc 500 --threads 2 <<<"$mjob" >"$tmp/m2.json" &&
    cmp -s "$tmp/m1.json" "$tmp/m2.json" && ok "eval $mode: threads 1 and 2 identical" ||
    ko "eval $mode: threads 1 and 2 identical"
  "$QCAR" run - --threads 1 --quiet <<<"$mjob" >"$tmp/mr1.json" &&
    "$QCAR" run - --threads 2 --quiet <<<"$mjob" >"$tmp/mr2.json" &&
    [ "$(strip_cost "$tmp/mr1.json")" = "$(strip_cost "$tmp/mr2.json")" ] &&
    ok "run $mode: threads 1 and 2 identical" || ko "run $mode: threads 1 and 2 identical"
  ref_mc=$(grep -o '"reference":{.*' "$tmp/mr1.json" | grep -o '"monte_carlo":{[^}]*}' | head -1)
  ev_mc=$(grep -o '"monte_carlo":{[^}]*}' "$tmp/m1.json" | head -1)
  [ -n "$ref_mc" ] && [ "$ref_mc" = "$ev_mc" ] && ok "eval $mode --mc = run's reference Monte Carlo" ||
    ko "eval $mode --mc = run's reference Monte Carlo: $ref_mc vs $ev_mc"
  # The moments are "taylor" for uq.method taylor, "uq" for the others (issue 25).
  case $mode in *'"uq"'*) mk=uq ;; *) mk=taylor ;; esac
  ref_t=$(grep -o '"reference":{.*' "$tmp/mr1.json" | grep -o "\"$mk\":{[^}]*}" | head -1)
  # The eval document's moment block also carries the ride figures' moments
  # (docs/ride.md), which a run's designs do not: compare the rest.
  ev_t=$(grep -o "\"$mk\":{[^}]*}" "$tmp/m1.json" | head -1 |
    sed -E 's/,"(dtl|dtl_max|liftoff|vdv|crest|mtvv)_(mean|std)":[^,}]*//g')
  [ -n "$ref_t" ] && [ "$ref_t" = "$ev_t" ] && ok "eval $mode --taylor = run's reference moments" ||
    ko "eval $mode --taylor = run's reference moments: $ref_t vs $ev_t"
done
# outputs.ride (issue 20): the run's designs carry the ride figures, and
# `eval --taylor --mc N` at the reference design reproduces them (the whole
# moment block, and the Monte Carlo means of the figures).
rjob='{"outputs":{"ride":true},"road":{"duration":1},"robust":{"particles":10,"budget":3000},"deterministic":{"particles":10,"budget":2000},"monte_carlo":{"samples":500}}'
"$QCAR" run - --quiet <<<"$rjob" >"$tmp/rr.json" && "$QCAR" eval - --taylor --mc 500 <<<"$rjob" >"$tmp/re.json"
ref_t=$(grep -o '"reference":{.*' "$tmp/rr.json" | grep -o '"taylor":{[^}]*}' | head -1)
ev_t=$(grep -o '"taylor":{[^}]*}' "$tmp/re.json" | head -1)
ref_m=$(grep -o '"reference":{.*' "$tmp/rr.json" | grep -o '"dtl_mean":[^,]*,"dtl_std":[^,]*' | sed -n 2p)
ev_m=$(grep -o '"dtl_mean":[^,]*,"dtl_std":[^,]*' "$tmp/re.json" | sed -n 2p)
case $ref_t in *'"dtl_mean":'*'"mtvv_std":'*) has_ride=1 ;; *) has_ride=0 ;; esac
[ $has_ride = 1 ] && [ "$ref_t" = "$ev_t" ] && [ -n "$ref_m" ] && [ "$ref_m" = "$ev_m" ] &&
  grep -q '"iso2631":{"comfort":\[' "$tmp/rr.json" &&
  ok "run with outputs.ride: the designs' ride figures, and eval reproduces the reference's" ||
  ko "run with outputs.ride: $ref_t vs $ev_t; $ref_m vs $ev_m"
# Ride figures on fresh roads (monte_carlo.roads "fresh"): the road pool
# runs the ride kernel, whose aw and ws_max are the plain kernel's bit for
# bit, so the designs' Monte Carlo is unchanged by asking for the figures;
# the figures' Monte Carlo is there, eval --mc reproduces the reference's,
# and a ride-figure constraint on fresh roads is accepted.
fjob='{"monte_carlo":{"roads":"fresh","road_pool":16,"samples":300},"road":{"duration":1},"robust":{"particles":10,"budget":3000},"deterministic":{"particles":10,"budget":2000}'
"$QCAR" run - --quiet <<<"$fjob}" >"$tmp/f0.json" 2>/dev/null &&
  "$QCAR" run - --quiet <<<"$fjob,\"outputs\":{\"ride\":true}}" >"$tmp/f1.json" 2>/dev/null &&
  "$QCAR" eval - --mc 300 <<<"$fjob,\"outputs\":{\"ride\":true}}" >"$tmp/fe.json" &&
  "$QCAR" validate - <<<"$fjob,\"constraints\":[{\"output\":\"dtl\",\"max\":0.1}]}" >/dev/null &&
  python3 - "$tmp/f0.json" "$tmp/f1.json" "$tmp/fe.json" <<'PY' && ok "ride figures on fresh roads: Monte Carlo unchanged, figures there, eval agrees" || ko "ride figures on fresh roads"
import json, sys
a, b, e = (json.load(open(f)) for f in sys.argv[1:4])
for d in ("reference", "robust", "deterministic"):
    ma, mb = a["designs"][d]["monte_carlo"], b["designs"][d]["monte_carlo"]
    for k in ("aw_mean", "aw_std", "ws_mean", "ws_std", "p_fail", "p_fail_ci_roads"):
        assert ma[k] == mb[k], (d, k, ma[k], mb[k])
    assert "dtl_mean" not in ma and mb["dtl_mean"] > 0 and mb["mtvv_mean"] > 0, (d, mb)
assert e["monte_carlo"]["dtl_mean"] == b["designs"]["reference"]["monte_carlo"]["dtl_mean"]
PY
# exposure_hours (issue 20): the designs' Annex B reading follows the job's
# daily exposure; the zone scales as 1/sqrt(T) (eq. B.1: 8 h -> 2 h doubles
# it), and the job's field is shown only when it is not the default 8 h.
"$QCAR" run - --quiet <<<"${rjob%\}},\"exposure_hours\":2}" >"$tmp/rh.json" &&
  python3 - "$tmp/rr.json" "$tmp/rh.json" <<'PY' && ok "exposure_hours: the designs' Annex B zone for 2 h" || ko "exposure_hours: $(tail -1 "$tmp/py.err" 2>/dev/null)"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert "exposure_hours" not in a["job"] and b["job"]["exposure_hours"] == 2
for d in ("reference", "robust", "deterministic"):
    ha, hb = a["designs"][d]["iso2631"]["health"], b["designs"][d]["iso2631"]["health"]
    assert ha["exposure_hours"] == 8 and hb["exposure_hours"] == 2, (ha, hb)
    for x, y in zip(ha["zone"], hb["zone"]):
        assert abs(y - 2 * x) < 1e-9 * y, (ha, hb)
PY
"$QCAR" run - --quiet <<<'{"road":{"duration":1},"robust":{"particles":10,"budget":3000},"deterministic":{"particles":10,"budget":2000},"monte_carlo":{"samples":200}}' >"$tmp/nr.json" &&
  ! grep -q '"dtl' "$tmp/nr.json" && ok "run without outputs.ride: no ride figures" || ko "run without outputs.ride has ride figures"
"$QCAR" eval - --taylor <<<'{"evaluation":"spectral"}' >"$tmp/sp.json" &&
  grep -q '"ws_max_std"' "$tmp/sp.json" && grep -q '"ws_road_std"' "$tmp/sp.json" &&
  grep -q '"evaluation":{"value":"spectral"' "$tmp/sp.json" &&
  ok "spectral eval: road spread and its convention" || ko "spectral eval: $(head -c 300 "$tmp/sp.json")"
"$QCAR" eval - --taylor <<<'{"uq":{"method":"unscented"}}' >"$tmp/un.json" &&
  grep -q '"uq":{"aw_mean":[^}]*"method":"unscented","aw_mean_2nd"' "$tmp/un.json" &&
  ! grep -q '"taylor":{"aw_mean"' "$tmp/un.json" &&
  ok "unscented eval: its moments under uq, with the method and second-order means" ||
  ko "unscented eval: $(head -c 300 "$tmp/un.json")"
"$QCAR" eval - --taylor <<<'{}' | grep -q '^{"design":{[^}]*},"aw":[^,]*,"ws_max":[^,]*,"dtl":.*,"taylor":{"aw_mean"' &&
  ok "taylor eval: its moments under taylor" || ko "taylor eval: its moments under taylor"
"$QCAR" eval - <<<'{"outputs":{"response":true}}' >"$tmp/resp.json" &&
  grep -q '"response":{"f":\[0.5,' "$tmp/resp.json" && grep -q '"modes":\[{"f":' "$tmp/resp.json" &&
  ok "eval with outputs.response: curves and modes" || ko "eval with outputs.response"
"$QCAR" validate - <<<'{"evaluation":"spectral","road":{"realisations":2}}' >"$tmp/e5.json" 2>/dev/null
[ $? -eq 2 ] && grep -q '"/road/realisations"' "$tmp/e5.json" &&
  ok "realisations with spectral: exit 2 at /road/realisations" || ko "realisations with spectral"
"$QCAR" validate - <<<'{"uq":{"method":"nope","kappa":-7}}' >"$tmp/e6.json" 2>/dev/null
[ $? -eq 2 ] && grep -q '"/uq/method"' "$tmp/e6.json" && grep -q '"/uq/kappa"' "$tmp/e6.json" &&
  ok "bad uq: both pointers named" || ko "bad uq: $(cat "$tmp/e6.json")"
"$QCAR" validate - <<<'{}' >"$tmp/v0.json" && ! grep -q '"uq"\|"evaluation"\|"realisations"\|"outputs"' "$tmp/v0.json" &&
  ok "{}: no new field in the normalised job" || ko "{}: no new field in the normalised job"
# Fresh roads and verification: thread-independent bytes, and `eval --mc N`
# at the nominal design = the run's reference Monte Carlo on the same fresh
# roads.
fresh='{"road":{"duration":1},"robust":{"particles":10,"budget":3000,"verify":{"candidates":2,"samples":400}},"deterministic":{"particles":10,"budget":2000},"monte_carlo":{"samples":500,"roads":"fresh","road_pool":16}}'
"$QCAR" run - --threads 1 <<<"$fresh" >"$tmp/f1.json" 2>"$tmp/f1.err" &&
  "$QCAR" run - --threads 2 --quiet <<<"$fresh" >"$tmp/f2.json" 2>/dev/null &&
  [ "$(strip_cost "$tmp/f1.json")" = "$(strip_cost "$tmp/f2.json")" ] &&
  ok "fresh roads + verify: --threads 1 and 2 identical (cost aside)" ||
  ko "fresh roads + verify: --threads 1 and 2 identical"
grep -q '"verification":{"roads":"fresh","samples":400' "$tmp/f1.json" &&
  grep -q '"p_fail_ci_roads":\[' "$tmp/f1.json" &&
  ok "run: verification block and the fresh-road interval" || ko "run: verification block"
"$QCAR" eval - --mc 500 <<<"$fresh" >"$tmp/fe.json"
ref_mc=$(grep -o '"reference":{.*' "$tmp/f1.json" | grep -o '"monte_carlo":{[^}]*}' | head -1)
ev_mc=$(grep -o '"monte_carlo":{[^}]*}' "$tmp/fe.json" | head -1)
[ -n "$ref_mc" ] && [ "$ref_mc" = "$ev_mc" ] &&
  ok "fresh roads: eval --mc at nominal = run's reference Monte Carlo" ||
  ko "fresh roads: eval --mc at nominal = run's reference Monte Carlo: $ref_mc vs $ev_mc"
[ "$ref_mc" != "$(grep -o '"reference":{.*' "$tmp/r1.json" | grep -o '"monte_carlo":{[^}]*}' | head -1)" ] &&
  ok "fresh roads give other numbers than the job's road" || ko "fresh roads give other numbers"

# Importance factors: in eval --taylor and in eval --mc.
"$QCAR" eval - --taylor --mc 300 <<<"$job" >"$tmp/ei.json"
grep -q '"importance":{"aw":{"ms":' "$tmp/ei.json" &&
  grep -q '"importance":{"method":"src2","aw":{"ms":' "$tmp/ei.json" &&
  ok "eval: first-order and Monte Carlo importance factors" || ko "eval: importance factors"

# The verdict: the paper's printed ks1 bounds leave no feasible design; the
# run succeeds (exit 0), the document says so and the warnings go to stderr.
"$QCAR" run - --quiet <<<"${small%\}},\"bounds\":{\"ks1\":[10000,20000]}}" >"$tmp/inf.json" 2>"$tmp/inf.err"
rc=$?
[ $rc -eq 0 ] && grep -q '"feasible":false' "$tmp/inf.json" &&
  grep -q '^qcar: warning: no-feasible-design: ' "$tmp/inf.err" &&
  grep -q 'feasible: false' "$tmp/inf.err" &&
  ok "infeasible job: exit 0, feasible false, warnings on stderr" ||
  ko "infeasible job: exit $rc, $(cat "$tmp/inf.err")"
"$QCAR" run - --quiet <<<"$small" >/dev/null 2>"$tmp/ok.err"
[ ! -s "$tmp/ok.err" ] && ok "a feasible job writes nothing to stderr with --quiet" ||
  ko "a feasible job writes nothing to stderr: $(cat "$tmp/ok.err")"

# Validation: a design-variable std past 0.2 x its lower bound is refused.
"$QCAR" validate - <<<'{"uncertain":{"ks1":{"std":20000}}}' >"$tmp/sd.json" 2>/dev/null
rc=$?
[ $rc -eq 2 ] && grep -q '"path":"/uncertain/ks1/std"' "$tmp/sd.json" &&
  ok "uncertain.ks1.std = 20000 refused at /uncertain/ks1/std" || ko "std refused: $(cat "$tmp/sd.json")"

echo "cli: $pass passed, $fail failed"
[ $fail -eq 0 ]
