// Tables I and II of the current run, live: while a run is open (status.run / telemetry run_id)
// polls GET /api/v1/runs/{id}/summary every ~2 s (computed from the stored samples for a
// running run) and renders #live-table-i / #live-table-ii with data-run-id. A new run is first
// looked up in the runs list (always 200) so that its summary is only asked for once the store
// has it; when the run ends, its final summary is fetched once and kept on screen.

import { api } from './api.js';
import { renderTableI, renderTableII, summaryLine } from './tables.js';

const POLL_MS = 2000;

export class LiveSummary {
  constructor(tableI, tableII, caption, isOnline) {
    this.tableI = tableI;
    this.tableII = tableII;
    this.caption = caption;
    this.isOnline = isOnline;
    this.runId = null; // the open run
    this.readable = new Set(); // runs the store has
    this.shownRunId = null;
    this.finalPending = null; // an ended run whose final summary is still to fetch
    this.busy = false;
    renderTableI(tableI, null, { prefix: 'live' });
    renderTableII(tableII, null);
    tableI.dataset.runId = '';
    tableII.dataset.runId = '';
    caption.textContent = 'No run yet: engage guidance to start one.';
    setInterval(() => this.poll(), POLL_MS);
  }

  /** The open run's id, or null between runs. */
  setRun(id) {
    const runId = Number.isInteger(id) ? id : null;
    if (runId === this.runId) return;
    if (this.runId !== null) this.finalPending = this.runId;
    this.runId = runId;
    if (runId !== null) setTimeout(() => this.poll(), 300);
  }

  async poll() {
    if (this.busy || !this.isOnline()) return;
    const id = this.finalPending ?? this.runId;
    if (id === null) return;
    this.busy = true;
    try {
      if (!this.readable.has(id)) {
        const list = await api.runs({ limit: 1 });
        const newest = list.ok && list.data && list.data.runs && list.data.runs[0];
        if (!newest || newest.id < id) return;
        this.readable.add(id);
      }
      const answer = await api.runSummary(id);
      if (!answer.ok || !answer.data) return;
      if (this.finalPending === id) this.finalPending = null;
      this.render(id, answer.data, id !== this.runId);
    } finally {
      this.busy = false;
    }
  }

  render(id, summary, ended) {
    renderTableI(this.tableI, summary, { prefix: 'live' });
    renderTableII(this.tableII, summary);
    this.tableI.dataset.runId = String(id);
    this.tableII.dataset.runId = String(id);
    this.shownRunId = id;
    this.caption.textContent = `Run ${id}${ended ? ' (ended)' : ' (open, updating)'} · ${summaryLine(summary)}`;
  }
}
