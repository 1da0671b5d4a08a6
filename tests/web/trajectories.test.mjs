// Trajectories from the page: invalid uploads (picked, and dropped) show the API's problems and
// change nothing; a valid one is previewed (validated without storing), stored, listed, refused activation while
// engaged, and activated once disengaged (then followed: GET /status trajectory.source "store").

import assert from 'node:assert/strict';
import { TOKEN, attr, numAttr, scenario, waitFor } from './support.mjs';

// A hairpin: east along y = 0, then straight back along y = 1 (the vertex at x = 15 turns back
// by 169 deg: curvature_too_high whatever its Menger curvature, docs/trajectories.md).
const HAIRPIN_CSV = ['# a hairpin at x = 15', 'x_m,y_m', '0,0', '5,0', '10,0', '15,0', '10,1', '5,1', '0,1', ''].join('\n');

// The closed 40 m x 20 m loop of docs/trajectories.md: two 40 m lines and two 10 m-radius arcs.
const LOOP = {
  name: 'headland loop',
  closed: true,
  segments: [
    { type: 'line', start: [0, -10], end: [40, -10] },
    { type: 'arc', center: [40, 0], radius: 10, start_angle_deg: -90, sweep_deg: 180 },
    { type: 'line', start: [40, 10], end: [0, 10] },
    { type: 'arc', center: [0, 0], radius: 10, start_angle_deg: 90, sweep_deg: 180 },
  ],
};
const LOOP_LENGTH_M = 2 * 40 + 2 * Math.PI * 10; // 142.83 m

async function trajectoryState(api) {
  const [list, status, active] = await Promise.all([
    api.trajectories(),
    api.status(),
    api.get('/api/v1/trajectories/active'),
  ]);
  return { list, trajectory: status.trajectory, active: { id: active.id, version: active.version, source: active.source } };
}

async function resultOf(page) {
  await page.locator('#trajectory-result[data-valid]').waitFor({ state: 'attached', timeout: 15000 });
  return {
    valid: await attr(page, '#trajectory-result', 'data-valid'),
    text: (await page.locator('#trajectory-result').innerText()).trim(),
  };
}

/** Waits for a #trajectory-message other than `before`; returns {ok, text}. */
function messageAfter(page, before, what) {
  return waitFor(what, async () => {
    const ok = await attr(page, '#trajectory-message', 'data-ok');
    const text = (await page.locator('#trajectory-message').textContent()).trim();
    return ok !== null && text && text !== before ? { ok, text } : false;
  });
}

scenario('trajectories: invalid upload changes nothing; a valid one previews, stores and activates', async (s) => {
  const { page, api, browser } = s;
  // The API's documented answers to the deliberate mistakes below; Chromium logs each as
  // "Failed to load resource: ... status of 4xx". Only these are tolerated.
  browser.tolerateHttpStatus(422, /^\/api\/v1\/trajectories$/, 'the deliberate invalid upload (422 invalid_trajectory)');
  browser.tolerateHttpStatus(409, /^\/api\/v1\/trajectories\/[^/]+\/activate$/, 'the deliberate activation while engaged (409 engaged)');

  await page.fill('#token-input', TOKEN);
  await page.click('#token-save');
  await page.locator('#token-state[data-saved="true"]').waitFor({ state: 'attached' });

  await page.click('#tab-trajectories');
  await page.locator('#view-trajectories').waitFor({ state: 'visible' });
  assert.equal(await page.locator('#view-live').isVisible(), false);

  const initial = await trajectoryState(api);
  assert.equal(initial.trajectory.source, 'builtin');
  s.note(`before: ${initial.list.length} stored, following ${initial.trajectory.id} (${initial.trajectory.source})`);

  // ---- An invalid upload: the page shows every problem the API names.
  const expected = await api.post('/api/v1/trajectories?name=hairpin.csv&dry_run=true', HAIRPIN_CSV, { contentType: 'text/csv' });
  assert.equal(expected.status, 422, `the API rejects the hairpin: ${expected.text}`);
  const problems = expected.json.error.problems;
  assert.ok(problems.length >= 1 && problems.some((p) => p.code === 'curvature_too_high'), expected.text);

  await page.setInputFiles('#trajectory-file', { name: 'hairpin.csv', mimeType: 'text/csv', buffer: Buffer.from(HAIRPIN_CSV) });
  const bad = await resultOf(page);
  assert.equal(bad.valid, 'false', `#trajectory-result: ${bad.text}`);
  for (const p of problems) assert.ok(bad.text.includes(p.message), `#trajectory-result lacks the problem "${p.message}":\n${bad.text}`);
  s.note(`invalid upload shown: ${bad.text.replace(/\s+/g, ' ')}`);
  // The count in words: "1 problem", "2 problems".
  const count = problems.length + (expected.json.error.omitted_problems || 0);
  assert.ok(bad.text.includes(`rejected (${count} ${count === 1 ? 'problem' : 'problems'})`), bad.text);
  // A CSV carries no name: the field is editable, filled with the file name.
  assert.equal(await page.inputValue('#trajectory-name'), 'hairpin.csv');
  assert.equal(await page.locator('#trajectory-name').evaluate((e) => e.readOnly), false);
  assert.equal(await page.locator('#trajectory-store').isDisabled(), true, 'an invalid upload cannot be stored');
  assert.equal(await numAttr(page, '#trajectory-preview', 'data-points'), 0, 'nothing previewed for an invalid upload');
  assert.deepEqual(await trajectoryState(api), initial, 'an invalid upload changed something');

  // ---- Another invalid one, dropped on the drop zone: points 1 mm apart (too_close).
  const close = { name: 'too close', points: [[0, 0], [0.001, 0], [10, 0], [20, 0]] };
  const closeText = JSON.stringify(close);
  const closeExpected = await api.post('/api/v1/trajectories?dry_run=true', closeText);
  assert.equal(closeExpected.status, 422, closeExpected.text);
  const closeProblems = closeExpected.json.error.problems;
  assert.ok(closeProblems.some((p) => p.code === 'too_close'), closeExpected.text);
  const dataTransfer = await page.evaluateHandle((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'too-close.json', { type: 'application/json' }));
    return dt;
  }, closeText);
  await page.dispatchEvent('#trajectory-drop', 'dragenter', { dataTransfer });
  await page.dispatchEvent('#trajectory-drop', 'drop', { dataTransfer });
  await waitFor('#trajectory-result for the dropped file', async () =>
    (await page.locator('#trajectory-result').innerText()).includes('too-close.json: rejected'),
  );
  const dropped = await resultOf(page);
  assert.equal(dropped.valid, 'false', `#trajectory-result: ${dropped.text}`);
  for (const p of closeProblems) assert.ok(dropped.text.includes(p.message), `#trajectory-result lacks "${p.message}":\n${dropped.text}`);
  s.note(`dropped invalid file shown: ${dropped.text.replace(/\s+/g, ' ')}`);
  assert.equal(await page.locator('#trajectory-store').isDisabled(), true);
  assert.deepEqual(await trajectoryState(api), initial, 'an invalid drop changed something');

  // ---- A valid upload: previewed (dry run: nothing stored yet).
  await page.setInputFiles('#trajectory-file', {
    name: 'headland-loop.json',
    mimeType: 'application/json',
    buffer: Buffer.from(JSON.stringify(LOOP, null, 2)),
  });
  await page.locator('#trajectory-result[data-valid="true"]').waitFor({ state: 'attached', timeout: 15000 });
  const good = await resultOf(page);
  assert.match(good.text, new RegExp(`${LOOP_LENGTH_M.toFixed(1)} m long`), `the preview states the length: ${good.text}`);
  assert.match(good.text, /closed/);
  const previewPoints = await numAttr(page, '#trajectory-preview', 'data-points');
  const dry = await api.post('/api/v1/trajectories?dry_run=true', LOOP);
  assert.equal(dry.status, 200, dry.text);
  assert.ok(previewPoints > 10, `#trajectory-preview[data-points] = ${previewPoints}`);
  assert.equal(previewPoints, dry.json.preview_m.length, '#trajectory-preview[data-points] vs the API preview');
  s.note(`valid upload previewed: ${previewPoints} points; ${good.text.replace(/\s+/g, ' ')}`);
  // The file names itself ("name": "headland loop"), and that name is the one stored: the field
  // shows it, read-only, and says why (the API keeps a file's own name over the name parameter).
  assert.equal(await page.inputValue('#trajectory-name'), LOOP.name);
  assert.equal(await page.locator('#trajectory-name').evaluate((e) => e.readOnly), true);
  assert.equal((await page.locator('#trajectory-name-note').textContent()).trim(), 'named in the file');
  assert.equal((await api.trajectories()).length, initial.list.length, 'the preview must not store');

  // ---- Store it.
  assert.equal(await page.locator('#trajectory-store').isDisabled(), false);
  await page.click('#trajectory-store');
  const stored = await messageAfter(page, '', 'the answer to Store');
  assert.equal(stored.ok, 'true', `#trajectory-message: ${stored.text}`);
  const list = await waitFor('the new trajectory in GET /trajectories', async () => {
    const l = await api.trajectories();
    return l.length === initial.list.length + 1 ? l : false;
  });
  const known = new Set(initial.list.map((t) => `${t.id}/${t.version}`));
  const added = list.find((t) => !known.has(`${t.id}/${t.version}`));
  assert.equal(added.name, 'headland loop');
  assert.equal(added.active, false);
  assert.ok(stored.text.includes(added.id), `the message names the id ${added.id}: ${stored.text}`);
  const row = page.locator(`#trajectory-list tr[data-id="${added.id}"][data-version="${added.version}"]`);
  await row.waitFor({ state: 'visible', timeout: 15000 });
  assert.match(await row.innerText(), /headland loop/);
  s.note(`stored as ${added.id} v${added.version}`);

  // ---- Activation while engaged: refused, with the reason; nothing changes.
  assert.equal((await api.status()).supervisor.state, 'engaged');
  await row.locator('.trajectory-activate').click();
  const refused = await messageAfter(page, stored.text, 'the answer to Activate while engaged');
  assert.equal(refused.ok, 'false', `#trajectory-message: ${refused.text}`);
  assert.match(refused.text, /engaged/, `the refusal's reason: ${refused.text}`);
  s.note(`activation while engaged: ${refused.text}`);
  const afterRefusal = await api.status();
  assert.equal(afterRefusal.trajectory.source, 'builtin');
  assert.equal(afterRefusal.trajectory.id, initial.trajectory.id);

  // ---- Disengage (through the API), then activate from the page.
  const off = await api.post('/api/v1/disengage', {});
  assert.equal(off.status, 200, off.text);
  await api.waitStatus('GET /status standby', (st) => st.supervisor.state === 'standby', { timeoutMs: 5000 });
  await row.locator('.trajectory-activate').click();
  const activated = await messageAfter(page, refused.text, 'the answer to Activate');
  assert.equal(activated.ok, 'true', `#trajectory-message: ${activated.text}`);
  const following = await api.waitStatus('GET /status trajectory.source store', (st) => st.trajectory.source === 'store', {
    timeoutMs: 5000,
  });
  assert.equal(following.trajectory.id, added.id);
  assert.equal(following.trajectory.version, added.version);
  assert.ok(Math.abs(following.trajectory.length_m - LOOP_LENGTH_M) < 0.01, `length_m ${following.trajectory.length_m}`);
  await waitFor('the row marked active', async () => (await row.getAttribute('class') || '').split(/\s+/).includes('active'));
  s.note(`activated: following ${following.trajectory.id} v${following.trajectory.version} (${following.trajectory.source})`);

  await s.shot('trajectories');

  // The live map now draws the new path.
  const active = await api.get('/api/v1/trajectories/active');
  await page.click('#tab-live');
  await waitFor('#map[data-path-points] = the new path', async () => (await numAttr(page, '#map', 'data-path-points')) === active.preview_m.length);
  await waitFor('#status-trajectory = headland loop', async () => (await page.locator('#status-trajectory').textContent()) === 'headland loop');
});
