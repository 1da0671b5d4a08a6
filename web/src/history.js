// History: the runs list (GET /api/v1/runs with controller / from / to / trajectory filters,
// paginated), one run opened (its error and timing plots from GET .../samples?every=N, N chosen
// for at most ~5000 rows, its Tables I/II from GET .../summary, a CSV download link), and two or
// three runs compared side by side (their tables next to each other, their errors overlaid).

import { api, getToken } from './api.js';
import { overlayPlot, runErrorPlot, runTimingPlot } from './plots.js';
import { renderTableI, renderTableII, summaryLine } from './tables.js';

const $ = (id) => document.getElementById(id);
const PAGE = 20;
const MAX_ROWS = 5000;
const MAX_COMPARE_ROWS = 2000;
const MAX_COMPARE = 3;

function el(tag, text, attrs) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = text;
  if (attrs) for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

const when = (ms) => (Number.isFinite(ms) ? new Date(ms).toLocaleString() : '–');
const short = (ms) =>
  Number.isFinite(ms)
    ? new Date(ms).toLocaleString([], { month: 'short', day: 'numeric', hour: '2-digit', minute: '2-digit', second: '2-digit' })
    : '–';
const duration = (s) => {
  if (!Number.isFinite(s)) return '–';
  if (s < 120) return `${s.toFixed(1)} s`;
  return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s`;
};

/** The columns of a samples answer by name: col('t_s') -> array (null when absent). */
function columnsOf(samples) {
  const names = (samples && samples.columns) || [];
  const rows = (samples && samples.rows) || [];
  return (name) => {
    const k = names.indexOf(name);
    return k < 0 ? null : rows.map((r) => r[k]);
  };
}

function everyFor(sampleCount, maxRows) {
  return Math.max(1, Math.ceil((Number(sampleCount) || 0) / maxRows));
}

function isLoopback() {
  const h = location.hostname;
  return h === 'localhost' || h === '127.0.0.1' || h === '[::1]' || h === '::1';
}

export class History {
  constructor({ isOnline, periodS }) {
    this.isOnline = isOnline;
    this.periodS = periodS;
    this.offset = 0;
    this.selected = new Set();
    this.pageKey = '';
    this.query = {};
    this.tbody = $('runs-table');
    $('runs-apply').addEventListener('click', () => {
      this.offset = 0;
      this.readFilters();
      this.refresh(true);
    });
    $('runs-prev').addEventListener('click', () => {
      this.offset = Math.max(0, this.offset - PAGE);
      this.refresh(true);
    });
    $('runs-next').addEventListener('click', () => {
      if (this.nextOffset != null) this.offset = this.nextOffset;
      this.refresh(true);
    });
    $('runs-compare').addEventListener('click', () => this.compare([...this.selected]));
    $('run-csv').addEventListener('click', (e) => this.downloadWithToken(e));
    this.readFilters();
    this.updateCompareButton();
  }

  readFilters() {
    const q = {};
    const controller = $('runs-filter-controller').value;
    if (controller) q.controller = controller;
    const from = $('runs-filter-from').value;
    const to = $('runs-filter-to').value;
    if (from && Number.isFinite(new Date(from).getTime())) q.from = new Date(from).getTime();
    if (to && Number.isFinite(new Date(to).getTime())) q.to = new Date(to).getTime();
    const trajectory = $('runs-filter-trajectory').value;
    if (trajectory) q.trajectory = trajectory;
    this.query = q;
  }

  /** The trajectory filter's choices (the stored trajectories and the built-in path). */
  async loadTrajectoryChoices() {
    const answer = await api.trajectories();
    if (!answer.ok || !answer.data) return;
    const select = $('runs-filter-trajectory');
    const current = select.value;
    const seen = new Map([['figure-8', 'figure-8 (built-in)']]);
    for (const t of answer.data.trajectories || []) if (!seen.has(t.id)) seen.set(t.id, `${t.name} (${t.id})`);
    const options = [el('option', 'any', { value: '' })];
    for (const [id, label] of seen) options.push(el('option', label, { value: id }));
    select.replaceChildren(...options);
    select.value = seen.has(current) ? current : '';
  }

  /** Reloads the current page; `force` re-renders even if nothing changed. */
  async refresh(force = false) {
    if (!this.isOnline()) return;
    const answer = await api.runs({ ...this.query, limit: PAGE, offset: this.offset });
    const message = $('runs-message');
    if (!answer.ok || !answer.data) {
      message.textContent = `Cannot load the runs: ${answer.error ? answer.error.message : 'no answer'}`;
      message.dataset.ok = 'false';
      return;
    }
    message.textContent = '';
    delete message.dataset.ok;
    const page = answer.data;
    const key = JSON.stringify(page);
    if (!force && key === this.pageKey) return;
    this.pageKey = key;
    this.nextOffset = page.next_offset;
    const runs = page.runs || [];
    $('runs-empty').hidden = runs.length > 0;
    $('runs-empty').textContent = Object.keys(this.query).length ? 'No run matches these filters.' : 'No runs yet: a run is recorded each time guidance is engaged.';
    $('runs-page').textContent = runs.length ? `${this.offset + 1}–${this.offset + runs.length} of ${page.total}` : `0 of ${page.total ?? 0}`;
    $('runs-prev').disabled = this.offset === 0;
    $('runs-next').disabled = page.next_offset == null;
    this.tbody.replaceChildren(...runs.map((r) => this.row(r)));
  }

  row(r) {
    const tr = el('tr', null, { 'data-run-id': String(r.id) });
    const check = el('input', null, { type: 'checkbox', class: 'run-compare', 'aria-label': `compare run ${r.id}` });
    check.checked = this.selected.has(r.id);
    check.addEventListener('change', () => {
      if (check.checked && this.selected.size >= MAX_COMPARE) {
        check.checked = false;
        $('runs-message').textContent = `At most ${MAX_COMPARE} runs can be compared.`;
        return;
      }
      if (check.checked) this.selected.add(r.id);
      else this.selected.delete(r.id);
      this.updateCompareButton();
    });
    const label = el('label', null, { class: 'check' });
    label.append(check);
    const first = el('td');
    first.append(label);
    const open = el('button', 'Open', { type: 'button', class: 'run-open' });
    open.addEventListener('click', () => this.open(r.id));
    const last = el('td');
    last.append(open);
    const outcome = el('td', r.state === 'running' ? 'running' : r.outcome || r.state, { class: `outcome ${r.state}` });
    if (r.reason) outcome.append(el('span', r.reason, { class: 'reason' }));
    tr.append(
      first,
      el('td', String(r.id)),
      el('td', r.controller),
      el('td', r.trajectory_id),
      el('td', short(r.started_unix_ms), { title: when(r.started_unix_ms) }),
      el('td', duration(r.duration_s)),
      el('td', String(r.sample_count ?? '–')),
      outcome,
      last,
    );
    return tr;
  }

  updateCompareButton() {
    const n = this.selected.size;
    const button = $('runs-compare');
    button.disabled = n < 2 || n > MAX_COMPARE;
    button.textContent = n >= 2 ? `Compare ${n} runs` : 'Compare (select 2–3)';
  }

  async open(id) {
    const detail = $('run-detail');
    const message = $('run-message');
    message.textContent = `Loading run ${id}…`;
    detail.hidden = false;
    const meta = await api.run(id);
    if (!meta.ok || !meta.data) {
      message.textContent = `Run ${id}: ${meta.error ? meta.error.message : 'no answer'}`;
      return;
    }
    const run = meta.data;
    const every = everyFor(run.sample_count, MAX_ROWS);
    const [summary, samples] = await Promise.all([
      api.runSummary(id),
      run.sample_count > 0 ? api.runSamples(id, { every }) : Promise.resolve({ ok: true, data: { columns: [], rows: [] } }),
    ]);
    detail.dataset.runId = String(id);
    $('run-title').textContent = `Run ${id}: ${run.controller} on ${run.trajectory_id}`;
    $('run-meta').textContent = `${when(run.started_unix_ms)} · ${duration(run.duration_s)} · ${run.sample_count} samples${
      every > 1 ? ` (plotted every ${every}th)` : ''
    } · ${run.state}${run.outcome ? `, ${run.outcome}` : ''}${run.reason ? ` (${run.reason})` : ''} · ${run.scenario_or_transport}`;
    const s = summary.ok ? summary.data : null;
    renderTableI($('run-table-i'), s, { prefix: 'run' });
    renderTableII($('run-table-ii'), s);
    $('run-summary-line').textContent = s ? summaryLine(s) : `No summary: ${summary.error ? summary.error.message : 'no answer'}`;
    const col = columnsOf(samples.ok ? samples.data : null);
    const x = col('t_s') || [];
    runErrorPlot(
      $('run-plot-errors'),
      x,
      col('tractor_error_m') || [],
      col('trailer_error_m') || [],
      (col('tractor_on_curve') || []).map(Boolean),
      (col('trailer_on_curve') || []).map(Boolean),
    );
    const agents = [];
    for (const k of [0, 1]) {
      const names = col(`agent${k}`) || [];
      const name = names.find((n) => n);
      if (name) agents.push({ name, prep: col(`agent${k}_preparation_s`), fb: col(`agent${k}_feedback_s`) });
    }
    const period = run.config && run.config.loop && Number(run.config.loop.period_s);
    runTimingPlot($('run-plot-timing'), x, agents, period > 0 ? period : this.periodS());
    const csv = $('run-csv');
    csv.href = api.runCsvUrl(id).toString();
    csv.setAttribute('download', `run-${id}.csv`);
    message.textContent = samples.ok ? '' : `Samples: ${samples.error ? samples.error.message : 'no answer'}`;
  }

  /** From the network a read may need the token, which a plain link cannot send. */
  async downloadWithToken(event) {
    if (!getToken() || isLoopback()) return;
    event.preventDefault();
    const link = event.currentTarget;
    const response = await fetch(link.href, { headers: { Authorization: `Bearer ${getToken()}` } }).catch(() => null);
    if (!response || !response.ok) {
      $('run-message').textContent = 'CSV download failed.';
      return;
    }
    const url = URL.createObjectURL(await response.blob());
    const a = el('a', null, { href: url, download: link.getAttribute('download') || 'run.csv' });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  }

  async compare(ids) {
    if (ids.length < 2) return;
    ids.sort((a, b) => a - b);
    const view = $('compare-view');
    view.hidden = false;
    $('compare-message').textContent = `Loading runs ${ids.join(', ')}…`;
    const loaded = await Promise.all(
      ids.map(async (id) => {
        const meta = await api.run(id);
        if (!meta.ok || !meta.data) return { id, error: meta.error ? meta.error.message : 'no answer' };
        const [summary, samples] = await Promise.all([
          api.runSummary(id),
          meta.data.sample_count > 0
            ? api.runSamples(id, { every: everyFor(meta.data.sample_count, MAX_COMPARE_ROWS) })
            : Promise.resolve({ ok: true, data: { columns: [], rows: [] } }),
        ]);
        return { id, run: meta.data, summary: summary.ok ? summary.data : null, samples: samples.ok ? samples.data : null };
      }),
    );
    const grid = $('compare-tables');
    grid.replaceChildren();
    const tractor = [];
    const trailer = [];
    const problems = [];
    for (const r of loaded) {
      if (r.error) {
        problems.push(`run ${r.id}: ${r.error}`);
        continue;
      }
      const box = el('div', null, { class: 'compare-column' });
      box.append(el('h3', `Run ${r.id}: ${r.run.controller}`));
      box.append(el('p', `${r.run.trajectory_id} · ${when(r.run.started_unix_ms)} · ${duration(r.run.duration_s)}`, { class: 'meta' }));
      const t1 = el('table', null, { class: 'figures compare-table', 'data-run-id': String(r.id) });
      renderTableI(t1, r.summary, { caption: 'Table I: error' });
      const t2 = el('table', null, { class: 'figures compare-table-ii', 'data-run-id': String(r.id) });
      renderTableII(t2, r.summary, { caption: 'Table II: solver times, ms', compact: true });
      box.append(t1, t2);
      if (r.summary) box.append(el('p', summaryLine(r.summary), { class: 'meta' }));
      grid.append(box);
      const col = columnsOf(r.samples);
      const x = col('t_s') || [];
      const label = `run ${r.id} ${r.run.controller}`;
      tractor.push({ label, x, y: col('tractor_error_m') || [] });
      trailer.push({ label, x, y: col('trailer_error_m') || [] });
    }
    overlayPlot($('compare-plot'), tractor, 'tractor');
    overlayPlot($('compare-plot-trailer'), trailer, 'trailer');
    $('compare-message').textContent = problems.join('; ');
    view.scrollIntoView({ behavior: 'smooth', block: 'start' });
  }
}
