// Tables I and II of a run summary (the `hitch sim --json` shape, server/app/summary_json.hpp:
// errors in metres, times in MILLISECONDS, null for non-finite), rendered into <table>s. Used by
// the live view, a run's detail and the comparison. With an id prefix, the Table I cells get ids
// `${prefix}-${body}-${part}-${stat}` (e.g. live-tractor-straight-mean).

const BODIES = ['tractor', 'trailer'];
const PARTS = ['straight', 'curved'];
const PHASES = ['preparation', 'feedback', 'overall'];

export const metres = (v) => (Number.isFinite(v) ? v.toFixed(3) : '–');
export const millis = (v) => (Number.isFinite(v) ? (v >= 100 ? v.toFixed(1) : v.toFixed(2)) : '–');

function el(tag, text, attrs) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = text;
  if (attrs) for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

function head(table, rows) {
  const thead = el('thead');
  for (const cells of rows) {
    const tr = el('tr');
    for (const c of cells) tr.append(el('th', c.text, c.attrs));
    thead.append(tr);
  }
  table.append(thead);
}

/** Table I: mean/max Euclidean error on straight and curved parts, tractor and trailer. */
export function renderTableI(table, summary, { prefix = null, caption = null } = {}) {
  table.textContent = '';
  if (caption) table.append(el('caption', caption));
  head(table, [
    [
      { text: '', attrs: { rowspan: '2' } },
      { text: 'straight, m', attrs: { colspan: '2', scope: 'colgroup' } },
      { text: 'curved, m', attrs: { colspan: '2', scope: 'colgroup' } },
    ],
    [{ text: 'mean' }, { text: 'max' }, { text: 'mean' }, { text: 'max' }],
  ]);
  const tbody = el('tbody');
  const errors = (summary && summary.errors_m) || {};
  for (const body of BODIES) {
    const tr = el('tr');
    tr.append(el('th', body, { scope: 'row' }));
    for (const part of PARTS) {
      const e = (errors[body] && errors[body][part]) || {};
      for (const stat of ['mean', 'max']) {
        const td = el('td', e.samples === 0 ? '–' : metres(e[stat]));
        if (prefix) td.id = `${prefix}-${body}-${part}-${stat}`;
        if (Number.isFinite(e.samples)) td.title = `${e.samples} samples`;
        tr.append(td);
      }
    }
    tbody.append(tr);
  }
  table.append(tbody);
}

const SHORT = { preparation: 'prep.', feedback: 'feedb.', overall: 'overall' };

/** Table II: per agent, median / p95 / max of preparation, feedback and overall times, ms.
 *  `compact`: short phase names (the comparison, where three tables stand side by side). */
export function renderTableII(table, summary, { caption = null, compact = false } = {}) {
  table.textContent = '';
  if (caption) table.append(el('caption', caption));
  head(table, [[{ text: 'agent' }, { text: 'ms', attrs: { title: 'milliseconds' } }, { text: 'median' }, { text: 'p95' }, { text: 'max' }]]);
  const tbody = el('tbody');
  const timing = (summary && Array.isArray(summary.timing_ms) && summary.timing_ms) || [];
  if (!timing.length) {
    const tr = el('tr');
    tr.append(el('td', 'no solver times', { colspan: '5' }));
    tbody.append(tr);
  }
  for (const agent of timing) {
    PHASES.forEach((phase, k) => {
      const tr = el('tr');
      // Compact: "decentralized-tractor" -> "tractor" (the structure is in the run's heading).
      const name = compact && agent.agent.includes('-') ? agent.agent.split('-').slice(1).join('-') : agent.agent;
      if (k === 0) tr.append(el('th', name, { rowspan: '3', scope: 'rowgroup', class: 'agent', title: agent.agent }));
      tr.append(el('th', compact ? SHORT[phase] : phase, { scope: 'row', title: phase }));
      const t = agent[phase] || {};
      for (const stat of ['median', 'p95', 'max']) tr.append(el('td', millis(t[stat])));
      if (phase === 'overall') tr.className = 'overall';
      tbody.append(tr);
    });
  }
  table.append(tbody);
}

/** A one-line description of a summary: controller, solver, samples, failures. */
export function summaryLine(summary) {
  if (!summary) return '';
  const parts = [
    `${summary.controller || '?'} (${summary.solver || '?'})`,
    `${summary.samples ?? 0} samples`,
    `${summary.solver_failures ?? 0} solver failures`,
  ];
  if (Number.isFinite(summary.fallback_commands)) parts.push(`${summary.fallback_commands} fallbacks`);
  return parts.join(' · ');
}
