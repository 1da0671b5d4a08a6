// Reconnection: with the page open the server stops (SIGTERM): the page says it is disconnected
// within ~5 s and keeps the last values; the server comes back on the same port with the same
// data folder: the banner goes and live data flows again within ~15 s, by itself.

import assert from 'node:assert/strict';
import { assertContrast, attr, numAttr, scenario, sleep, waitFor, waitNumAttr } from './support.mjs';

scenario('reconnect: disconnected banner while the server is down, live again when it returns', async (s) => {
  const { page, api, server, browser } = s;

  // While the server is down the page keeps trying: Chromium logs each refused WebSocket
  // handshake ("WebSocket connection to 'ws://...' failed: ... net::ERR_CONNECTION_REFUSED")
  // and each refused fetch ("Failed to load resource: net::ERR_CONNECTION_REFUSED"). Those, and
  // only those, are tolerated, and only in this test: they are the outage itself, not a fault of
  // the page.
  browser.tolerate('net::ERR_CONNECTION_REFUSED while the server is down', (e) => {
    if (e.kind !== 'console.error' || !/net::ERR_CONNECTION_REFUSED/.test(e.text)) return false;
    // A WebSocket's message names its ws:// URL in the text (its location is the page's).
    const url = (/^WebSocket connection to '(ws:\/\/[^']+)'/.exec(e.text) || [])[1] || e.url || '';
    return url.startsWith(`http://127.0.0.1:${server.port}/api/`) || url.startsWith(`ws://127.0.0.1:${server.port}/api/v1/stream`);
  });

  const m0 = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= 10, '#map[data-messages] >= 10');
  const mLive = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= m0 + 10, '#map[data-messages] to grow before the stop');
  assert.equal(await attr(page, '#connection', 'data-state'), 'connected');
  assert.equal(await page.locator('#disconnected-banner').isVisible(), false);
  const runBefore = (await api.status()).run.id;

  // ---- Stop the server.
  const port = server.port;
  const stopped = Date.now();
  await server.stop();
  await page.locator('#connection[data-state="disconnected"]').waitFor({ state: 'attached', timeout: 5000 });
  await page.locator('#disconnected-banner').waitFor({ state: 'visible', timeout: 5000 });
  const noticed = (Date.now() - stopped) / 1000;
  s.note(`disconnected shown ${noticed.toFixed(1)} s after SIGTERM was sent`);
  assert.match(await page.locator('#disconnected-banner').innerText(), /DISCONNECTED/);
  assert.equal((await page.locator('#connection').innerText()).trim(), 'Disconnected');
  const mDown = await numAttr(page, '#map', 'data-messages');
  assert.ok(mDown >= mLive, `data-messages ${mLive} -> ${mDown} at the stop`);
  // The last values stay on screen, and nothing arrives while the server is down.
  const lastX = await numAttr(page, '#map', 'data-tractor-x');
  assert.ok(Number.isFinite(lastX), 'the last tractor position stays on the map');
  // The supervisor state is shown as the last one known, not as a current green "engaged".
  assert.equal(await attr(page, '#status-state', 'data-stale'), 'true');
  assert.equal((await page.locator('#status-state').textContent()).trim(), 'engaged (last known)');
  const staleColor = await page.locator('#status-state').evaluate((e) => getComputedStyle(e).color);
  assert.notEqual(staleColor, 'rgb(7, 86, 27)', 'the last known state is not shown in the engaged green');
  await sleep(3000);
  assert.equal(await numAttr(page, '#map', 'data-messages'), mDown, 'no message while the server is down');
  assert.equal(await page.locator('#disconnected-banner').isVisible(), true);
  await assertContrast(s, page, 'disconnected');
  await s.shot('reconnect-disconnected');

  // ---- Restart it: same port, same data folder.
  await server.start();
  assert.equal(server.port, port);
  const restarted = Date.now();
  await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });
  await page.locator('#disconnected-banner').waitFor({ state: 'hidden', timeout: 15000 });
  const mUp = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= mDown + 10, '#map[data-messages] to grow again', {
    timeoutMs: 15000,
  });
  s.note(`live again ${((Date.now() - restarted) / 1000).toFixed(1)} s after the restart: data-messages ${mDown} -> ${mUp}`);
  assert.equal((await page.locator('#connection').innerText()).trim(), 'Connected');

  // The restarted service engages again by itself (a new run, the old one ended).
  const after = await api.waitEngaged();
  assert.ok(after.run && after.run.id > runBefore, `a new run after the restart: ${JSON.stringify(after.run)}`);
  await waitFor('#status-state = engaged', async () => (await page.locator('#status-state').textContent()).trim() === 'engaged');
  assert.equal(await attr(page, '#status-state', 'data-stale'), 'false');
  const liveColor = await page.locator('#status-state').evaluate((e) => getComputedStyle(e).color);
  assert.equal(liveColor, 'rgb(7, 86, 27)', 'engaged and connected: green again');
});
