// A tablet on the vehicle's Wi-Fi: the browser reaches the service at a non-loopback address of
// this machine (networkAddress()), where every read needs a token (docs/api.md, "Access"). The
// page itself loads (static files are open), says TOKEN NEEDED and shows no live data; with the
// operator token entered (kept in sessionStorage), the live data flows, and a run's CSV, which a
// plain link cannot fetch with a token, downloads with it. Then an observer's read-only token:
// the live data flows, and an engage from the page is refused (403) and changes nothing.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import { READ_TOKEN, TOKEN, attr, confirmVia, numAttr, scenario, sleep, waitFor, waitNumAttr } from './support.mjs';

scenario(
  'network client: reads need the token; with it, live data and the CSV download',
  async (s) => {
    const { page, api, server, browser } = s;
    // Before the token is entered the page's reads are answered 401, as they must be; Chromium
    // logs each one, and the refused stream handshake ("HTTP Authentication failed; no valid
    // credentials available": the 401 carries WWW-Authenticate: Bearer). Only those are tolerated.
    browser.tolerateHttpStatus(401, /^\/api\/v1\//, 'reads before the token is entered (401)');
    browser.tolerate('the stream handshake refused before the token (401)', (e) =>
      e.kind === 'console.error' && /^WebSocket connection to 'ws:\/\/[^']+\/api\/v1\/stream/.test(e.text) &&
        /\b401\b|HTTP Authentication failed/.test(e.text),
    );

    // This address is "the network" for the service: no read without a token.
    const anonymous = await api.request('/api/v1/status', { token: null });
    assert.equal(anonymous.status, 401, `GET /status from ${server.host} without a token: ${anonymous.text}`);

    await page.goto(`${server.base}/`, { waitUntil: 'load' });
    await page.locator('#auth-banner').waitFor({ state: 'visible', timeout: 10000 });
    await sleep(1500);
    assert.equal(await attr(page, '#connection', 'data-state'), 'disconnected');
    assert.match(await page.locator('#disconnected-detail').textContent(), /answers, but not to this device without a token/);
    assert.ok(!((await numAttr(page, '#map', 'data-messages')) > 0), 'no live data without the token');
    await s.shot('network-token-needed');

    await page.fill('#token-input', TOKEN);
    await page.click('#token-save');
    await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });
    await page.locator('#auth-banner').waitFor({ state: 'hidden', timeout: 10000 });
    const messages = await waitNumAttr(page, '#map', 'data-messages', (v) => v >= 10, '#map[data-messages] >= 10 with the token');
    const x = await numAttr(page, '#map', 'data-tractor-x');
    assert.ok(Number.isFinite(x), `#map[data-tractor-x] = ${x}`);
    s.note(`with the token: ${messages} live messages, tractor at x = ${x.toFixed(2)} m`);

    // ---- A finished run's CSV, downloaded with the token.
    const run = (await api.status()).run.id;
    await sleep(2000);
    assert.equal((await api.post('/api/v1/disengage', {})).status, 200);
    const ended = await waitFor(`run ${run} ended`, async () => {
      const r = await api.get(`/api/v1/runs/${run}`);
      return r.state === 'ended' ? r : false;
    });
    const plain = await api.request(`/api/v1/runs/${run}/samples?format=csv`, { token: null });
    assert.equal(plain.status, 401, 'the CSV link alone is refused here: the page must add the token');
    const samples = await api.get(`/api/v1/runs/${run}/samples`);

    await page.click('#tab-history');
    const row = page.locator(`#runs-table tr[data-run-id="${run}"]`);
    await row.waitFor({ state: 'visible', timeout: 15000 });
    await row.locator('.run-open').click();
    await page.locator(`#run-detail[data-run-id="${run}"]`).waitFor({ state: 'visible', timeout: 15000 });
    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click('a#run-csv')]);
    assert.equal(download.suggestedFilename(), `run-${run}.csv`);
    const csv = fs.readFileSync(await download.path(), 'utf8').trimEnd().split('\n');
    assert.deepEqual(csv[0].split(','), samples.columns, 'the CSV header is the samples columns');
    assert.equal(csv.length - 1, samples.rows.length, 'CSV rows vs samples');
    assert.equal(samples.rows.length, ended.sample_count);
    s.note(`CSV of run ${run} with the token: ${csv.length - 1} rows`);

    // ---- An observer's tablet with the read-only token: everything shows, nothing changes.
    browser.tolerateHttpStatus(403, /^\/api\/v1\/engage$/, 'the engage with the read-only token (403)');
    await page.click('#tab-live');
    await page.fill('#token-input', READ_TOKEN);
    await page.click('#token-save');
    await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });
    const seen = await numAttr(page, '#map', 'data-messages');
    await waitNumAttr(page, '#map', 'data-messages', (v) => v >= seen + 10, 'live data with the read-only token');
    const before = await api.status();
    assert.equal(before.supervisor.state, 'standby');
    const answered = (await page.locator('#control-message').textContent()).trim();
    await confirmVia(page, '#engage', true);
    const refusal = await waitFor('the answer to engage with the read-only token', async () => {
      const text = (await page.locator('#control-message').textContent()).trim();
      return text !== answered && (await attr(page, '#control-message', 'data-ok')) !== null ? text : false;
    });
    assert.equal(await attr(page, '#control-message', 'data-ok'), 'false');
    assert.match(refusal, /Forbidden/, `the refusal shown: ${refusal}`);
    const after = await api.status();
    assert.equal(after.supervisor.state, 'standby', 'the read-only token changed nothing');
    assert.equal(after.mode, before.mode);
    s.note(`read-only token: live data, and engage answered "${refusal}"`);
  },
  { network: true, open: false },
);
