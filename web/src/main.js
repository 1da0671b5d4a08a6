// Entry point of the field dashboard: the tabs (live, trajectories, history; the hash keeps the
// choice across reloads), the live stream feeding the map, the plots and the status, the 2 s
// status poll (skipped while disconnected: polls fail quietly), and the wiring between views.

import './style.css';
import { api } from './api.js';
import { Control, initToken } from './control.js';
import { History } from './history.js';
import { LiveSummary } from './live-summary.js';
import { LiveMap } from './map.js';
import { LivePlots } from './plots.js';
import { StatusView } from './status.js';
import { Stream } from './stream.js';
import { Trajectories } from './trajectories.js';

const $ = (id) => document.getElementById(id);
const VIEWS = ['live', 'trajectories', 'history'];
const STATUS_POLL_MS = 2000;

const status = new StatusView();
const map = new LiveMap($('map'), $('map-follow'), $('map-zoom-in'), $('map-zoom-out'), $('map-caption'));
const plots = new LivePlots($('plot-errors'), $('plot-timing'), $('plot-slip'));
const control = new Control();
let periodS = null;
let trajectoryKey = null;
let activePath = [];

const online = () => stream.connected;

const liveSummary = new LiveSummary($('live-table-i'), $('live-table-ii'), $('live-summary-caption'), online);
const trajectories = new Trajectories({
  onActivated: () => loadActivePath(),
  activePath: () => activePath,
  isOnline: online,
});
const history = new History({ isOnline: online, periodS: () => periodS });

async function loadActivePath() {
  const answer = await api.activeTrajectory();
  if (!answer.ok || !answer.data) return;
  activePath = Array.isArray(answer.data.preview_m) ? answer.data.preview_m : [];
  map.setPath(activePath);
  map.clearTrails();
  trajectories.drawPreview();
}

function onStatus(s) {
  if (!s) return;
  status.onStatus(s);
  if (s.loop && Number.isFinite(s.loop.period_s)) {
    periodS = s.loop.period_s;
    plots.setPeriod(periodS);
  }
  control.syncMode(s.mode);
  // The stream's run_id is fresher; the poll decides only without live telemetry.
  if (!status.telemetryFresh()) liveSummary.setRun(s.run ? s.run.id : null);
  const t = s.trajectory || {};
  const key = `${t.id}/${t.version}`;
  if (key !== trajectoryKey) {
    trajectoryKey = key;
    loadActivePath();
  }
}

const stream = new Stream({
  onState: (info) => {
    status.setConnection(info);
    if (info.state === 'connected') greeted = true;
    else if (!greeted && info.reason !== 'connecting') probeAuth();
  },
  onMessage: (msg) => {
    switch (msg.type) {
      case 'hello':
        status.setAuthNeeded(false);
        onStatus(msg.status);
        refreshCurrentView();
        break;
      case 'telemetry':
        map.onTelemetry(msg);
        plots.onTelemetry(msg);
        status.onTelemetry(msg);
        control.syncMode(msg.mode);
        liveSummary.setRun(msg.run_id);
        break;
      case 'event':
        if (msg.kind === 'path_changed') loadActivePath();
        break;
      case 'dropped':
        status.onDropped(Number(msg.count) || 0);
        break;
      default:
        break;
    }
  },
});

/** While the stream has never connected (since the load or a new token): is it because this
 *  address needs a token to read? (A WebSocket refusal does not tell its status.) At most one
 *  probe every 5 s; none after a drop of a stream that worked (the Wi-Fi, not the token). */
let greeted = false;
let probing = false;
let lastProbeMs = 0;
async function probeAuth() {
  if (probing || Date.now() - lastProbeMs < 5000) return;
  probing = true;
  lastProbeMs = Date.now();
  const answer = await api.status();
  probing = false;
  if (answer.status === 401 || answer.status === 403) status.setAuthNeeded(true);
  else if (answer.ok) status.setAuthNeeded(false);
}

async function pollStatus() {
  if (!online()) return;
  const answer = await api.status();
  if (answer.ok) onStatus(answer.data);
}

// Tabs.
let current = 'live';
function show(view) {
  if (!VIEWS.includes(view)) view = 'live';
  current = view;
  for (const v of VIEWS) {
    const tab = $(`tab-${v}`);
    const section = $(`view-${v}`);
    const active = v === view;
    tab.setAttribute('aria-selected', String(active));
    tab.classList.toggle('active', active);
    section.hidden = !active;
  }
  if (location.hash !== `#${view}`) history_replace(`#${view}`);
  requestAnimationFrame(() => {
    if (view === 'live') {
      plots.resize();
      map.requestDraw();
    }
    if (view === 'trajectories') trajectories.drawPreview();
  });
  refreshCurrentView();
}

function history_replace(hash) {
  try {
    window.history.replaceState(null, '', hash);
  } catch {
    /* file:// or sandboxed */
  }
}

function refreshCurrentView() {
  if (!online()) return;
  if (current === 'trajectories') trajectories.refresh();
  if (current === 'history') {
    history.loadTrajectoryChoices();
    history.refresh();
  }
}

for (const v of VIEWS) $(`tab-${v}`).addEventListener('click', () => show(v));
window.addEventListener('hashchange', () => show(location.hash.slice(1)));

initToken(() => {
  greeted = false;
  lastProbeMs = 0;
  stream.reconnect();
});
show(location.hash.slice(1) || 'live');
stream.start();
setInterval(pollStatus, STATUS_POLL_MS);
setInterval(() => {
  if (current === 'history') history.refresh();
  if (current === 'trajectories') trajectories.refresh();
}, 10000);
