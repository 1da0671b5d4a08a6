// History: two finished runs (centralized, then decentralized, made through the API) are listed
// with their controllers, filtered, one is opened (Table I equal to its stored summary, its error
// plot holding every sample, the CSV download), and the two are compared side by side.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import { attr, cellNumber, numAttr, scenario, sleep, waitFor } from './support.mjs';

const BODIES = ['tractor', 'trailer'];
const PARTS = ['straight', 'curved'];

/** A datetime-local value (browser and Node share the machine's time zone). */
function localInput(ms) {
  const d = new Date(ms);
  const p = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())}T${p(d.getHours())}:${p(d.getMinutes())}`;
}

/** The run ids shown in #runs-table, in order. */
async function shownRuns(page) {
  return page.locator('#runs-table tr[data-run-id]').evaluateAll((rows) => rows.map((r) => Number(r.dataset.runId)));
}

async function applyFilters(page, { controller = '', from = '', to = '' }) {
  await page.selectOption('#runs-filter-controller', controller);
  await page.fill('#runs-filter-from', from);
  await page.fill('#runs-filter-to', to);
  await page.click('#runs-apply');
}

/** Table I's expected text for a summary: [body][part][stat] -> "0.123" or "–". */
function expectedCell(summary, body, part, stat) {
  const e = summary.errors_m[body][part];
  return e.samples === 0 ? '–' : e[stat].toFixed(3);
}

scenario('history: finished runs listed, filtered, opened with their figures, compared', async (s) => {
  const { page, api } = s;

  // ---- Two runs through the API: the service engaged centralized at start (run A), a switch
  // to decentralized ends it and begins run B, a disengage ends B.
  const first = await api.status();
  assert.equal(first.mode, 'centralized');
  const runA = first.run.id;
  await sleep(4000);
  const toDecentralized = await api.post('/api/v1/mode', { mode: 'decentralized' });
  assert.equal(toDecentralized.status, 200, toDecentralized.text);
  const second = await api.waitStatus('a new run after the switch', (st) => st.run && st.run.id !== runA, { timeoutMs: 5000 });
  const runB = second.run.id;
  await sleep(4000);
  const off = await api.post('/api/v1/disengage', {});
  assert.equal(off.status, 200, off.text);
  await api.waitStatus('standby, no run', (st) => st.supervisor.state === 'standby' && st.run === null, { timeoutMs: 5000 });
  const runs = await waitFor('both runs ended in GET /runs', async () => {
    const all = (await api.get('/api/v1/runs')).runs;
    const a = all.find((r) => r.id === runA);
    const b = all.find((r) => r.id === runB);
    return a && b && a.state === 'ended' && b.state === 'ended' ? { a, b, all } : false;
  });
  assert.equal(runs.a.controller, 'centralized');
  assert.equal(runs.b.controller, 'decentralized');
  assert.ok(runs.a.sample_count >= 20 && runs.b.sample_count >= 20, `samples: A ${runs.a.sample_count}, B ${runs.b.sample_count}`);
  s.note(`runs: A ${runA} centralized ${runs.a.sample_count} samples, B ${runB} decentralized ${runs.b.sample_count} samples`);

  // ---- The list.
  await page.click('#tab-history');
  await page.locator('#view-history').waitFor({ state: 'visible' });
  await waitFor('both runs in #runs-table', async () => {
    const ids = await shownRuns(page);
    return ids.includes(runA) && ids.includes(runB);
  });
  assert.deepEqual(await shownRuns(page), runs.all.map((r) => r.id), '#runs-table vs GET /runs (newest first)');
  for (const r of [runs.a, runs.b]) {
    const cells = await page.locator(`#runs-table tr[data-run-id="${r.id}"] td`).allInnerTexts();
    assert.ok(cells.map((c) => c.trim()).includes(r.controller), `row ${r.id} shows ${r.controller}: ${JSON.stringify(cells)}`);
    assert.ok(cells.map((c) => c.trim()).includes(String(r.sample_count)), `row ${r.id} shows ${r.sample_count} samples: ${JSON.stringify(cells)}`);
  }

  // ---- Filters: by controller, by start time.
  await applyFilters(page, { controller: 'decentralized' });
  await waitFor('only run B with controller = decentralized', async () => JSON.stringify(await shownRuns(page)) === JSON.stringify([runB]));
  const tomorrow = Date.now() + 24 * 3600 * 1000;
  await applyFilters(page, { from: localInput(tomorrow) });
  await waitFor('no run from tomorrow on', async () => (await shownRuns(page)).length === 0 && page.locator('#runs-empty').isVisible());
  await applyFilters(page, { from: localInput(runs.a.started_unix_ms - 120000), to: localInput(tomorrow) });
  await waitFor('both runs in [start - 2 min, tomorrow)', async () => {
    const ids = await shownRuns(page);
    return ids.includes(runA) && ids.includes(runB);
  });
  await applyFilters(page, {});
  await waitFor('the whole list again', async () => (await shownRuns(page)).length === runs.all.length);

  // ---- Open run A: its Table I is its stored summary, its plot every sample.
  const summaryA = await api.get(`/api/v1/runs/${runA}/summary`);
  const samplesA = await api.get(`/api/v1/runs/${runA}/samples`);
  await page.locator(`#runs-table tr[data-run-id="${runA}"] .run-open`).click();
  await page.locator(`#run-detail[data-run-id="${runA}"]`).waitFor({ state: 'visible', timeout: 15000 });
  let compared = 0;
  for (const body of BODIES) {
    for (const part of PARTS) {
      for (const stat of ['mean', 'max']) {
        const cell = page.locator(`#run-table-i #run-${body}-${part}-${stat}`);
        const want = expectedCell(summaryA, body, part, stat);
        assert.equal((await cell.textContent()).trim(), want, `#run-table-i ${body} ${part} ${stat}`);
        if (want !== '–') compared += 1;
      }
    }
  }
  assert.ok(compared >= 2, 'Table I compared on at least one part with samples');
  const tractorPart = summaryA.errors_m.tractor.straight.samples > 0 ? 'straight' : 'curved';
  s.note(
    `run ${runA} Table I: tractor ${tractorPart} mean ${(await page.locator(`#run-tractor-${tractorPart}-mean`).textContent()).trim()} ` +
      `(summary ${summaryA.errors_m.tractor[tractorPart].mean}); ${compared} cells compared`,
  );
  const tableII = await page.locator('#run-table-ii').innerText();
  for (const agent of summaryA.timing_ms) assert.ok(tableII.includes(agent.agent), `#run-table-ii names agent ${agent.agent}`);
  const plotted = await numAttr(page, '#run-plot-errors', 'data-points');
  assert.ok(plotted > 0, `#run-plot-errors[data-points] = ${plotted}`);
  assert.equal(plotted, samplesA.rows.length, '#run-plot-errors plots every sample of a short run');

  // The CSV link: a real download in the browser.
  const href = await attr(page, 'a#run-csv', 'href');
  assert.match(href, new RegExp(`/api/v1/runs/${runA}/samples\\?format=csv$`));
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click('a#run-csv')]);
  assert.equal(download.suggestedFilename(), `run-${runA}.csv`);
  const csv = fs.readFileSync(await download.path(), 'utf8').trimEnd().split('\n');
  const header = csv[0].split(',');
  assert.ok(header.includes('tractor_error_m'), `CSV header: ${csv[0]}`);
  assert.equal(csv.length - 1, samplesA.rows.length, 'CSV rows vs samples');
  const k = header.indexOf('tractor_error_m');
  const j = samplesA.columns.indexOf('tractor_error_m');
  assert.equal(Number(csv[1].split(',')[k]), samplesA.rows[0][j], 'first CSV tractor_error_m vs JSON samples');
  s.note(`CSV download: ${csv.length - 1} rows, ${header.length} columns`);

  await s.shot('history');

  // ---- Compare A and B.
  assert.equal(await page.locator('#runs-compare').isDisabled(), true, 'compare needs two runs');
  await page.locator(`#runs-table tr[data-run-id="${runA}"] .run-compare`).check();
  await page.locator(`#runs-table tr[data-run-id="${runB}"] .run-compare`).check();
  assert.equal(await page.locator('#runs-compare').isDisabled(), false);
  await page.click('#runs-compare');
  await page.locator('#compare-view').waitFor({ state: 'visible' });
  await waitFor('#compare-plot[data-series] = 2', async () => (await numAttr(page, '#compare-plot', 'data-series')) === 2);
  const tables = page.locator('#compare-view table.compare-table');
  assert.equal(await tables.count(), 2);
  const ids = await tables.evaluateAll((ts) => ts.map((t) => Number(t.dataset.runId)));
  assert.deepEqual(ids, [runA, runB].sort((x, y) => x - y));
  const summaryB = await api.get(`/api/v1/runs/${runB}/summary`);
  for (const [id, summary] of [[runA, summaryA], [runB, summaryB]]) {
    const rows = await page
      .locator(`#compare-view table.compare-table[data-run-id="${id}"] tbody tr`)
      .evaluateAll((trs) => trs.map((tr) => [...tr.querySelectorAll('td')].map((td) => td.textContent.trim())));
    BODIES.forEach((body, b) => {
      const want = PARTS.flatMap((part) => ['mean', 'max'].map((stat) => expectedCell(summary, body, part, stat)));
      assert.deepEqual(rows[b], want, `compare table of run ${id}, ${body}`);
    });
    const tractor = rows[0].map(cellNumber).filter(Number.isFinite);
    assert.ok(tractor.length > 0 && tractor.every((v) => v >= 0 && v < 5), `run ${id} tractor errors ${rows[0]}`);
  }
  s.note(
    `compare: A tractor ${JSON.stringify(summaryA.errors_m.tractor)} | B tractor ${JSON.stringify(summaryB.errors_m.tractor)}`,
  );
  await s.shot('history-compare');
});
