// Shared support of the dashboard's end-to-end tests: a real `hitch serve` with its embedded
// virtual vehicle, Debian's Chromium driven by playwright-core, the API with the token, the
// browser's console/page errors (any one fails the test) and the screenshots.
//
// Environment (set by tests/web/CMakeLists.txt, or by hand):
//   HITCH_EXE             the hitch executable (required)
//   HITCH_WEB_DIST        the built dashboard, <build>/web/dist (required). The configuration
//                         leaves http.static_dir at its default, "auto", and start() checks
//                         that the service found exactly this folder.
//   HITCH_SCREENSHOT_DIR  where the screenshots go (default: <tmp>/hitch-web-screenshots; never
//                         inside the source tree)
//   HITCH_CHROMIUM        the browser (default /usr/bin/chromium, Debian's package: playwright-core
//                         downloads no browser of its own)
//   HITCH_WEB_KEEP        "1": keep the temporary folders (data dir, server log) for a look
//
// One scenario per test file: scenario(name, async (s) => {...}) starts the server, waits until
// the virtual vehicle is engaged, opens the dashboard in a fresh browser profile, runs the body,
// then checks that the browser reported no error and cleans everything up (on failure it saves a
// screenshot and prints the server's log tail and the browser's messages).

import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import dgram from 'node:dgram';
import { once } from 'node:events';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const SOURCE_ROOT = path.resolve(HERE, '..', '..');

/** The operator token of the test configuration (http.token: 16..256 printable characters). */
export const TOKEN = 'hitch-web-test-token-0123456789a';
/** The read-only token of the test configuration (http.read_token): reads, never changes. */
export const READ_TOKEN = 'hitch-web-read-only-token-456789';
/** A token of the right shape that is not the operator's. */
export const WRONG_TOKEN = 'not-the-operator-token-987654321';

/**
 * The Chromium launch arguments that work in a container without a user namespace sandbox and
 * without a GPU or internet access: no sandbox, no GPU, and none of the first-run, update, sync and
 * background requests a fresh profile would otherwise make. The profile folder is not among them:
 * Playwright rejects --user-data-dir here and takes it as launchPersistentContext's first argument.
 */
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

function requiredEnv(name, what) {
  const value = process.env[name];
  if (!value) throw new Error(`${name} is not set: it must name ${what} (tests/web/CMakeLists.txt sets it)`);
  return value;
}

function hitchExe() {
  const exe = requiredEnv('HITCH_EXE', 'the hitch executable');
  if (!fs.existsSync(exe)) throw new Error(`HITCH_EXE=${exe} does not exist: build the hitch target first`);
  return path.resolve(exe);
}

function webDist() {
  const dist = path.resolve(requiredEnv('HITCH_WEB_DIST', 'the built dashboard folder (web/dist)'));
  if (!fs.existsSync(path.join(dist, 'index.html'))) {
    throw new Error(
      `HITCH_WEB_DIST=${dist} holds no index.html: build the dashboard first ` +
        '(cmake --build <build> --target hitch_web)',
    );
  }
  return dist;
}

function chromiumExe() {
  const exe = process.env.HITCH_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(exe)) throw new Error(`${exe} does not exist: apt-get install -y chromium`);
  return exe;
}

/** The screenshot folder: from the build tree (CMake), never inside the source tree. */
export function screenshotDir() {
  const dir = path.resolve(process.env.HITCH_SCREENSHOT_DIR || path.join(os.tmpdir(), 'hitch-web-screenshots'));
  const rel = path.relative(SOURCE_ROOT, dir);
  const inside = rel === '' || (!rel.startsWith('..') && !path.isAbsolute(rel));
  // A build folder inside the checkout (/build*/ is ignored by git) is allowed; the sources are not.
  if (inside && !/^build[^/]*(\/|$)/.test(rel)) {
    throw new Error(`HITCH_SCREENSHOT_DIR=${dir} is inside the source tree: use the build folder`);
  }
  fs.mkdirSync(dir, { recursive: true });
  return dir;
}

function tmpDir(prefix) {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

/** Polls fn() until it returns a truthy value (returned); throws with `what` and the last value. */
export async function waitFor(what, fn, { timeoutMs = 10000, intervalMs = 200 } = {}) {
  const deadline = Date.now() + timeoutMs;
  let last;
  let lastError;
  for (;;) {
    try {
      last = await fn();
      lastError = undefined;
      if (last) return last;
    } catch (e) {
      lastError = e;
    }
    if (Date.now() >= deadline) {
      const detail = lastError ? `last error: ${lastError.message}` : `last value: ${JSON.stringify(last)}`;
      throw new Error(`timed out after ${timeoutMs} ms waiting for ${what} (${detail})`);
    }
    await sleep(intervalMs);
  }
}

// ------------------------------------------------------------------------------------------
// hitch serve

/**
 * One `hitch serve` process. start() resolves once it logged its HTTP port; stop() sends SIGTERM
 * and waits for a clean exit (status 0). The same object can be started again: same data folder,
 * same configuration, and (after the first start) the same port.
 */
export class HitchServer {
  /** transport: null for the embedded virtual vehicle, or a udp:// URI to a VehicleProcess
   *  (then guidance.engage_at_start is set: with a real bus it defaults to false). */
  /** host: the address to listen on (127.0.0.1, or a non-loopback one: a client "from the
   *  network", for whom reads need the token). */
  /** config: more TOML lines per section, e.g. {supervisor: ['off_path_confirm_s = 0']}. */
  constructor({ workDir, transport = null, host = '127.0.0.1', config = {} }) {
    this.exe = hitchExe();
    this.transport = transport;
    this.host = host;
    this.dist = webDist();
    this.dataDir = path.join(workDir, 'data');
    this.configPath = path.join(workDir, 'hitch.toml');
    this.logPath = path.join(workDir, 'hitch-serve.log');
    this.port = 0;
    this.proc = null;
    this.lines = [];
    this.starts = 0;
    fs.mkdirSync(this.dataDir, { recursive: true });
    // TOML basic strings take JSON's escapes for these (paths and a printable token).
    fs.writeFileSync(
      this.configPath,
      [
        '# Written by tests/web/support.mjs.',
        '[supervisor]',
        '# Chromium shares 2 noisy cores with the 10 Hz loop here: a loop starved for 0.2 s (the',
        '# default) would trip the watchdog into the safe state, which is not what these tests are',
        '# about (the runtime tests cover the watchdog). 1 s keeps a real stall detectable.',
        'watchdog_timeout_s = 1.0',
        ...(config.supervisor || []),
        '',
        ...(transport || config.guidance
          ? ['[guidance]', ...(transport ? ['engage_at_start = true'] : []), ...(config.guidance || []), '']
          : []),
        '[http]',
        `token = ${JSON.stringify(TOKEN)}`,
        `read_token = ${JSON.stringify(READ_TOKEN)}`,
        '',
      ].join('\n'),
    );
  }

  get base() {
    return `http://${this.host}:${this.port}`;
  }

  log(line) {
    this.lines.push(line);
    fs.appendFileSync(this.logPath, `${line}\n`);
  }

  tail(n = 40) {
    return this.lines.slice(-n).join('\n');
  }

  async start({ timeoutMs = 30000 } = {}) {
    if (this.proc) throw new Error('hitch serve is already running');
    this.starts += 1;
    const args = ['serve', '--http', `${this.host}:${this.port}`, '--data', this.dataDir, '--config', this.configPath];
    if (this.transport) args.push('--transport', this.transport);
    this.log(`--- start ${this.starts}: ${this.exe} ${args.join(' ')}`);
    const proc = spawn(this.exe, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    this.proc = proc;
    this.exited = once(proc, 'exit').then(([code, signal]) => {
      this.log(`--- exited: code ${code} signal ${signal}`);
      if (this.proc === proc) this.proc = null;
      return { code, signal };
    });
    const wanted = this.port;
    const listening = new Promise((resolve, reject) => {
      let buffered = '';
      const onData = (chunk) => {
        buffered += chunk.toString('utf8');
        let nl;
        while ((nl = buffered.indexOf('\n')) >= 0) {
          const line = buffered.slice(0, nl);
          buffered = buffered.slice(nl + 1);
          this.log(line);
          // http.static_dir = "auto" must have found the bundle under test, and nothing else.
          const m = /dashboard at http:\/\/([^/]+):(\d+)\/ from (.+?) \(/.exec(line);
          if (m && m[1] === this.host && path.resolve(m[3]) === this.dist) resolve(Number(m[2]));
          else if (m || /no dashboard/.test(line)) {
            reject(new Error(`hitch serve did not find the dashboard in ${this.dist}: ${line}`));
          }
        }
      };
      proc.stderr.on('data', onData);
      proc.stdout.on('data', (chunk) => this.log(`[stdout] ${chunk.toString('utf8').trimEnd()}`));
      proc.on('error', reject);
      this.exited.then(({ code, signal }) =>
        reject(new Error(`hitch serve exited (code ${code}, signal ${signal}) before listening:\n${this.tail()}`)),
      );
    });
    let timer;
    const timeout = new Promise((_, reject) => {
      timer = setTimeout(
        () => reject(new Error(`hitch serve did not log its HTTP port within ${timeoutMs} ms:\n${this.tail()}`)),
        timeoutMs,
      );
    });
    try {
      const port = await Promise.race([listening, timeout]);
      if (wanted !== 0 && port !== wanted) throw new Error(`hitch serve listens on ${port}, not on ${wanted}`);
      this.port = port;
    } catch (e) {
      await this.kill();
      throw e;
    } finally {
      clearTimeout(timer);
    }
    return this;
  }

  /** SIGTERM, then a clean exit within timeoutMs (else SIGKILL and an error). */
  async stop({ timeoutMs = 20000 } = {}) {
    const proc = this.proc;
    if (!proc) return;
    proc.kill('SIGTERM');
    let timer;
    const result = await Promise.race([
      this.exited,
      new Promise((resolve) => {
        timer = setTimeout(() => resolve(null), timeoutMs);
      }),
    ]);
    clearTimeout(timer);
    if (!result) {
      await this.kill();
      throw new Error(`hitch serve did not stop within ${timeoutMs} ms of SIGTERM:\n${this.tail()}`);
    }
    if (result.code !== 0) throw new Error(`hitch serve stopped with code ${result.code} signal ${result.signal}`);
  }

  async kill() {
    const proc = this.proc;
    if (!proc) return;
    proc.kill('SIGKILL');
    await this.exited;
  }
}

/** This machine's first non-loopback IPv4 address: a browser that connects to it is a client
 *  from the network for the service (not loopback), as a tablet on the vehicle's Wi-Fi is. */
export function networkAddress() {
  for (const addresses of Object.values(os.networkInterfaces())) {
    for (const a of addresses || []) if (a.family === 'IPv4' && !a.internal) return a.address;
  }
  throw new Error('this machine has no non-loopback IPv4 address: the network scenario needs one (os.networkInterfaces())');
}

/** A UDP port that was free a moment ago (bound to 0, then released). */
async function freeUdpPort() {
  const socket = dgram.createSocket('udp4');
  await new Promise((resolve, reject) => {
    socket.once('error', reject);
    socket.bind(0, '127.0.0.1', resolve);
  });
  const { port } = socket.address();
  await new Promise((resolve) => socket.close(resolve));
  return port;
}

/**
 * `hitch vehicle`: the virtual vehicle as a CAN node in its own process, over cannelloni UDP to
 * `hitch serve --transport udp://...` (as on the bench). Unlike the embedded one it can be
 * disturbed from outside: SIGUSR1 toggles the operator lockout, SIGKILL is a dead link.
 */
export class VehicleProcess {
  static async pair(workDir) {
    const vehiclePort = await freeUdpPort();
    let servePort = await freeUdpPort();
    while (servePort === vehiclePort) servePort = await freeUdpPort();
    const v = new VehicleProcess(workDir, `udp://127.0.0.1:${servePort}?local=127.0.0.1:${vehiclePort}`);
    v.serveTransport = `udp://127.0.0.1:${vehiclePort}?local=127.0.0.1:${servePort}`;
    return v;
  }

  constructor(workDir, transport) {
    this.exe = hitchExe();
    this.args = ['vehicle', '--transport', transport, '--scenario', 'wet-grass', '--seed', '1'];
    this.logPath = path.join(workDir, 'hitch-vehicle.log');
    this.proc = null;
  }

  start() {
    if (this.proc) throw new Error('hitch vehicle is already running');
    fs.appendFileSync(this.logPath, `--- ${this.exe} ${this.args.join(' ')}\n`);
    const out = fs.openSync(this.logPath, 'a');
    const proc = spawn(this.exe, this.args, { stdio: ['ignore', out, out] });
    fs.closeSync(out);
    this.proc = proc;
    this.exited = once(proc, 'exit').then(([code, signal]) => {
      if (this.proc === proc) this.proc = null;
      return { code, signal };
    });
    return this;
  }

  signal(name) {
    if (!this.proc) throw new Error(`hitch vehicle is not running (${name})`);
    this.proc.kill(name);
  }

  async kill() {
    if (!this.proc) return;
    this.proc.kill('SIGKILL');
    await this.exited;
  }

  tail(n = 20) {
    return fs.readFileSync(this.logPath, 'utf8').split('\n').slice(-n).join('\n');
  }
}

// ------------------------------------------------------------------------------------------
// The API, from Node (undici's fetch: no Origin header, Host HOST:PORT)

export class Api {
  constructor(server) {
    this.server = server;
  }

  /** {status, ok, headers, text, json} of one request; never throws on an HTTP error status. */
  async request(route, { method = 'GET', body, contentType, token = TOKEN, accept } = {}) {
    const headers = {};
    if (token) headers.Authorization = `Bearer ${token}`;
    if (accept) headers.Accept = accept;
    let payload = body;
    if (body !== undefined && typeof body !== 'string' && !(body instanceof Uint8Array)) {
      payload = JSON.stringify(body);
      headers['Content-Type'] = 'application/json';
    } else if (body !== undefined) {
      headers['Content-Type'] = contentType || 'application/json';
    }
    const url = route.startsWith('http') ? route : `${this.server.base}${route}`;
    const response = await fetch(url, { method, headers, body: payload });
    const text = await response.text();
    let json = null;
    if ((response.headers.get('content-type') || '').includes('json') && text) json = JSON.parse(text);
    return { status: response.status, ok: response.ok, headers: response.headers, text, json };
  }

  /** GET returning the JSON body; throws unless 2xx. */
  async get(route) {
    const r = await this.request(route);
    if (!r.ok) throw new Error(`GET ${route}: ${r.status} ${r.text}`);
    return r.json;
  }

  /** POST returning the whole answer (the caller asserts on the status). */
  post(route, body, options = {}) {
    return this.request(route, { method: 'POST', body, ...options });
  }

  status() {
    return this.get('/api/v1/status');
  }

  async waitStatus(what, predicate, options) {
    return waitFor(
      what,
      async () => {
        const s = await this.status();
        return predicate(s) ? s : false;
      },
      options,
    );
  }

  /** Engaged, with its run open (the virtual vehicle engages by itself ~1.2 s after start). */
  waitEngaged(options = { timeoutMs: 30000 }) {
    return this.waitStatus(
      'GET /api/v1/status engaged with a run',
      (s) => s.engaged === true && s.supervisor.state === 'engaged' && s.run !== null,
      options,
    );
  }

  async trajectories() {
    return (await this.get('/api/v1/trajectories')).trajectories;
  }
}

// ------------------------------------------------------------------------------------------
// The browser

/**
 * Chromium with a fresh profile; every console error and page error is recorded. Errors that a
 * test provokes on purpose are tolerated only through tolerate(): the browser itself logs
 * "Failed to load resource: the server responded with a status of 409 (Conflict)" for every
 * fetch that gets an error status, which is the API's documented answer to a refused request.
 */
export class Browser {
  static async launch() {
    const b = new Browser();
    b.profileDir = tmpDir('hitch-web-profile-');
    b.context = await chromium.launchPersistentContext(b.profileDir, {
      executablePath: chromiumExe(),
      headless: true,
      args: CHROMIUM_ARGS,
      viewport: { width: 1280, height: 800 }, // a landscape tablet
    });
    b.page = b.context.pages()[0] || (await b.context.newPage());
    b.page.setDefaultTimeout(15000);
    b.watch(b.page);
    return b;
  }

  constructor() {
    this.errors = []; // {kind, text, url}
    this.messages = []; // every console message, for the failure report
    this.tolerated = []; // [{label, match(error) -> bool, hits}]
    this.requests = []; // every URL the page asked for
  }

  watch(page) {
    page.on('console', (msg) => {
      const loc = msg.location() || {};
      const entry = { kind: `console.${msg.type()}`, text: msg.text(), url: loc.url || '' };
      this.messages.push(entry);
      if (msg.type() === 'error') this.errors.push(entry);
    });
    page.on('pageerror', (err) => {
      const entry = { kind: 'pageerror', text: `${err.name}: ${err.message}\n${err.stack || ''}`, url: '' };
      this.messages.push(entry);
      this.errors.push(entry);
    });
    page.on('crash', () => this.errors.push({ kind: 'crash', text: 'the page crashed', url: '' }));
    // Every request the page makes (documents, assets, fetches, the WebSocket), to check that
    // nothing leaves the vehicle: the dashboard must work with no internet (no CDN, no fonts).
    page.on('request', (request) => this.requests.push(request.url()));
    page.on('websocket', (ws) => this.requests.push(ws.url()));
  }

  /** The requests that went anywhere but `base` (http://host:port) or stayed in the page. */
  foreignRequests(base) {
    const origin = new URL(base);
    return this.requests.filter((u) => {
      const url = new URL(u);
      if (['data:', 'blob:', 'about:'].includes(url.protocol)) return false;
      return url.host !== origin.host || !['http:', 'ws:'].includes(url.protocol);
    });
  }

  /** Tolerates the browser's errors for which match(error) is true, from now on. */
  tolerate(label, match) {
    const rule = { label, match, hits: 0 };
    this.tolerated.push(rule);
    return rule;
  }

  /**
   * Tolerates the browser's own log line for an HTTP error status that the test provokes on
   * purpose: `status` on a URL whose path matches `route` (a RegExp).
   */
  tolerateHttpStatus(status, route, label = `HTTP ${status} on ${route}`) {
    const text = new RegExp(`^Failed to load resource: the server responded with a status of ${status}\\b`);
    return this.tolerate(label, (e) => e.kind === 'console.error' && text.test(e.text) && route.test(new URL(e.url || 'x:/').pathname));
  }

  /** The errors no tolerate() rule covers. */
  unexpectedErrors() {
    return this.errors.filter((e) => {
      const rule = this.tolerated.find((r) => r.match(e));
      if (rule) rule.hits += 1;
      return !rule;
    });
  }

  async close() {
    try {
      await this.context.close();
    } finally {
      if (process.env.HITCH_WEB_KEEP !== '1') fs.rmSync(this.profileDir, { recursive: true, force: true });
    }
  }
}

/** Saves a full-page screenshot as <dir>/<name>.png and returns its path. */
export async function screenshot(page, name, options = {}) {
  const file = path.join(screenshotDir(), `${name}.png`);
  // From the top, once any smooth scrolling has settled: a full-page capture of a scrolled page
  // draws the sticky header where the viewport was, over the content.
  await waitFor(
    'the page to rest at the top',
    () =>
      page.evaluate(async () => {
        window.scrollTo({ top: 0, left: 0, behavior: 'instant' });
        await new Promise((resolve) => setTimeout(resolve, 150));
        return window.scrollY === 0;
      }),
    { timeoutMs: 5000, intervalMs: 50 },
  );
  await page.screenshot({ path: file, fullPage: true, ...options });
  return file;
}

/**
 * Sunlight: the text contrast against its background (WCAG 2: relative luminance of sRGB,
 * (L1 + 0.05) / (L2 + 0.05)) of every visible element with text of its own must be at least
 * 7:1 (AAA). The plots' canvas text is drawn in the theme's ink (theme.js), not in the DOM.
 */
export async function assertContrast(s, page, where) {
  const contrast = await page.evaluate(() => {
    const rgba = (c) => (c.match(/[\d.]+/g) || []).map(Number);
    const lum = ([r, g, b]) => {
      const f = (v) => {
        const x = v / 255;
        return x <= 0.03928 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4;
      };
      return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
    };
    const background = (e) => {
      for (let n = e; n; n = n.parentElement) {
        const c = rgba(getComputedStyle(n).backgroundColor);
        if (c.length >= 3 && (c.length === 3 || c[3] > 0.5)) return c;
      }
      return [255, 255, 255];
    };
    let worst = { ratio: Infinity };
    for (const e of document.querySelectorAll('body *')) {
      if (e.offsetParent === null || getComputedStyle(e).visibility === 'hidden') continue;
      const own = [...e.childNodes].some((n) => n.nodeType === Node.TEXT_NODE && n.textContent.trim());
      if (!own) continue;
      const fg = lum(rgba(getComputedStyle(e).color));
      const bg = lum(background(e));
      const ratio = (Math.max(fg, bg) + 0.05) / (Math.min(fg, bg) + 0.05);
      if (ratio < worst.ratio) worst = { ratio, id: e.id || e.className || e.tagName, text: e.textContent.trim().slice(0, 40) };
    }
    return worst;
  });
  s.note(`${where}: lowest text contrast ${contrast.ratio.toFixed(1)}:1 (${contrast.id}: "${contrast.text}")`);
  assert.ok(contrast.ratio >= 7, `${where}: text contrast below 7:1 (WCAG AAA): ${JSON.stringify(contrast)}`);
}

// DOM helpers (the page's contract is ids and data-* attributes).

export const attr = (page, selector, name) => page.locator(selector).getAttribute(name);

export async function numAttr(page, selector, name) {
  const v = await attr(page, selector, name);
  return v === null || v === '' ? NaN : Number(v);
}

/** Waits until the attribute of `selector`, as a number, satisfies predicate; returns it. */
export function waitNumAttr(page, selector, name, predicate, what, options) {
  return waitFor(
    what || `${selector}[${name}] to satisfy ${predicate}`,
    async () => {
      const v = await numAttr(page, selector, name);
      return predicate(v) ? { value: v } : false;
    },
    options,
  ).then((r) => r.value);
}

/** Clicks `selector`, waits for the confirmation dialog and answers it (yes: #confirm-yes). */
export async function confirmVia(page, selector, yes = true) {
  await page.click(selector);
  await page.locator('dialog#confirm-dialog[open]').waitFor({ state: 'visible', timeout: 5000 });
  const text = await page.locator('#confirm-text').textContent();
  await page.click(yes ? '#confirm-yes' : '#confirm-no');
  await page.locator('dialog#confirm-dialog').waitFor({ state: 'hidden', timeout: 5000 });
  return text;
}

/** Opens the dashboard and waits until its live stream is connected. */
export async function openDashboard(page, server) {
  await page.goto(`${server.base}/`, { waitUntil: 'load' });
  await page.locator('#connection[data-state="connected"]').waitFor({ state: 'attached', timeout: 15000 });
}

// ------------------------------------------------------------------------------------------
// A scenario: one test, its own server, data folder and browser

/**
 * test(name) with a session {server, api, browser, page, workDir, shots, note()}:
 *   the server is started and engaged, the dashboard is open and connected (unless
 *   options.open === false), and at the end no unexpected browser error may have been reported.
 *   options.vehicle === 'udp': the vehicle is a VehicleProcess (session.vehicle) instead of
 *   the embedded one. options.network: the service listens on networkAddress(), and the
 *   browser reaches it there (then the page has no token yet: open it in the body).
 *   options.config: more lines of the service's TOML by section ({supervisor, guidance}).
 */
export function scenario(
  name,
  body,
  { timeoutMs = 240000, open = true, vehicle = 'embedded', network = false, config = {} } = {},
) {
  test(name, { timeout: timeoutMs }, async (t) => {
    const started = Date.now();
    hitchExe(); // the environment first: a missing variable is reported before anything starts
    webDist();
    chromiumExe();
    const workDir = tmpDir('hitch-web-');
    const s = { workDir, shots: [], notes: [] };
    const diag = (text) => {
      for (const line of String(text).split('\n')) t.diagnostic(line);
    };
    s.note = (line) => {
      s.notes.push(line);
      diag(line);
    };
    let failed = true;
    try {
      // The browser first: its start-up is the heaviest load these tests put next to the loop.
      s.browser = await Browser.launch();
      s.page = s.browser.page;
      if (vehicle === 'udp') s.vehicle = (await VehicleProcess.pair(workDir)).start();
      s.server = new HitchServer({
        workDir,
        transport: s.vehicle ? s.vehicle.serveTransport : null,
        host: network ? networkAddress() : '127.0.0.1',
        config,
      });
      await s.server.start();
      s.api = new Api(s.server);
      await s.api.waitEngaged();
      s.shot = async (shotName) => {
        const file = await screenshot(s.page, shotName);
        s.shots.push(file);
        s.note(`screenshot ${file}`);
        return file;
      };
      if (open) await openDashboard(s.page, s.server);
      await body(s, t);
      // Not a failure in itself (the body's asserts decide), but worth seeing in the output.
      const trouble = s.server.lines.filter((l) => /SAFE STATE|watchdog tripped| error /.test(l));
      for (const line of trouble) s.note(`hitch serve logged: ${line}`);
      const foreign = s.browser.foreignRequests(s.server.base);
      if (foreign.length) throw new Error(`the page asked beyond hitch (it must work offline):\n  ${foreign.join('\n  ')}`);
      s.note(`${s.browser.requests.length} requests, all to ${s.server.base}`);
      const unexpected = s.browser.unexpectedErrors();
      for (const rule of s.browser.tolerated) if (rule.hits) s.note(`tolerated ${rule.hits} x ${rule.label}`);
      if (unexpected.length) {
        throw new Error(
          `the browser reported ${unexpected.length} error(s):\n` +
            unexpected.map((e) => `  [${e.kind}] ${e.text}${e.url ? ` (${e.url})` : ''}`).join('\n'),
        );
      }
      failed = false;
    } finally {
      if (failed) {
        if (s.page) {
          try {
            s.note(`failure screenshot ${await screenshot(s.page, `${safeName(name)}-FAILED`)}`);
          } catch {
            /* the page may be gone */
          }
        }
        if (s.browser) {
          for (const m of s.browser.messages.slice(-30)) diag(`browser [${m.kind}] ${m.text} ${m.url}`);
        }
        if (s.server) diag(`hitch serve log (${s.server.logPath}):\n${s.server.tail(60)}`);
        if (s.vehicle) diag(`hitch vehicle log (${s.vehicle.logPath}):\n${s.vehicle.tail()}`);
      }
      if (s.browser) await s.browser.close().catch((e) => t.diagnostic(`closing the browser: ${e.message}`));
      if (s.server) {
        try {
          await s.server.stop();
        } catch (e) {
          t.diagnostic(`stopping hitch serve: ${e.message}`);
          if (!failed) throw e; // a service that does not stop cleanly is a failure too
        }
      }
      if (s.vehicle) await s.vehicle.kill();
      if (!failed && process.env.HITCH_WEB_KEEP !== '1') fs.rmSync(workDir, { recursive: true, force: true });
      else t.diagnostic(`kept ${workDir}`);
      t.diagnostic(`scenario took ${((Date.now() - started) / 1000).toFixed(1)} s`);
    }
  });
}

function safeName(name) {
  return name.replace(/[^a-z0-9]+/gi, '-').replace(/^-|-$/g, '').toLowerCase();
}

/** A number from a table cell's text ("0.123"); NaN for "–" or anything else. */
export function cellNumber(text) {
  const t = (text || '').trim();
  return /^-?\d+(\.\d+)?$/.test(t) ? Number(t) : NaN;
}
