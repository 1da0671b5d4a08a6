// The live view: the page loads with no console error, the map and the three plots receive the
// live stream (values checked against the API's own stream and status), the status panel and
// Table I of the current run follow the API.

import assert from 'node:assert/strict';
import { assertContrast, attr, cellNumber, numAttr, scenario, sleep, waitFor, waitNumAttr } from './support.mjs';

/**
 * In the page, beside the dashboard: a raw WebSocket on the API's stream. For each of `count`
 * telemetry messages it records the estimate the API sends and, at that moment, the tractor
 * position the map shows. Returns [{index, x, y, shownX, shownY}].
 */
function sampleStreamAgainstMap(page, count) {
  return page.evaluate(
    (n) =>
      new Promise((resolve, reject) => {
        const url = new URL('api/v1/stream', document.baseURI);
        url.protocol = 'ws:';
        const ws = new WebSocket(url);
        const out = [];
        const timer = setTimeout(() => {
          ws.close();
          reject(new Error(`only ${out.length} telemetry messages in 10 s`));
        }, 10000);
        ws.onmessage = (event) => {
          const msg = JSON.parse(event.data);
          if (msg.type !== 'telemetry') return;
          // Let the dashboard's own socket deliver the same sample first (same event loop).
          setTimeout(() => {
            const map = document.getElementById('map');
            out.push({
              index: msg.index,
              x: msg.estimate.tractor.x_m,
              y: msg.estimate.tractor.y_m,
              shownX: Number(map.dataset.tractorX),
              shownY: Number(map.dataset.tractorY),
            });
            if (out.length >= n) {
              clearTimeout(timer);
              ws.close();
              resolve(out);
            }
          }, 20);
        };
        ws.onerror = () => reject(new Error('the test stream socket failed'));
      }),
    count,
  );
}

scenario('live view: map, plots, status and Table I follow the live stream', async (s) => {
  const { page, api } = s;

  // The live view is the default one; the other views are hidden.
  assert.equal(await page.locator('#view-live').isVisible(), true);
  assert.equal(await page.locator('#view-trajectories').isVisible(), false);
  assert.equal(await page.locator('#view-history').isVisible(), false);
  assert.equal(await page.locator('#disconnected-banner').isVisible(), false, 'disconnected banner while connected');

  // The map counts messages: it grows by about 10 per second.
  const m0 = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= 1, '#map[data-messages] >= 1');
  const m1 = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= m0 + 20, '#map[data-messages] to grow by 20', {
    timeoutMs: 10000,
  });
  s.note(`#map data-messages ${m0} -> ${m1}`);

  // The tractor shown is the estimate the API streams (same sample or the next: 1 m/s, 10 Hz).
  const samples = await sampleStreamAgainstMap(page, 10);
  for (const p of samples) {
    assert.ok(Number.isFinite(p.shownX) && Number.isFinite(p.shownY), `map tractor not finite: ${JSON.stringify(p)}`);
    const d = Math.hypot(p.shownX - p.x, p.shownY - p.y);
    assert.ok(d < 2.0, `map tractor (${p.shownX}, ${p.shownY}) is ${d.toFixed(2)} m from the streamed estimate (${p.x}, ${p.y})`);
  }
  const dMax = Math.max(...samples.map((p) => Math.hypot(p.shownX - p.x, p.shownY - p.y)));
  s.note(`map tractor vs streamed estimate: max distance ${dMax.toFixed(3)} m over ${samples.length} samples`);

  // The path is the active trajectory's preview, the horizon the controller's prediction.
  const active = await api.get('/api/v1/trajectories/active');
  const pathPoints = await numAttr(page, '#map', 'data-path-points');
  // The built-in figure-8's preview is 97 points (its arcs sampled every 5 deg): exactly the API's.
  assert.equal(pathPoints, active.preview_m.length, '#map[data-path-points] vs GET /trajectories/active preview_m');
  assert.ok(pathPoints > 50, `#map[data-path-points] = ${pathPoints}, expected the whole figure-8 (> 50)`);
  const horizon = await numAttr(page, '#map', 'data-horizon-points');
  assert.ok(horizon > 1, `#map[data-horizon-points] = ${horizon}, expected > 1`);

  // Follow (centred on the tractor, zoomable) / whole field (every point of the path in view).
  const mapView = async () => ({
    cx: await numAttr(page, '#map', 'data-view-center-x'),
    cy: await numAttr(page, '#map', 'data-view-center-y'),
    widthM: await numAttr(page, '#map', 'data-view-width-m'),
    x: await numAttr(page, '#map', 'data-tractor-x'),
    y: await numAttr(page, '#map', 'data-tractor-y'),
  });
  assert.equal(await attr(page, '#map-follow', 'aria-pressed'), 'true');
  const followed = await mapView();
  // The view is drawn at the next animation frame after a message: within a sample's travel.
  assert.ok(Math.hypot(followed.cx - followed.x, followed.cy - followed.y) < 0.5, `follow: ${JSON.stringify(followed)}`);
  await page.click('#map-zoom-out');
  const zoomedOut = await waitFor('a wider view after zoom out', async () => {
    const v = await mapView();
    return v.widthM > followed.widthM * 1.2 ? v : false;
  });
  await page.click('#map-zoom-in');
  await waitFor('the view back after zoom in', async () => Math.abs((await mapView()).widthM - followed.widthM) < 0.01 * followed.widthM);
  await page.click('#map-follow');
  assert.equal(await attr(page, '#map-follow', 'aria-pressed'), 'false');
  const field = await waitFor('the whole field in view', async () => {
    const v = await mapView();
    return v.widthM > zoomedOut.widthM ? v : false;
  });
  const xs = active.preview_m.map((p) => p[0]);
  const ys = active.preview_m.map((p) => p[1]);
  const [minX, maxX, minY, maxY] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  assert.ok(field.widthM >= maxX - minX, `whole field ${field.widthM} m wide < the path's ${maxX - minX} m`);
  assert.ok(Math.abs(field.cx - (minX + maxX) / 2) < 0.3 * (maxX - minX), `whole field centre ${field.cx} vs the path's`);
  assert.ok(Math.abs(field.cy - (minY + maxY) / 2) < 0.3 * (maxY - minY), `whole field centre ${field.cy} vs the path's`);
  s.note(`map: following ${followed.widthM} m wide, zoomed out ${zoomedOut.widthM} m, whole field ${field.widthM} m`);
  await page.click('#map-follow');
  assert.equal(await attr(page, '#map-follow', 'aria-pressed'), 'true');

  // The plots: growing, with plausible last values.
  const plots = {
    '#plot-errors': { lo: 0, hi: 5, what: 'tractor error, m' },
    '#plot-timing': { lo: 1e-7, hi: 1, what: 'first agent preparation time, s' },
    '#plot-slip': { lo: 0.5, hi: 1.5, what: 'mu' },
  };
  const before = {};
  for (const sel of Object.keys(plots)) before[sel] = await numAttr(page, sel, 'data-points');
  await sleep(2500);
  for (const [sel, { lo, hi, what }] of Object.entries(plots)) {
    const n = await waitNumAttr(page, sel, 'data-points', (v) => v > before[sel] + 5, `${sel}[data-points] to grow`, {
      timeoutMs: 8000,
    });
    const last = await numAttr(page, sel, 'data-last');
    assert.ok(Number.isFinite(last), `${sel}[data-last] = ${await attr(page, sel, 'data-last')}: not a number`);
    assert.ok(last >= lo && last <= hi, `${sel}[data-last] = ${last} (${what}) not in [${lo}, ${hi}]`);
    s.note(`${sel}: data-points ${before[sel]} -> ${n}, data-last ${last} (${what})`);
  }

  // Status: what the API says.
  const status = await api.status();
  assert.equal(status.mode, 'centralized');
  assert.equal(status.supervisor.state, 'engaged');
  await waitFor('#status-mode = centralized', async () => (await page.locator('#status-mode').textContent()).trim() === 'centralized');
  await waitFor('#status-state = engaged', async () => (await page.locator('#status-state').textContent()).trim() === 'engaged');
  assert.equal(await page.locator('#status-trajectory').textContent(), status.trajectory.name);
  const link = await page.locator('#status-link').textContent();
  assert.ok(link.startsWith(`${status.link.transport} `), `#status-link "${link}" does not name ${status.link.transport}`);
  assert.deepEqual(status.faults, []);
  assert.equal(await page.locator('#fault-banner').getAttribute('hidden'), '', '#fault-banner must be hidden without faults');

  // Table I of the current run: the run the API reports, with a plausible straight mean.
  assert.ok(status.run && Number.isInteger(status.run.id), `status.run = ${JSON.stringify(status.run)}`);
  const shownRun = await waitFor(
    '#live-table-i[data-run-id] to be set',
    async () => (await attr(page, '#live-table-i', 'data-run-id')) || false,
    { timeoutMs: 10000 },
  );
  assert.equal(Number(shownRun), status.run.id, '#live-table-i[data-run-id] vs GET /status run.id');
  assert.equal(await attr(page, '#live-table-ii', 'data-run-id'), shownRun);
  const summary = await api.get(`/api/v1/runs/${status.run.id}/summary`);
  const straight = summary.errors_m.tractor.straight;
  if (straight.samples > 0) {
    const cell = await waitFor('#live-tractor-straight-mean to show a number', async () => {
      const v = cellNumber(await page.locator('#live-tractor-straight-mean').textContent());
      return Number.isFinite(v) ? { v } : false;
    });
    assert.ok(cell.v >= 0 && cell.v <= 5, `#live-tractor-straight-mean = ${cell.v}`);
    s.note(`#live-tractor-straight-mean ${cell.v.toFixed(3)} (the API, a moment later: ${straight.mean.toFixed(3)})`);
  }

  await s.shot('live');

  // Touch targets (a tablet, gloves): every visible control at least 44 CSS px tall and wide
  // (WCAG 2.5.5); the theme aims at 48.
  const small = await page.evaluate(() =>
    [...document.querySelectorAll('button, select, input, a.button, [role="tab"]')]
      .filter((e) => e.offsetParent !== null)
      .map((e) => ({ id: e.id || e.textContent.trim().slice(0, 20), ...e.getBoundingClientRect().toJSON() }))
      .filter((r) => r.height < 44 || r.width < 44),
  );
  assert.deepEqual(small, [], 'controls smaller than 44 x 44 px');

  // Sunlight: every visible text at 7:1 or more against its background (WCAG AAA).
  await assertContrast(s, page, 'live view');

  // A portrait tablet (768 x 1024): one column, nothing wider than the screen.
  await page.setViewportSize({ width: 768, height: 1024 });
  await sleep(500);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 0, `the page is ${overflow} px wider than a portrait tablet`);
  await s.shot('live-portrait');
  await page.setViewportSize({ width: 1280, height: 800 });

  // What the live view costs the browser's main thread (reported, not asserted: a benchmark on
  // a shared machine), as is and with the CPU throttled 4x, a stand-in for a modest tablet.
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  const busy = async (seconds) => {
    const metric = async () => (await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value;
    const t0 = await metric();
    await sleep(seconds * 1000);
    return (await metric()) - t0;
  };
  const plain = await busy(5);
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 4 });
  const throttled = await busy(5);
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 1 });
  s.note(
    `main thread busy ${((plain / 5) * 100).toFixed(1)} % of the time with the live view; ` +
      `${((throttled / 5) * 100).toFixed(1)} % with the CPU throttled 4x`,
  );
});
