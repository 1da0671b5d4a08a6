// Faults: the vehicle runs in its own process (`hitch vehicle` over cannelloni UDP), so that it
// can be disturbed from outside while the page is open, and the page's banners must say so within
// a few seconds and clear when the cause goes. Every step is checked against GET /api/v1/status.
//  1. The operator's mechanical lockout (SIGUSR1 to the vehicle toggles it): the fault banner
//     names operator_lockout, the safe-state banner says what tripped it. Released: the fault
//     banner goes, the safe state stays (latched until acknowledged); disengage and engage again:
//     the safe-state banner goes and the page shows "engaged".
//  2. A dead link (SIGKILL to the vehicle): the sensor-age faults appear on the banner.

import assert from 'node:assert/strict';
import { assertContrast, attr, scenario, waitFor } from './support.mjs';

const text = async (page, selector) => (await page.locator(selector).textContent()).trim();

scenario(
  'faults: the fault and safe-state banners follow an operator lockout and a dead vehicle link',
  async (s) => {
    const { page, api, vehicle } = s;
    await waitFor('#status-state = engaged', async () => (await text(page, '#status-state')) === 'engaged');
    assert.equal(await page.locator('#fault-banner').isVisible(), false, 'no fault banner while engaged');
    assert.equal(await page.locator('#state-banner').isVisible(), false, 'no safe-state banner while engaged');

    // ---- 1. The lockout.
    const locked = Date.now();
    vehicle.signal('SIGUSR1');
    await page.locator('#fault-banner').waitFor({ state: 'visible', timeout: 5000 });
    s.note(`fault banner shown ${((Date.now() - locked) / 1000).toFixed(1)} s after the lockout`);
    assert.equal(await attr(page, '#fault-banner', 'data-severity'), 'fault');
    assert.equal(await text(page, '#fault-label'), 'FAULT');
    assert.match(await text(page, '#fault-names'), /\boperator_lockout\b/);
    await page.locator('#state-banner').waitFor({ state: 'visible', timeout: 5000 });
    assert.match(await text(page, '#state-trip'), /^tripped by .*\boperator_lockout\b/);
    await waitFor('#status-state = safe_state', async () => (await text(page, '#status-state')) === 'safe_state');
    const tripped = await api.status();
    assert.equal(tripped.supervisor.state, 'safe_state');
    assert.ok(tripped.faults.includes('operator_lockout'), `status faults: ${JSON.stringify(tripped.faults)}`);
    assert.ok(tripped.supervisor.trip_faults.includes('operator_lockout'));
    await assertContrast(s, page, 'fault and safe-state banners');
    await s.shot('fault-banner');

    vehicle.signal('SIGUSR1'); // released
    await page.locator('#fault-banner').waitFor({ state: 'hidden', timeout: 5000 });
    assert.equal(await page.locator('#state-banner').isVisible(), true, 'the safe state stays latched');
    assert.equal((await api.status()).supervisor.state, 'safe_state');

    assert.equal((await api.post('/api/v1/disengage', {})).status, 200);
    const engage = await api.post('/api/v1/engage', {});
    assert.equal(engage.status, 200, `engage after the lockout: ${engage.text}`);
    await page.locator('#state-banner').waitFor({ state: 'hidden', timeout: 5000 });
    await waitFor('#status-state = engaged again', async () => (await text(page, '#status-state')) === 'engaged');
    assert.equal(await page.locator('#fault-banner').isVisible(), false);

    // ---- 2. The link dies.
    await vehicle.kill();
    await page.locator('#fault-banner').waitFor({ state: 'visible', timeout: 5000 });
    const names = await waitFor('the sensor-age faults on the banner', async () => {
      const t = await text(page, '#fault-names');
      return /\btractor_gnss_stale\b/.test(t) && /\btrailer_gnss_stale\b/.test(t) ? t : false;
    });
    s.note(`dead link: FAULT ${names}`);
    await page.locator('#state-banner').waitFor({ state: 'visible', timeout: 5000 });
    const dead = await api.status();
    assert.equal(dead.supervisor.state, 'safe_state');
    assert.ok(dead.faults.includes('tractor_gnss_stale'), `status faults: ${JSON.stringify(dead.faults)}`);
    await s.shot('fault-dead-link');
  },
  { vehicle: 'udp' },
);
