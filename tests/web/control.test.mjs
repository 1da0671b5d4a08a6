// Control from the page: the token, a structure switch (with its confirmation: "Cancel" changes
// nothing), disengage / engage, a refusal with its reason, and a wrong token's 401. Each step is
// checked in GET /api/v1/status, not only on the page.

import assert from 'node:assert/strict';
import { TOKEN, WRONG_TOKEN, attr, confirmVia, scenario, sleep, waitFor } from './support.mjs';

async function saveToken(page, token) {
  await page.fill('#token-input', token);
  await page.click('#token-save');
  await page.locator('#token-state[data-saved="true"]').waitFor({ state: 'attached', timeout: 5000 });
  assert.equal(await page.evaluate(() => sessionStorage.getItem('hitch.token')), token, 'token kept in sessionStorage');
  assert.equal(await page.inputValue('#token-input'), '', 'the token field is cleared after saving');
  // Saving reopens the stream (with the token as access_token).
  await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });
}

/**
 * Clicks `selector`, confirms, and waits for the answer in #control-message: data-ok set and a
 * text other than the one before the click. Returns {ok, text}.
 */
async function act(page, selector) {
  const before = (await page.locator('#control-message').textContent()).trim();
  await confirmVia(page, selector, true);
  return waitFor(`the answer to ${selector} in #control-message`, async () => {
    const ok = await attr(page, '#control-message', 'data-ok');
    const text = (await page.locator('#control-message').textContent()).trim();
    return ok !== null && text !== before ? { ok, text } : false;
  });
}

scenario('control: token, structure switch, disengage/engage, refusals shown with their reason', async (s) => {
  const { page, api, browser } = s;
  // The refusals provoked below are answered 409 / 401, as docs/api.md says; Chromium logs each
  // such fetch as "Failed to load resource: ... status of 409". Only these are tolerated.
  browser.tolerateHttpStatus(409, /^\/api\/v1\/disengage$/, 'the deliberate second disengage (409 not_engaged)');
  browser.tolerateHttpStatus(401, /^\/api\/v1\/disengage$/, 'the deliberate disengage with a wrong token (401)');

  await saveToken(page, TOKEN);

  // Switch to distributed, but cancel the confirmation: nothing is sent.
  await page.selectOption('#mode-select', 'distributed');
  const question = await confirmVia(page, '#mode-apply', false);
  assert.match(question, /distributed/, `the confirmation names the structure: "${question}"`);
  await sleep(1500);
  assert.equal((await api.status()).mode, 'centralized', 'a cancelled switch must not change the mode');

  // Now confirm it.
  await page.selectOption('#mode-select', 'distributed');
  const switched = await act(page, '#mode-apply');
  assert.equal(switched.ok, 'true', `#control-message after the switch: ${switched.text}`);
  assert.match(switched.text, /distributed/);
  const distributed = await api.waitStatus('GET /status mode distributed', (st) => st.mode === 'distributed', { timeoutMs: 5000 });
  assert.equal(distributed.supervisor.state, 'engaged', 'a structure switch while engaged stays engaged');
  await waitFor('#status-mode = distributed', async () => (await page.locator('#status-mode').textContent()).trim() === 'distributed');
  s.note(`switched to distributed: run ${distributed.run && distributed.run.id}`);

  // Disengage.
  const disengaged = await act(page, '#disengage');
  assert.equal(disengaged.ok, 'true', `#control-message after disengage: ${disengaged.text}`);
  const standby = await api.waitStatus('GET /status state standby', (st) => st.supervisor.state === 'standby', { timeoutMs: 5000 });
  assert.equal(standby.engaged, false);
  assert.equal(standby.mode, 'distributed');
  await waitFor('#status-state = standby', async () => (await page.locator('#status-state').textContent()).trim() === 'standby');

  // Disengage again: refused, with its reason, and nothing changes.
  const refused = await act(page, '#disengage');
  assert.equal(refused.ok, 'false', `#control-message after a second disengage: ${refused.text}`);
  assert.match(refused.text, /not_engaged/, `the refusal's reason is shown: "${refused.text}"`);
  s.note(`refusal shown: ${refused.text}`);
  assert.equal((await api.status()).supervisor.state, 'standby');

  // Engage again.
  const engaged = await act(page, '#engage');
  assert.equal(engaged.ok, 'true', `#control-message after engage: ${engaged.text}`);
  const back = await api.waitStatus('GET /status engaged again', (st) => st.engaged && st.supervisor.state === 'engaged', { timeoutMs: 5000 });
  assert.equal(back.mode, 'distributed');

  // A wrong token: 401, its message shown, and the vehicle stays engaged.
  await saveToken(page, WRONG_TOKEN);
  const unauthorized = await act(page, '#disengage');
  assert.equal(unauthorized.ok, 'false', `#control-message with a wrong token: ${unauthorized.text}`);
  assert.match(unauthorized.text, /Unauthorized/, `the 401 is named: "${unauthorized.text}"`);
  assert.match(unauthorized.text, /wrong token/, `the API's message is shown: "${unauthorized.text}"`);
  s.note(`401 shown: ${unauthorized.text}`);
  await sleep(1000);
  const still = await api.status();
  assert.equal(still.supervisor.state, 'engaged', 'a request with a wrong token must change nothing');
  assert.equal(still.mode, 'distributed');

  await s.shot('control');
});
