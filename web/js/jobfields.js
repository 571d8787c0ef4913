// jobfields.js - the New-job card's editors of the job's lists (issues 20,
// 21): the preset ("recommended" or "paper", each with its sentence), the
// chance constraints (rows of output, max, reliability: "constraints") and
// the two objectives of the robust phase (output and statistic each:
// "robust.objectives"). Each returns { el, value(), set(v) }; value() is what
// goes into the job document, undefined when the field is to be left out
// (no constraint rows: the paper's single ws_max constraint from ws_crit and
// reliability; the paper's objectives: no robust.objectives). The choices
// come from the job schema when it has them (GET /api/v1/schema/job).
import { h } from './dom.js';
import { OUTPUTS, OUTPUT_KEYS } from './outputs.js';

export const PRESETS = {
  recommended: 'spectral evaluation (seed-free), unscented moments, moqpso2, robust.verify and a Monte Carlo on fresh roads — the setup the validation studies support',
  paper: 'the paper\'s case exactly: one road, Taylor moments, MOQPSO, Monte Carlo on the job\'s road',
};
export const DEFAULT_OBJECTIVES = [{ output: 'aw', stat: 'mean' }, { output: 'aw', stat: 'variance' }];
const STAT_TEXT = { mean: 'mean', std: 'standard deviation', variance: 'variance' };

const outputOption = (k) => h('option', { value: k, title: OUTPUTS[k]?.what },
  `${k}${OUTPUTS[k]?.unit ? ` (${OUTPUTS[k].unit})` : ''}`);

// The preset selector: the schema's enum (recommended first, selected).
// A clone chooses none: the normalised job it copies holds what its preset
// expanded into, and a preset sent again would put back the fields the job
// had set to their defaults.
export function presetField(choices, errBox) {
  const keys = [...new Set(['recommended', 'paper', ...choices])].filter((k) => choices.includes(k));
  const radios = {};
  const none = h('p', { class: 'hint', 'data-testid': 'preset-none', hidden: true },
    'Cloned: the job\'s own fields, its preset\'s already expanded among them; no preset is added unless you choose one.');
  const el = h('fieldset', { class: 'preset', 'data-path': '/preset', 'data-testid': 'preset-field' },
    h('legend', null, 'Setup'), none,
    keys.map((k) => {
      radios[k] = h('input', { type: 'radio', name: 'preset', value: k, id: `f-preset-${k}`, 'data-testid': `preset-${k}`, checked: k === 'recommended',
        onchange: () => { none.hidden = true; } });
      return h('div', { class: 'preset-row' }, h('label', { for: `f-preset-${k}` }, radios[k], ' ', h('strong', null, k)),
        h('div', { class: 'hint' }, PRESETS[k] ?? ''));
    }),
    errBox([...Object.values(radios)]));
  return {
    el,
    value: () => keys.find((k) => radios[k].checked),
    // undefined: none chosen (a clone), and none sent.
    set: (v) => { for (const k of keys) radios[k].checked = k === v; none.hidden = v !== undefined; },
  };
}

// The constraints list: no rows means the paper's constraint (ws_crit,
// reliability); onChange(rows) tells the card (which then leaves ws_crit
// and reliability out: the list decides them).
export function constraintsEditor(outputs, errBox, onChange) {
  const list = h('div', { class: 'cons-rows', 'data-testid': 'constraints-rows' });
  const rows = [];
  const changed = () => {
    rows.forEach((r, i) => { r.el.dataset.index = String(i); r.el.dataset.path = `/constraints/${i}`; });
    empty.hidden = rows.length > 0;
    add.disabled = rows.length >= 8;
    onChange?.(rows.length);
  };
  const addRow = (c = { output: 'dtl', max: '', reliability: 0.9 }) => {
    const out = h('select', { 'aria-label': 'constrained output', 'data-field': 'output' }, outputs.map(outputOption));
    out.value = c.output;
    const max = h('input', { type: 'text', inputmode: 'decimal', autocomplete: 'off', 'aria-label': 'max', 'data-field': 'max', placeholder: 'max' });
    max.value = c.max === undefined || c.max === null ? '' : String(c.max);
    const rel = h('input', { type: 'text', inputmode: 'decimal', autocomplete: 'off', 'aria-label': 'reliability', 'data-field': 'reliability' });
    rel.value = c.reliability === undefined ? '0.9' : String(c.reliability);
    const r = { out, max, rel };
    const remove = h('button', { type: 'button', class: 'small secondary', 'data-action': 'remove-constraint', 'aria-label': 'remove this constraint',
      onclick: () => { rows.splice(rows.indexOf(r), 1); r.el.remove(); changed(); } }, 'Remove');
    r.el = h('div', { class: 'cons-row', 'data-testid': 'constraint-row' },
      h('label', null, h('span', { class: 'sub-label' }, 'output'), out),
      h('label', null, h('span', { class: 'sub-label' }, 'max'), max),
      h('label', null, h('span', { class: 'sub-label' }, 'reliability'), rel), remove);
    rows.push(r);
    list.append(r.el);
    changed();
  };
  const add = h('button', { type: 'button', class: 'small secondary', 'data-testid': 'add-constraint', onclick: () => addRow() }, 'Add a constraint');
  const empty = h('p', { class: 'hint' }, 'None: the paper\'s single constraint P(ws_max ≤ ws_crit) ≥ reliability, from the fields above.');
  const el = h('fieldset', { class: 'cons', 'data-path': '/constraints', 'data-testid': 'constraints-editor' },
    h('legend', null, 'Chance constraints: P(output ≤ max) ≥ reliability'), empty, list,
    h('div', { class: 'row-buttons' }, add),
    h('div', { class: 'hint' }, 'Each in the output\'s unit; a list replaces ws_crit and reliability (its first ws_max entry sets them). docs/ride.md, Constraints.'),
    errBox([]));
  const num = (s) => {
    const t = s.trim();
    return /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) ? Number(t) : t; // the API names what is wrong
  };
  changed();
  return {
    el,
    value: () => (rows.length ? rows.map((r) => ({ output: r.out.value, max: num(r.max.value), reliability: num(r.rel.value) })) : undefined),
    set: (v) => {
      while (rows.length) rows.pop().el.remove();
      for (const c of Array.isArray(v) ? v : []) addRow(c);
      changed();
    },
  };
}

// The two objectives: output and statistic each, the paper's by default.
export function objectivesChooser(outputs, stats, errBox) {
  const sel = DEFAULT_OBJECTIVES.map((o, i) => {
    const out = h('select', { 'aria-label': `objective ${i + 1} output`, 'data-testid': `objective-${i}-output` }, outputs.map(outputOption));
    const st = h('select', { 'aria-label': `objective ${i + 1} statistic`, 'data-testid': `objective-${i}-stat` },
      stats.map((s) => h('option', { value: s }, STAT_TEXT[s] ?? s)));
    out.value = o.output;
    st.value = o.stat;
    return { out, st };
  });
  const el = h('fieldset', { class: 'objs', 'data-path': '/robust/objectives', 'data-testid': 'objectives-chooser' },
    h('legend', null, 'Objectives of the robust front (both minimised)'),
    sel.map((s, i) => h('div', { class: 'obj-row' }, h('span', { class: 'sub-label' }, `f${i + 1}`), s.st, h('span', null, 'of'), s.out)),
    h('div', { class: 'hint' }, 'The paper\'s: the mean and the variance of a_w. Mean a_w against mean dtl is the comfort–road-holding trade-off.'),
    errBox(sel.flatMap((s) => [s.out, s.st])));
  const value = () => sel.map((s) => ({ output: s.out.value, stat: s.st.value }));
  return {
    el,
    value: () => (JSON.stringify(value()) === JSON.stringify(DEFAULT_OBJECTIVES) ? undefined : value()),
    set: (v) => {
      const list = Array.isArray(v) && v.length === 2 ? v : DEFAULT_OBJECTIVES;
      list.forEach((o, i) => { sel[i].out.value = o.output; sel[i].st.value = o.stat; });
    },
  };
}

export const ALL_OUTPUTS = OUTPUT_KEYS;

// The operating scenarios (issue 21): rows of name, weight and the overrides
// the card holds (road class, speed, the means of ms, mc and kp1; empty: the
// job's), and how their objectives combine. A row filled from a cloned job
// keeps the fields the card does not show (its road, the stds) as they were.
// value(): { scenarios, scenario_combine } or undefined without rows.
const MEANS = [['ms', 'ms mean (kg)'], ['mc', 'mc mean (kg)'], ['kp1', 'kp1 mean (N/m)']];
export function scenariosEditor(roadClasses, errBox) {
  const list = h('div', { class: 'scen-rows', 'data-testid': 'scenario-rows' });
  const rows = [];
  const combine = h('select', { 'aria-label': 'how the scenarios combine', 'data-testid': 'scenario-combine' },
    h('option', { value: 'weighted' }, 'weighted: Σ w·f over the scenarios'), h('option', { value: 'worst' }, 'worst: the largest over the scenarios'));
  const combineRow = h('label', { class: 'scen-combine' }, h('span', { class: 'sub-label' }, 'objectives combine'), combine);
  const changed = () => {
    rows.forEach((r, i) => { r.el.dataset.index = String(i); });
    empty.hidden = rows.length > 0;
    combineRow.hidden = rows.length === 0;
    add.disabled = rows.length >= 16;
  };
  const input = (label, field, value, mode = 'decimal') => {
    const el = h('input', { type: 'text', inputmode: mode, autocomplete: 'off', 'aria-label': label, 'data-field': field, placeholder: 'job\'s' });
    el.value = value === undefined || value === null ? '' : String(value);
    return el;
  };
  const addRow = (s = {}) => {
    const { name, weight, road_class: rc, speed, uncertain, ...rest } = s;
    const r = { rest, uncertain: uncertain ?? {} };
    r.name = input('scenario name', 'name', name ?? `scenario ${rows.length + 1}`, 'text');
    r.name.placeholder = 'name';
    r.weight = input('weight', 'weight', weight ?? 1);
    r.weight.placeholder = '1';
    r.rc = h('select', { 'aria-label': 'road class', 'data-field': 'road_class' },
      h('option', { value: '' }, 'job\'s'), roadClasses.map((c) => h('option', { value: c }, c)));
    r.rc.value = rc ?? '';
    r.speed = input('speed (m/s)', 'speed', speed);
    r.means = Object.fromEntries(MEANS.map(([k, l]) => [k, input(l, `${k}_mean`, uncertain?.[k]?.mean)]));
    const remove = h('button', { type: 'button', class: 'small secondary', 'data-action': 'remove-scenario', 'aria-label': 'remove this scenario',
      onclick: () => { rows.splice(rows.indexOf(r), 1); r.el.remove(); changed(); } }, 'Remove');
    const cell = (label, ctl) => h('label', null, h('span', { class: 'sub-label' }, label), ctl);
    r.el = h('div', { class: 'scen-row', 'data-testid': 'scenario-row' },
      cell('name', r.name), cell('weight', r.weight), cell('road class', r.rc), cell('speed (m/s)', r.speed),
      MEANS.map(([k, l]) => cell(l, r.means[k])), remove);
    rows.push(r);
    list.append(r.el);
    changed();
  };
  const add = h('button', { type: 'button', class: 'small secondary', 'data-testid': 'add-scenario', onclick: () => addRow() }, 'Add a scenario');
  const empty = h('p', { class: 'hint' }, 'None: the one road, speed and load of the fields above.');
  const el = h('fieldset', { class: 'cons scen', 'data-path': '/scenarios', 'data-testid': 'scenarios-editor' },
    h('legend', null, 'Operating scenarios: every design in every one'), empty, list,
    h('div', { class: 'row-buttons' }, add), combineRow,
    h('div', { class: 'hint' }, 'Empty fields take the job\'s value. Every constraint must hold in every scenario; a point costs one evaluation per scenario. ',
      'Other overrides (a scenario\'s road) go in the advanced editor as "scenarios": [...], which then replaces these rows.'),
    errBox([]));
  const numOr = (s) => {
    const t = s.trim();
    if (t === '') return undefined;
    return /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) ? Number(t) : t; // the API names what is wrong
  };
  changed();
  return {
    el,
    value: () => {
      if (!rows.length) return undefined;
      const scenarios = rows.map((r) => {
        const s = { ...r.rest, name: r.name.value.trim() };
        const w = numOr(r.weight.value);
        if (w !== undefined) s.weight = w;
        if (r.rc.value) s.road_class = r.rc.value;
        const v = numOr(r.speed.value);
        if (v !== undefined) s.speed = v;
        const u = structuredClone(r.uncertain);
        for (const [k] of MEANS) {
          const m = numOr(r.means[k].value);
          if (m !== undefined) u[k] = { ...u[k], mean: m };
          else if (u[k]) delete u[k].mean;
          if (u[k] && !Object.keys(u[k]).length) delete u[k];
        }
        if (Object.keys(u).length) s.uncertain = u;
        return s;
      });
      return { scenarios, scenario_combine: combine.value };
    },
    set: (v, how) => {
      while (rows.length) rows.pop().el.remove();
      for (const s of Array.isArray(v) ? v : []) addRow(s);
      combine.value = how === 'worst' ? 'worst' : 'weighted';
      changed();
    },
  };
}
