// Plots with uPlot: the live plots of the stream (tracking errors with the curved parts marked,
// per-agent solver times on a log scale with the sampling period as a line, the slip estimates
// mu, kappa, eta), each over a bounded window (the last 120 s, so memory stays flat), and the
// static plots of the history (a run's errors and timing, runs overlaid). Every plot container
// carries data-points (samples plotted) and data-last (last value of its first series).

import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { AGENT_COLORS, COLORS } from './theme.js';

export const WINDOW_S = 120;
const HEIGHT_PX = 230;
const FONT = '600 15px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';

const plots = new WeakMap(); // container -> uPlot
const observed = new WeakSet(); // containers with a ResizeObserver

const pad = (n) => String(n).padStart(2, '0');
const clock = (s) => {
  const d = new Date(s * 1000);
  return `${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}`;
};

/** The x axis: wall-clock HH:MM:SS at whole-second steps (live), or seconds (history). */
function xAxis(time, label) {
  if (!time) return axis({ label, labelSize: 24 });
  return axis({
    space: 90,
    incrs: [1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1800, 3600],
    values: (u, splits) => splits.map(clock),
  });
}

/** The x series (its legend entry shows the time under the cursor). */
function xSeries(time) {
  return time
    ? { label: 'time', value: (u, v) => (v == null ? '–' : clock(v)) }
    : { label: 't', value: (u, v) => (v == null ? '–' : `${v.toFixed(1)} s`) };
}

/** Log-scale ticks at the powers of ten only (fewer, legible lines). */
function powersOfTen(u, axisIdx, min, max) {
  const out = [];
  if (!(min > 0) || !(max > 0)) return out;
  for (let e = Math.floor(Math.log10(min)); e <= Math.ceil(Math.log10(max)); e += 1) {
    const v = 10 ** e;
    if (v >= min * 0.999 && v <= max * 1.001) out.push(v);
  }
  return out;
}

function axis(extra = {}) {
  return {
    stroke: '#000',
    font: FONT,
    labelFont: FONT,
    grid: { stroke: '#d5d9de', width: 1 },
    ticks: { stroke: '#555', width: 1 },
    ...extra,
  };
}

const ms = (v) => {
  if (v == null) return '';
  const m = v * 1000;
  if (m >= 10) return m.toFixed(0);
  if (m >= 1) return m.toFixed(1);
  if (m >= 0.1) return m.toFixed(2);
  return m.toPrecision(1);
};

function widthOf(el) {
  return Math.max(200, Math.floor(el.clientWidth || el.getBoundingClientRect().width || 600));
}

/** Replaces the plot in `el` (one plot per container), resized with its container. */
function mount(el, opts, data) {
  const old = plots.get(el);
  if (old) old.destroy();
  el.textContent = '';
  const u = new uPlot({ width: widthOf(el), height: HEIGHT_PX, padding: [null, 36, null, null], ...opts }, data, el);
  plots.set(el, u);
  if (!observed.has(el)) {
    observed.add(el);
    let lastWidth = 0;
    new ResizeObserver(() => {
      const p = plots.get(el);
      const w = el.clientWidth;
      if (p && w > 0 && Math.abs(w - lastWidth) > 2) {
        lastWidth = w;
        p.setSize({ width: Math.floor(w), height: HEIGHT_PX });
      }
    }).observe(el);
  }
  return u;
}

function setAttributes(el, data) {
  const n = data[0] ? data[0].length : 0;
  el.dataset.points = String(n);
  const first = data[1];
  const last = first && n ? first[n - 1] : null;
  el.dataset.last = last == null ? '' : String(last);
}

/** A uPlot hook that shades where the tractor is on a curve (full height) and marks the
 *  trailer's curved parts with a strip along the bottom. curves() -> {tractor: [], trailer: []}
 *  aligned with the x data. */
function curveBands(curves) {
  return (u) => {
    const c = curves();
    const x = u.data[0];
    if (!c || !x || x.length < 2) return;
    const { ctx } = u;
    const { left, top, width, height } = u.bbox;
    const strip = Math.round(10 * uPlot.pxRatio);
    const band = (flags, y, h, color) => {
      ctx.fillStyle = color;
      let start = -1;
      for (let i = 0; i <= x.length; i += 1) {
        const on = i < x.length && flags[i];
        if (on && start < 0) start = i;
        if (!on && start >= 0) {
          const x0 = u.valToPos(x[start], 'x', true);
          const x1 = u.valToPos(x[Math.min(i, x.length - 1)], 'x', true);
          const a = Math.max(left, x0);
          const b = Math.min(left + width, Math.max(x1, x0 + 1));
          if (b > a) ctx.fillRect(a, y, b - a, h);
          start = -1;
        }
      }
    };
    ctx.save();
    band(c.tractor, top, height, COLORS.curveTractor);
    band(c.trailer, top + height - strip, strip, COLORS.curveTrailer);
    ctx.restore();
  };
}

function errorOptions({ time, curves, title }) {
  return {
    title,
    scales: { x: { time }, y: { range: (u, min, max) => [0, Math.max(0.05, max * 1.1 || 0.05)] } },
    axes: [xAxis(time, 't since the run start, s'), axis({ label: 'error, m', size: 64 })],
    series: [
      xSeries(time),
      { label: 'tractor', stroke: COLORS.tractor, width: 3, value: (u, v) => (v == null ? '–' : v.toFixed(3)) },
      { label: 'trailer', stroke: COLORS.trailer, width: 3, dash: [10, 5], value: (u, v) => (v == null ? '–' : v.toFixed(3)) },
    ],
    hooks: { drawClear: [curveBands(curves)] },
    legend: { live: true },
  };
}

function timingOptions({ time, labels }) {
  const series = [xSeries(time)];
  labels.forEach((name, k) => {
    const [prep, fb] = AGENT_COLORS[k] || AGENT_COLORS[0];
    series.push({ label: `${name} preparation`, stroke: prep, width: 3, value: (u, v) => ms(v) });
    series.push({ label: `${name} feedback`, stroke: fb, width: 2.5, dash: [8, 4], value: (u, v) => ms(v) });
  });
  series.push({ label: 'sampling period', stroke: COLORS.period, width: 3, dash: [3, 4], value: (u, v) => ms(v) });
  return {
    scales: { x: { time }, y: { distr: 3, log: 10 } },
    axes: [
      xAxis(time, 't since the run start, s'),
      axis({ label: 'time, ms (log)', size: 70, splits: powersOfTen, values: (u, splits) => splits.map(ms) }),
    ],
    series,
  };
}

const positive = (v) => (Number.isFinite(v) && v > 0 ? v : null);
const finite = (v) => (Number.isFinite(v) ? v : null);

/** The three live plots of the stream. */
export class LivePlots {
  constructor(errorsEl, timingEl, slipEl) {
    this.els = { errors: errorsEl, timing: timingEl, slip: slipEl };
    this.period = null;
    this.errors = [[], [], []];
    this.curves = { tractor: [], trailer: [] };
    this.timing = null;
    this.agents = null;
    this.slip = [[], [], [], []];
    this.dirty = true;
    this.errorsPlot = mount(errorsEl, errorOptions({ time: true, curves: () => this.curves }), this.errors);
    this.slipPlot = mount(
      slipEl,
      {
        scales: {
          x: { time: true },
          y: { range: (u, min, max) => [Math.min(min ?? 0.8, 0.8) - 0.02, Math.max(max ?? 1.05, 1.05) + 0.02] },
        },
        axes: [xAxis(true), axis({ label: 'factor', size: 64, values: (u, s) => s.map((v) => v.toFixed(2)) })],
        series: [
          xSeries(true),
          { label: 'mu', stroke: COLORS.mu, width: 3, value: (u, v) => (v == null ? '–' : v.toFixed(4)) },
          { label: 'kappa', stroke: COLORS.kappa, width: 3, dash: [10, 5], value: (u, v) => (v == null ? '–' : v.toFixed(4)) },
          { label: 'eta', stroke: COLORS.eta, width: 3, dash: [3, 4], value: (u, v) => (v == null ? '–' : v.toFixed(4)) },
        ],
      },
      this.slip,
    );
    this.setAgents([]);
    for (const el of Object.values(this.els)) setAttributes(el, [[]]);
    setInterval(() => this.flush(), 250);
  }

  /** The sampling period (status loop.period_s). */
  setPeriod(periodS) {
    if (Number.isFinite(periodS) && periodS > 0) this.period = periodS;
  }

  /** (Re)creates the timing plot for these agent names (the structure changed). */
  setAgents(names) {
    this.agents = names.slice(0, 2);
    this.timing = [[]];
    for (let k = 0; k < this.agents.length * 2 + 1; k += 1) this.timing.push([]);
    this.timingPlot = mount(this.els.timing, timingOptions({ time: true, labels: this.agents }), this.timing);
    this.dirty = true;
  }

  onTelemetry(msg) {
    const t = msg.time_unix_ms / 1000;
    const e = msg.error_m || {};
    const c = msg.on_curve || {};
    this.errors[0].push(t);
    this.errors[1].push(finite(e.tractor));
    this.errors[2].push(finite(e.trailer));
    this.curves.tractor.push(Boolean(c.tractor));
    this.curves.trailer.push(Boolean(c.trailer));

    const agents = (msg.timing_s && Array.isArray(msg.timing_s.agents) && msg.timing_s.agents) || [];
    const names = agents.map((a) => a.agent);
    if (names.length && names.join() !== this.agents.join()) this.setAgents(names);
    this.timing[0].push(t);
    this.agents.forEach((name, k) => {
      const a = agents[k] && agents[k].agent === name ? agents[k] : null;
      this.timing[1 + 2 * k].push(a ? positive(a.preparation) : null);
      this.timing[2 + 2 * k].push(a ? positive(a.feedback) : null);
    });
    this.timing[this.timing.length - 1].push(this.period);

    const s = msg.slip || {};
    this.slip[0].push(t);
    this.slip[1].push(finite(s.mu));
    this.slip[2].push(finite(s.kappa));
    this.slip[3].push(finite(s.eta));

    const cutoff = t - WINDOW_S;
    trim(this.errors, cutoff, [this.curves.tractor, this.curves.trailer]);
    trim(this.timing, cutoff, []);
    trim(this.slip, cutoff, []);
    this.dirty = true;
  }

  flush() {
    if (!this.dirty) return;
    this.dirty = false;
    this.errorsPlot.setData(this.errors);
    this.timingPlot.setData(this.timing);
    this.slipPlot.setData(this.slip);
    setAttributes(this.els.errors, this.errors);
    setAttributes(this.els.timing, this.timing);
    setAttributes(this.els.slip, this.slip);
  }

  /** After the view became visible again. */
  resize() {
    for (const el of Object.values(this.els)) {
      const p = plots.get(el);
      if (p && el.clientWidth > 0) p.setSize({ width: widthOf(el), height: HEIGHT_PX });
    }
  }
}

/** Drops the samples older than `cutoff` from the columns (x first) and the extra arrays. */
function trim(columns, cutoff, extra) {
  const x = columns[0];
  let n = 0;
  while (n < x.length && x[n] < cutoff) n += 1;
  if (!n) return;
  for (const col of columns) col.splice(0, n);
  for (const col of extra) col.splice(0, n);
}

/** A run's errors against its time (s since its start), curved parts marked. */
export function runErrorPlot(el, x, tractor, trailer, curveTractor, curveTrailer) {
  const data = [x, tractor, trailer];
  mount(el, errorOptions({ time: false, curves: () => ({ tractor: curveTractor, trailer: curveTrailer }) }), data);
  setAttributes(el, data);
}

/** A run's per-agent solver times (s) with the sampling period. agents: [{name, prep, fb}]. */
export function runTimingPlot(el, x, agents, periodS) {
  const data = [x];
  for (const a of agents) data.push(a.prep.map(positive), a.fb.map(positive));
  data.push(x.map(() => (periodS > 0 ? periodS : null)));
  mount(el, timingOptions({ time: false, labels: agents.map((a) => a.name) }), data);
  setAttributes(el, data);
}

/** The tracking error of several runs overlaid (against each run's own time). runs: [{label,
 *  x: [...], y: [...]}]; `what` names the body in the axis label. */
export function overlayPlot(el, runs, what) {
  const data = runs.length ? uPlot.join(runs.map((r) => [r.x, r.y])) : [[]];
  const series = [xSeries(false)];
  runs.forEach((r, k) => {
    series.push({
      label: r.label,
      stroke: COLORS.runs[k % COLORS.runs.length],
      width: 3,
      dash: [null, [10, 5], [3, 4]][k % 3] || undefined,
      spanGaps: true,
      value: (u, v) => (v == null ? '–' : v.toFixed(3)),
    });
  });
  mount(
    el,
    {
      scales: { x: { time: false }, y: { range: (u, min, max) => [0, Math.max(0.05, max * 1.1 || 0.05)] } },
      axes: [axis({ label: 't since the run start, s', labelSize: 24 }), axis({ label: `${what} error, m`, size: 64 })],
      series,
    },
    data,
  );
  el.dataset.series = String(runs.length);
  setAttributes(el, data);
}
