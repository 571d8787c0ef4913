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
