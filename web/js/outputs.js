// outputs.js - the outputs a job can constrain or optimise (issue 20:
// constraints [{output, max, reliability}], robust.objectives [{output, stat}])
// and how the page names them: a label for tables, an HTML label for Plotly,
// the unit, the result's histogram key and the prefix of its moments
// (<prefix>_mean, <prefix>_std in the taylor/uq and monte_carlo blocks).
import { isNum, moments } from './format.js';

export const OUTPUTS = {
  ws_max: { text: 'ws_max', html: 'ws<sub>max</sub>', what: 'maximum working space', unit: 'm', hist: 'ws', mom: 'ws' },
  aw: { text: 'a_w', html: 'a<sub>w</sub>', what: 'weighted RMS seat acceleration', unit: 'm/s²', hist: 'aw', mom: 'aw' },
  dtl: { text: 'dtl', html: 'dtl', what: 'dynamic tyre load RMS(F_d)/F_s', unit: '', hist: 'dtl', mom: 'dtl' },
  dtl_max: { text: 'dtl_max', html: 'dtl<sub>max</sub>', what: 'peak dynamic tyre load max|F_d|/F_s', unit: '', hist: 'dtl_max', mom: 'dtl_max' },
  liftoff: { text: 'liftoff', html: 'lift-off', what: 'fraction of the time the wheel is off the road', unit: '', hist: 'liftoff', mom: 'liftoff' },
  vdv: { text: 'VDV', html: 'VDV', what: 'vibration dose value', unit: 'm/s^1.75', hist: 'vdv', mom: 'vdv' },
  mtvv: { text: 'MTVV', html: 'MTVV', what: 'maximum transient vibration value (1 s)', unit: 'm/s²', hist: 'mtvv', mom: 'mtvv' },
  crest: { text: 'crest', html: 'crest', what: 'crest factor of the weighted acceleration', unit: '', hist: 'crest', mom: 'crest' },
};
export const OUTPUT_KEYS = Object.keys(OUTPUTS);
export const STATS = { mean: 'mean', std: 'std', variance: 'variance' };

// The result's units are ASCII ("m/s^2", "(m/s^2)^2"): the page writes ².
export const prettyUnit = (u) => String(u ?? '').replace(/\^2/g, '²');
const withUnit = (s, u) => (u ? `${s} (${u})` : s);

// A constraint as a sentence: "dtl ≤ 0.08 at reliability 90 %".
export function constraintLabel(c, { html = false } = {}) {
  const o = OUTPUTS[c.output] ?? { text: c.output, html: c.output, unit: '' };
  return `${html ? o.html : o.text} ≤ ${c.max}${o.unit ? ` ${o.unit}` : ''}`;
}

// The two objectives of a result: the result's own list (non-default
// robust.objectives), or the paper's aw mean and variance. Each with labels
// and the key of its value on a front point.
export function objectivesOf(result) {
  const list = Array.isArray(result?.objectives) && result.objectives.length === 2 ? result.objectives : null;
  if (!list) {
    return { custom: false, list: [
      { output: 'aw', stat: 'mean', name: 'aw_mean', unit: 'm/s²', key: 'f1', text: 'μ(a_w)', html: 'mean of a<sub>w</sub>' },
      { output: 'aw', stat: 'variance', name: 'aw_variance', unit: '(m/s²)²', key: 'f2', text: 'var(a_w)', html: 'variance of a<sub>w</sub>' },
    ] };
  }
  return { custom: true, list: list.map((o, i) => {
    const out = OUTPUTS[o.output] ?? { text: o.output, html: o.output };
    const word = { mean: 'mean', std: 'σ', variance: 'variance' }[o.stat] ?? o.stat;
    const sym = { mean: 'μ', std: 'σ', variance: 'var' }[o.stat] ?? o.stat;
    return { ...o, unit: prettyUnit(o.unit), key: i ? 'f2' : 'f1', text: `${sym}(${out.text})`, html: `${word} of ${out.html}` };
  }) };
}
// An objective's axis title: "f1 = mean of dtl" with its unit.
export const objectiveAxis = (o, i) => withUnit(`f<sub>${i + 1}</sub> = ${o.html}`, o.unit);

// The value of objective o for a design (its moment block): mean, std, or std².
export function objectiveOfDesign(d, o) {
  const m = moments(d);
  const p = OUTPUTS[o.output]?.mom ?? o.output;
  const mean = m?.[`${p}_mean`];
  const std = m?.[`${p}_std`];
  if (o.stat === 'mean') return isNum(mean) ? mean : null;
  if (o.stat === 'std') return isNum(std) ? std : null;
  return isNum(std) ? std * std : null;
}
// The value of objective o on a front point: its named key, else f1/f2.
export const objectiveOfPoint = (p, o) => (isNum(p?.[o.name]) ? p[o.name] : p?.[o.key]);
