// form.js - the submit form: the card's fields with the schema's defaults, an
// advanced JSON editor merged into the document, and the API's validation
// errors (problem+json errors [{path, message}]) beside the fields they name.
import { api, ApiError, getToken, setToken } from './api.js';
import { h } from './dom.js';
import { shortId } from './format.js';
import { constraintsEditor, objectivesChooser, presetField, scenariosEditor } from './jobfields.js';
import { OUTPUT_KEYS } from './outputs.js';

// Built-in copy of schema/job.schema.json's defaults, used only when
// GET /api/v1/schema/job does not answer.
const FALLBACK = {
  problem: ['suspension', 'zdt1', 'zdt2', 'zdt3', 'zdt4', 'zdt6'],
  road_class: ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'],
  algorithm: ['moqpso', 'moqpso2', 'nsga2'],
  defaults: {
    algorithm: 'moqpso',
    name: '', problem: 'suspension',
    bounds: { css: [1000, 4000], kss: [50000, 150000], cs1: [500, 2000], ks1: [10000, 40000] },
    cv: 0.04, road_class: 'C', speed: 20, ws_crit: 0.3, reliability: 0.9, seed: 1,
  },
  lists: { presets: null, consOutputs: OUTPUT_KEYS, objOutputs: null, objStats: null },
};

const VARS = [
  { key: 'css', label: 'c_ss', what: 'seat damping', unit: 'N·s/m' },
  { key: 'kss', label: 'k_ss', what: 'seat stiffness', unit: 'N/m' },
  { key: 'cs1', label: 'c_s1', what: 'suspension damping', unit: 'N·s/m' },
  { key: 'ks1', label: 'k_s1', what: 'suspension stiffness', unit: 'N/m' },
];
const SCALARS = [
  { key: 'cv', label: 'cv', what: 'coefficient of variation of the design variables', unit: '' },
  { key: 'road_class', label: 'Road class', what: 'ISO 8608', unit: '', select: true },
  { key: 'speed', label: 'Speed', what: 'vehicle speed', unit: 'm/s' },
  { key: 'ws_crit', label: 'ws_crit', what: 'working-space limit', unit: 'm' },
  { key: 'reliability', label: 'Reliability', what: 'required P(ws_max ≤ ws_crit)', unit: '' },
  { key: 'seed', label: 'Seed', what: 'optimizers and Monte Carlo', unit: '', integer: true },
];

// The robust phase's optimizer (robust.algorithm), the one nested field on the card.
const ALGORITHMS = {
  moqpso: 'MOQPSO, the paper\'s',
  moqpso2: 'MOQPSO, improved',
  nsga2: 'NSGA-II',
};

// The opt-in checks of a design (docs/trust.md, "How far to trust the numbers").
export const CHECKED_JOB = { robust: { verify: {} }, monte_carlo: { roads: 'fresh' } };

export const SMALL_JOB = {
  road: { duration: 1 },
  robust: { particles: 10, budget: 3000 },
  deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 500 },
};

async function loadDefaults() {
  try {
    const s = await api.jobSchema();
    const P = s.properties;
    const d = {
      name: P.name.default ?? '', problem: P.problem.default,
      bounds: Object.fromEntries(VARS.map((v) => [v.key, P.bounds.properties[v.key].default])),
    };
    for (const f of SCALARS) d[f.key] = P[f.key].default;
    const A = P.robust.properties.algorithm;
    d.algorithm = A.default;
    // The lists' editors, for what this qcard's schema knows: the preset
    // (issue 21), the constraints and the objectives (issue 20).
    const O = P.robust.properties.objectives?.items?.properties;
    const lists = {
      presets: Array.isArray(P.preset?.enum) ? P.preset.enum : null,
      consOutputs: P.constraints ? P.constraints.items?.properties?.output?.enum ?? OUTPUT_KEYS : null,
      objOutputs: P.robust.properties.objectives ? O?.output?.enum ?? OUTPUT_KEYS : null,
      objStats: O?.stat?.enum ?? ['mean', 'std', 'variance'],
      scenarios: Boolean(P.scenarios),
    };
    return { problem: P.problem.enum, road_class: P.road_class.enum, algorithm: A.enum, defaults: d, lists, schema: s, from: 'schema' };
  } catch {
    return { ...FALLBACK, from: 'built-in' };
  }
}

// A number as typed; anything else goes to the API as it is, which names the rule it breaks.
function parseValue(s) {
  const t = s.trim();
  if (t === '') return undefined;
  return /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) ? Number(t) : t;
}

const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
// Objects merge key by key; anything else in `over` replaces.
export function deepMerge(base, over) {
  if (isObject(base) && isObject(over)) {
    const out = { ...base };
    for (const [k, v] of Object.entries(over)) out[k] = deepMerge(base[k], v);
    return out;
  }
  return over === undefined ? base : over;
}
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
// What of a normalised job the form's fields do not hold and that differs from
// the schema's defaults: the advanced editor's part of a cloned job. Without
// the schema, everything the form does not hold.
export function specRest(spec, schema) {
  const onForm = new Set(['name', 'problem', 'cv', 'road_class', 'speed', 'ws_crit', 'reliability', 'seed', 'conventions',
    'constraints', 'preset', 'scenarios', 'scenario_combine']);
  const walk = (v, node, top) => {
    const out = {};
    for (const [k, x] of Object.entries(v)) {
      if (top && onForm.has(k)) continue;
      if (top && k === 'bounds' && isObject(x)) {
        const extra = Object.fromEntries(Object.entries(x).filter(([b]) => !VARS.some((w) => w.key === b)));
        if (Object.keys(extra).length) out.bounds = extra;
        continue;
      }
      if (node === schema?.properties?.robust && (k === 'algorithm' || k === 'objectives')) continue; // on the card
      const sub = node?.properties?.[k];
      if (isObject(x) && sub?.properties) {
        const r = walk(x, sub, false);
        // An opt-in object (robust.verify) counts by being there, even with
        // every field at its default.
        if (Object.keys(r).length || /^opt-in/.test(sub.$comment ?? '')) out[k] = r;
      } else if (!(sub && 'default' in sub && same(sub.default, x))) out[k] = x;
    }
    return out;
  };
  return walk(spec, schema, true);
}
// The form's fields as a normalised job holds them.
function formValues(spec, defaults) {
  const d = { ...defaults, bounds: { ...defaults.bounds } };
  if (typeof spec.name === 'string') d.name = spec.name;
  if (spec.problem) d.problem = spec.problem;
  for (const v of VARS) if (Array.isArray(spec.bounds?.[v.key])) d.bounds[v.key] = spec.bounds[v.key];
  for (const f of SCALARS) if (spec[f.key] !== undefined && spec[f.key] !== null) d[f.key] = spec[f.key];
  if (typeof spec.robust?.algorithm === 'string') d.algorithm = spec.robust.algorithm;
  return d;
}

function hasPointer(obj, path) {
  let o = obj;
  for (const raw of path.split('/').slice(1)) {
    const k = raw.replace(/~1/g, '/').replace(/~0/g, '~');
    if (o === null || typeof o !== 'object' || !(k in o)) return false;
    o = o[k];
  }
  return true;
}

// cloneOf: a job id; its normalised spec fills the form (its card fields) and
// the advanced editor (what else differs from the defaults).
export function mountSubmitForm(container, { onSubmitted, cloneOf = null }) {
  const slots = new Map(); // error path -> { box, inputs }
  const inputs = {};
  const errSlot = (path, ctl) => {
    const id = 'err' + path.replace(/[^a-z0-9]+/gi, '-');
    const box = h('div', { class: 'field-error', id, 'data-error-for': path, role: 'alert', hidden: true });
    slots.set(path, { box, inputs: ctl });
    for (const c of ctl) c.setAttribute('aria-describedby', id);
    return box;
  };
  const textInput = (id, label, extra = {}) =>
    h('input', { id, type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', 'aria-label': label, ...extra });

  inputs.name = h('input', { id: 'f-name', name: 'name', type: 'text', maxlength: 200, autocomplete: 'off', placeholder: 'a label for the job' });
  inputs.problem = h('select', { id: 'f-problem', name: 'problem' });
  const nameField = h('div', { class: 'field', 'data-path': '/name' },
    h('label', { for: 'f-name' }, 'Name'), inputs.name, errSlot('/name', [inputs.name]));
  const problemField = h('div', { class: 'field', 'data-path': '/problem' },
    h('label', { for: 'f-problem' }, 'Problem'), inputs.problem,
    errSlot('/problem', [inputs.problem]));
  inputs.algorithm = h('select', { id: 'f-algorithm', name: 'robust.algorithm', 'data-testid': 'algorithm-select' });
  const algorithmField = h('div', { class: 'field', 'data-path': '/robust/algorithm' },
    h('label', { for: 'f-algorithm' }, 'Optimizer'), inputs.algorithm,
    errSlot('/robust/algorithm', [inputs.algorithm]),
    h('div', { class: 'hint' }, 'the robust phase (robust.algorithm): the paper\'s MOQPSO is the paper\'s case; ',
      'the improved MOQPSO and NSGA-II reach the low-mean end of the front more reliably (docs/trust.md, Optimizers)'));

  const boundRows = VARS.map((v) => {
    const lo = textInput(`f-bounds-${v.key}-lo`, `${v.key} lower bound (${v.unit})`, { name: `bounds.${v.key}.0` });
    const hi = textInput(`f-bounds-${v.key}-hi`, `${v.key} upper bound (${v.unit})`, { name: `bounds.${v.key}.1` });
    inputs[`bounds.${v.key}`] = [lo, hi];
    return h('div', { class: 'bound-row', 'data-path': `/bounds/${v.key}` },
      h('div', { class: 'bound-name' }, h('span', { class: 'var' }, v.key), ' ',
        h('span', { class: 'muted' }, `${v.what} (${v.unit})`)),
      lo, h('span', { class: 'bound-sep', 'aria-hidden': 'true' }, '–'), hi,
      errSlot(`/bounds/${v.key}`, [lo, hi]));
  });
  const bounds = h('fieldset', { class: 'bounds', 'data-path': '/bounds' },
    h('legend', null, 'Design-variable bounds [lower, upper]'), boundRows);

  const scalarFields = SCALARS.map((f) => {
    const id = `f-${f.key}`;
    const ctl = f.select ? h('select', { id, name: f.key })
      : textInput(id, f.label, { name: f.key, inputmode: f.integer ? 'numeric' : 'decimal' });
    inputs[f.key] = ctl;
    return h('div', { class: 'field', 'data-path': `/${f.key}` },
      h('label', { for: id }, f.label, f.unit ? h('span', { class: 'unit' }, ` (${f.unit})`) : null),
      ctl, errSlot(`/${f.key}`, [ctl]), h('div', { class: 'hint' }, f.what));
  });

  const advanced = h('textarea', { id: 'f-advanced', name: 'advanced', rows: 7, spellcheck: 'false',
    'data-testid': 'advanced-editor', 'aria-label': 'advanced job fields as JSON', autocomplete: 'off' });
  advanced.value = '{}';
  const token = h('input', { id: 'f-token', type: 'password', autocomplete: 'off', placeholder: 'only when qcard runs with --token' });
  token.value = getToken();
  token.addEventListener('change', () => setToken(token.value.trim()));
  const onToken = (ev) => {
    if (!token.isConnected) { window.removeEventListener('qcar-token', onToken); return; }
    if (document.activeElement !== token) token.value = ev.detail ?? '';
  };
  window.addEventListener('qcar-token', onToken);
  const advancedBox = h('details', { class: 'advanced', 'data-path': 'advanced' },
    h('summary', null, 'Advanced: any other job field, as JSON'),
    h('p', { class: 'hint' }, 'Merged into the document the fields above make (objects key by key, the rest replaced). ',
      'Every field, unit and limit: ', h('a', { href: '/api/v1/schema/job', target: '_blank', rel: 'noopener' }, 'the job schema'), '.'),
    h('p', { class: 'hint', 'data-testid': 'checks-hint' },
      h('code', null, '"robust": {"verify": {}}'), ' checks design A by Monte Carlo before it is chosen ',
      '(the 8 best front designs × 5000 samples, about a sixth more run time): turn it on when A\'s failure ',
      'probability matters, and whenever a result warns that A misses its target. ',
      h('code', null, '"monte_carlo": {"roads": "fresh"}'), ' validates on roads the optimizers never saw, ',
      'the honest test of a design on the next road (about a second more).'),
    advanced,
    h('div', { class: 'row-buttons' },
      h('button', { type: 'button', class: 'small secondary', onclick: () => { advanced.value = JSON.stringify(SMALL_JOB, null, 2); } }, 'Small test job'),
      h('button', { type: 'button', class: 'small secondary', onclick: () => { advanced.value = JSON.stringify(CHECKED_JOB, null, 2); } }, 'Verify A, fresh roads'),
      h('button', { type: 'button', class: 'small secondary', onclick: () => { advanced.value = '{}'; } }, 'Clear')),
    errSlot('advanced', [advanced]),
    h('label', { for: 'f-token', class: 'token-label' }, 'API token'), token);

  // The preset, the constraints and the objectives: built once the schema
  // says which of them this qcard knows.
  const presetBox = h('div', { class: 'preset-box' });
  const listsBox = h('div', { class: 'lists-box' });
  const lists = { preset: null, constraints: null, objectives: null, scenarios: null };
  const consNote = h('div', { class: 'hint', 'data-testid': 'ws-fields-note', hidden: true },
    'ws_crit and Reliability are left out: the constraints list below decides them.');
  const syncWsFields = (n) => {
    for (const k of ['ws_crit', 'reliability']) inputs[k].disabled = n > 0;
    consNote.hidden = !(n > 0);
  };

  const submit = h('button', { type: 'submit', class: 'primary', 'data-testid': 'submit-button' }, 'Submit job');
  const reset = h('button', { type: 'button', class: 'secondary' }, 'Reset to defaults');
  const status = h('p', { class: 'form-status', role: 'status', 'data-testid': 'submit-status' });
  const form = h('form', { class: 'submit-form', 'data-testid': 'submit-form', novalidate: true, 'aria-busy': 'true' },
    presetBox,
    h('div', { class: 'grid-2' }, nameField, problemField), bounds,
    h('div', { class: 'grid-2' }, algorithmField),
    h('div', { class: 'grid-3' }, scalarFields), consNote, listsBox, advancedBox,
    h('div', { class: 'form-actions' }, submit, reset), status);
  container.append(form);

  const controls = () => form.querySelectorAll('input, select, textarea, button');
  controls().forEach((c) => { c.disabled = true; });

  let cfg = null;
  function fill(d) {
    inputs.name.value = d.name ?? '';
    inputs.problem.value = d.problem;
    for (const v of VARS) {
      const [lo, hi] = inputs[`bounds.${v.key}`];
      lo.value = String(d.bounds[v.key][0]);
      hi.value = String(d.bounds[v.key][1]);
    }
    for (const f of SCALARS) inputs[f.key].value = String(d[f.key]);
    inputs.algorithm.value = d.algorithm;
    lists.preset?.set('preset' in d ? d.preset : 'recommended');
    lists.constraints?.set(d.constraints);
    lists.objectives?.set(d.objectives);
    lists.scenarios?.set(d.scenarios, d.scenario_combine);
  }
  loadDefaults().then(async (c) => {
    cfg = c;
    inputs.problem.replaceChildren(...c.problem.map((p) => h('option', { value: p }, p === 'suspension' ? 'suspension (the paper)' : `${p} (benchmark)`)));
    inputs.road_class.replaceChildren(...c.road_class.map((p) => h('option', { value: p }, p)));
    inputs.algorithm.replaceChildren(...c.algorithm.map((a) => h('option', { value: a }, `${ALGORITHMS[a] ?? a} (${a})`)));
    const L = c.lists ?? {};
    if (L.presets?.length) {
      lists.preset = presetField(L.presets, (ctl) => errSlot('/preset', ctl));
      presetBox.append(lists.preset.el);
      // With a preset the optimizer is the setup's unless chosen here.
      inputs.algorithm.prepend(h('option', { value: '' }, 'the setup\'s (recommended: moqpso2; paper: moqpso)'));
      c.defaults = { ...c.defaults, algorithm: '' };
    }
    if (L.consOutputs) {
      lists.constraints = constraintsEditor(L.consOutputs, (ctl) => errSlot('/constraints', ctl), syncWsFields);
      listsBox.append(lists.constraints.el);
    }
    if (L.objOutputs) {
      lists.objectives = objectivesChooser(L.objOutputs, L.objStats, (ctl) => errSlot('/robust/objectives', ctl));
      listsBox.append(lists.objectives.el);
    }
    if (L.scenarios) {
      lists.scenarios = scenariosEditor(c.road_class, (ctl) => errSlot('/scenarios', ctl));
      listsBox.append(lists.scenarios.el);
    }
    fill(c.defaults);
    if (cloneOf) await cloneFrom(cloneOf);
    controls().forEach((ctl) => { ctl.disabled = false; });
    syncWsFields(lists.constraints?.value()?.length ?? 0);
    form.removeAttribute('aria-busy');
    form.dataset.ready = c.from;
  });
  async function cloneFrom(id) {
    try {
      const job = await api.getJobFull(id);
      if (!job.spec) throw new Error('the job carries no spec');
      // The normalised job holds what its preset expanded into: the clone
      // keeps those fields and adds no preset.
      fill({ ...formValues(job.spec, cfg.defaults), preset: undefined, constraints: job.spec.constraints, objectives: job.spec.robust?.objectives,
        scenarios: job.spec.scenarios, scenario_combine: job.spec.scenario_combine });
      const rest = specRest(job.spec, cfg.schema);
      advanced.value = JSON.stringify(rest, null, 2);
      if (Object.keys(rest).length) advancedBox.open = true;
      form.dataset.clonedFrom = id;
      status.className = 'form-status ok';
      status.replaceChildren('Filled in from ', h('a', { href: `#/jobs/${id}` }, job.name || 'unnamed job'), ` #${shortId(id)}: `,
        'change what you like and submit it as a new job.');
      requestAnimationFrame(() => form.scrollIntoView({ block: 'start' }));
    } catch (e) {
      status.className = 'form-status bad';
      status.textContent = `Cannot fill in job #${shortId(id)}: ${e.message}`;
    }
  }
  reset.addEventListener('click', () => {
    if (cfg) { fill(cfg.defaults); advanced.value = '{}'; clearErrors(); status.textContent = ''; syncWsFields(0); }
  });

  function clearErrors() {
    for (const { box, inputs: ctl } of slots.values()) {
      box.hidden = true;
      box.replaceChildren();
      ctl.forEach((c) => c.removeAttribute('aria-invalid'));
    }
  }
  // The slot of an error path: the longest form path that is it or a prefix of it.
  function slotOf(path) {
    let best = 'advanced';
    let len = -1;
    for (const p of slots.keys()) {
      if (p === 'advanced') continue;
      if ((path === p || path.startsWith(p + '/')) && p.length > len) { best = p; len = p.length; }
    }
    return best;
  }
  function showErrors(errors, adv) {
    const by = new Map();
    for (const e of errors) {
      const s = slotOf(e.path ?? '');
      if (!by.has(s)) by.set(s, []);
      by.get(s).push(e);
    }
    for (const [s, list] of by) {
      const { box, inputs: ctl } = slots.get(s);
      box.hidden = false;
      box.replaceChildren(...list.map((e) => {
        const sub = e.path.slice(s.length);
        const prefix = s === 'advanced' ? `${e.path || '(the document)'}: `
          : sub === '/0' ? 'lower: ' : sub === '/1' ? 'upper: ' : sub ? `${sub.slice(1)}: ` : '';
        const fromAdv = s !== 'advanced' && hasPointer(adv, e.path) ? ' (set in the advanced editor)' : '';
        return h('div', { class: 'error-line', 'data-path': e.path }, prefix, e.message, fromAdv);
      }));
      // Mark the inputs named: /bounds/x/0 the lower, /bounds/x/1 the upper, otherwise all.
      ctl.forEach((c, i) => {
        if (list.some((e) => { const sub = e.path.slice(s.length); return !/^\/\d+$/.test(sub) || sub === `/${i}`; }))
          c.setAttribute('aria-invalid', 'true');
      });
    }
    if (by.has('advanced')) advancedBox.open = true;
  }

  function collect() {
    const doc = {};
    const name = inputs.name.value.trim();
    if (name) doc.name = name;
    doc.problem = inputs.problem.value;
    const b = {};
    for (const v of VARS) {
      const [lo, hi] = inputs[`bounds.${v.key}`].map((c) => parseValue(c.value));
      if (lo !== undefined || hi !== undefined) b[v.key] = [lo ?? null, hi ?? null];
    }
    if (Object.keys(b).length) doc.bounds = b;
    const cons = lists.constraints?.value();
    for (const f of SCALARS) {
      if (cons && (f.key === 'ws_crit' || f.key === 'reliability')) continue; // the list decides them
      const val = f.select ? inputs[f.key].value : parseValue(inputs[f.key].value);
      if (val !== undefined) doc[f.key] = val;
    }
    const preset = lists.preset?.value();
    if (preset) doc.preset = preset;
    if (cons) doc.constraints = cons;
    // Only when it is not the default: the form's document for the paper's
    // case stays {} plus the card's defaults, as before.
    if (inputs.algorithm.value && (lists.preset || inputs.algorithm.value !== cfg?.defaults.algorithm)) doc.robust = { algorithm: inputs.algorithm.value };
    const objectives = lists.objectives?.value();
    if (objectives) doc.robust = { ...doc.robust, objectives };
    const scen = lists.scenarios?.value();
    if (scen) Object.assign(doc, scen);
    return doc;
  }

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    clearErrors();
    status.className = 'form-status';
    status.textContent = '';
    let adv = {};
    const text = advanced.value.trim();
    if (text) {
      try { adv = JSON.parse(text); } catch (e) {
        showErrors([{ path: '', message: `not valid JSON: ${e.message}` }], {});
        advancedBox.open = true;
        return;
      }
      if (!isObject(adv)) {
        showErrors([{ path: '', message: 'the advanced fields must be a JSON object ({...})' }], {});
        advancedBox.open = true;
        return;
      }
    }
    const doc = deepMerge(collect(), adv);
    submit.disabled = true;
    status.textContent = 'Submitting…';
    try {
      const job = await api.submit(doc);
      status.className = 'form-status ok';
      status.dataset.jobId = job.id;
      status.replaceChildren('Submitted ', h('a', { href: `#/jobs/${job.id}`, 'data-testid': 'submitted-link' }, job.name || job.id),
        ': it is in the list.');
      onSubmitted?.(job);
    } catch (e) {
      status.className = 'form-status bad';
      if (e instanceof ApiError && e.errors.length) {
        showErrors(e.errors, adv);
        status.textContent = `Not submitted: ${e.problem?.detail ?? 'the job is not valid'} (see the marked fields).`;
      } else if (e instanceof ApiError && e.status === 401) {
        status.textContent = 'Not submitted: this qcard needs an API token (Advanced → API token).';
        advancedBox.open = true;
      } else {
        status.textContent = `Not submitted: ${e.message}`;
      }
    } finally {
      submit.disabled = false;
    }
  });
  // For a card that embeds this form (the New-study card, web/js/studies.js):
  // the document the fields and the advanced editor make (an Error when the
  // editor's JSON is not an object), and the API's errors beside the fields.
  form.qcarDocument = () => {
    const text = advanced.value.trim();
    const adv = text ? JSON.parse(text) : {};
    if (!isObject(adv)) throw new Error('the advanced fields must be a JSON object ({...})');
    return deepMerge(collect(), adv);
  };
  form.qcarShowErrors = (errors) => {
    clearErrors();
    if (errors.length) showErrors(errors, {});
  };
  return form;
}
