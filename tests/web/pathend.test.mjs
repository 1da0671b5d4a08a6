// The end of an open path and the off-path fault, as the page shows them:
//  1. A 20 m straight is uploaded and activated, and the service restarted: the embedded virtual
//     vehicle then starts on it (5 m in) and guidance engages by itself. The status panel shows
//     the progress (done, to go, time to go); at the end guidance hands the steering back: the
//     green PATH COMPLETE banner (with the path's name and length), standby, no fault banner,
//     the run's outcome "completed"; engaging again from the page is refused with the reason.
//  2. With the off-path heading limit set below what wet-grass tracking reaches on the
//     figure-8's first curve (3 deg, confirmation 0 s), the off_path fault trips: the safe-state
//     banner names it with its figures (which body, how far, how long), as GET /status does, and
//     the run ends in safe_state with the figures in its reason.

import assert from 'node:assert/strict';
import { TOKEN, attr, confirmVia, openDashboard, scenario, waitFor } from './support.mjs';

const text = async (page, selector) => (await page.locator(selector).textContent()).trim();

const STRAIGHT = {
  name: 'end test straight',
  closed: false,
  segments: [{ type: 'line', start: [0, 0], end: [20, 0] }],
};

scenario('path end: progress, the PATH COMPLETE banner, a completed run and a refused engage', async (s) => {
  const { page, api, server, browser } = s;
  browser.tolerateHttpStatus(409, /^\/api\/v1\/engage$/, 'the deliberate engage on the completed path (409 path_complete)');

  // ---- Store and activate the straight (in standby), then restart on it.
  const up = await api.post('/api/v1/trajectories', STRAIGHT);
  assert.equal(up.status, 201, up.text);
  const id = up.json.trajectory.id;
  assert.equal((await api.post('/api/v1/disengage', {})).status, 200);
  await api.waitStatus('GET /status standby', (st) => st.supervisor.state === 'standby', { timeoutMs: 5000 });
  const activated = await api.post(`/api/v1/trajectories/${id}/activate`, {});
  assert.equal(activated.status, 200, activated.text);
  await page.goto('about:blank');
  await server.stop();
  await server.start();
  const engaged = await api.waitEngaged();
  assert.equal(engaged.trajectory.id, id);
  assert.equal(engaged.trajectory.closed, false);
  await openDashboard(page, server);
  await page.fill('#token-input', TOKEN);
  await page.click('#token-save');
  await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });

  // ---- On the way: the progress in the status panel agrees with GET /status.
  const during = await waitFor('#status-progress with metres to go', async () => {
    const t = await text(page, '#status-progress');
    return /^\d+\.\d m done · \d+\.\d m to go · \d+ s at this speed$/.test(t) ? t : false;
  });
  s.note(`progress: ${during}`);
  const st = await api.status();
  assert.ok(st.progress.done_m > 4 && st.progress.done_m < 20, JSON.stringify(st.progress));
  assert.ok(Math.abs(st.progress.done_m + st.progress.remaining_m - 20) < 1e-6, JSON.stringify(st.progress));
  assert.ok(st.progress.time_to_go_s > 0, JSON.stringify(st.progress));
  assert.equal(await page.locator('#complete-banner').isVisible(), false, 'no completion banner on the way');

  // ---- The end: PATH COMPLETE, standby, not a fault.
  await page.locator('#complete-banner').waitFor({ state: 'visible', timeout: 40000 });
  const banner = await text(page, '#complete-banner');
  s.note(`banner: ${banner}`);
  assert.match(banner, /^PATH COMPLETE — guidance handed the steering back at the end of\s+"end test straight"\s*\((19\.9|20\.0) m\)\./);
  assert.match(banner, /Activate a path, or drive back onto this one, to engage again\./);
  const done = await api.waitStatus('GET /status standby, path complete', (x) => x.supervisor.path_complete === true);
  assert.equal(done.supervisor.state, 'standby');
  assert.deepEqual(done.supervisor.trip_faults, []);
  assert.equal(done.progress.remaining_m <= 0.1, true, JSON.stringify(done.progress));
  assert.equal(await page.locator('#fault-banner').isVisible(), false, 'no fault banner');
  assert.equal(await page.locator('#state-banner').isVisible(), false, 'no safe-state banner');
  assert.equal(await text(page, '#status-state'), 'standby');
  assert.equal(await attr(page, '#status-progress', 'data-remaining-m'), done.progress.remaining_m.toFixed(2));
  const runs = (await api.get('/api/v1/runs?limit=1')).runs;
  assert.equal(runs[0].outcome, 'completed', JSON.stringify(runs[0]));
  assert.match(runs[0].reason, /^path complete: the tractor reached the end of the path at (19\.9|20\.0) m/);
  s.note(`run ${runs[0].id}: ${runs[0].outcome} (${runs[0].reason})`);
  await s.shot('path-complete');

  // ---- Engaging again from the page: refused, and the reason says why and what to do.
  const before = await text(page, '#control-message');
  await confirmVia(page, '#engage', true);
  const answer = await waitFor('the answer to Engage', async () => {
    const t = await text(page, '#control-message');
    return (await attr(page, '#control-message', 'data-ok')) === 'false' && t !== before ? t : false;
  });
  s.note(`engage on the completed path: ${answer}`);
  assert.match(answer, /path_complete/);
  assert.match(answer, /reached the end of the path at (19\.9|20\.0) m .*activate a path, or drive back onto this one/);
  assert.equal((await api.status()).supervisor.state, 'standby');
  assert.equal(await page.locator('#complete-banner').isVisible(), true);
});

scenario(
  'off path: the safe-state banner names off_path with the figures',
  async (s) => {
    const { page, api } = s;
    await page.locator('#state-banner').waitFor({ state: 'visible', timeout: 60000 });
    const tripped = await api.waitStatus('GET /status safe state with off-path figures', (x) => x.supervisor.off_path !== null);
    assert.equal(tripped.supervisor.state, 'safe_state');
    assert.deepEqual(tripped.supervisor.trip_faults, ['off_path']);
    const f = tripped.supervisor.off_path;
    assert.ok(['tractor', 'trailer'].includes(f.body), JSON.stringify(f));
    assert.equal(f.max_heading_deg, 3);
    assert.ok(Math.abs(f.heading_error_deg) > 3 || f.cross_track_m > f.max_cross_track_m, JSON.stringify(f));
    assert.match(await text(page, '#state-trip'), /^tripped by off_path$/);
    const figures = await text(page, '#state-figures');
    s.note(`banner: ${figures}`);
    assert.match(
      figures,
      /^Off the path: (tractor|trailer) \d+\.\d\d m from the path \(limit 1\.00 m\), heading error -?\d+\.\d deg \(limit 3 deg\), for 0\.00 s\.$/,
    );
    assert.ok(figures.startsWith(`Off the path: ${f.body} ${f.cross_track_m.toFixed(2)} m`), `${figures} vs ${JSON.stringify(f)}`);
    const runs = (await api.get('/api/v1/runs?limit=1')).runs;
    assert.equal(runs[0].outcome, 'safe_state');
    assert.match(runs[0].reason, /^safe state: off_path \((tractor|trailer) \d+\.\d\d m from the path/);
    s.note(`run ${runs[0].id}: ${runs[0].reason}`);
    await s.shot('off-path');
  },
  {
    config: {
      supervisor: ['max_heading_error_deg = 3.0', 'off_path_confirm_s = 0.0'],
      guidance: ['acquisition_max_heading_deg = 2.5'],
    },
  },
);
