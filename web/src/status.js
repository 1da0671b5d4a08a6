// Status and banners: the connection indicator (#connection) and the disconnected banner with
// its retry countdown, the fault banner (#fault-banner: red for supervisor faults, amber when
// the only fault is storage_degraded), the safe-state banner (with the figures of an off-path
// trip), the path-complete banner (green: guidance handed back at the end of the path), the
// token-needed banner, and the status panel (mode, supervisor state, progress along the path,
// link, trajectory, run, estimator, loop, storage). Fed by the stream's hello/telemetry and by
// GET /api/v1/status polls.

const $ = (id) => document.getElementById(id);

function text(id, value) {
  const e = $(id);
  if (e && e.textContent !== value) e.textContent = value;
}

const age = (v) => (Number.isFinite(v) ? (v < 1 ? `${Math.round(v * 1000)} ms` : `${v.toFixed(1)} s`) : '–');
const metres = (v) => `${v.toFixed(1)} m`;

/** "1 min 56 s", "42 s", "1 h 02 min". */
export function duration(s) {
  if (!Number.isFinite(s) || s < 0) return '–';
  const total = Math.round(s);
  if (total >= 3600) return `${Math.floor(total / 3600)} h ${String(Math.floor((total % 3600) / 60)).padStart(2, '0')} min`;
  if (total >= 60) return `${Math.floor(total / 60)} min ${total % 60} s`;
  return `${total} s`;
}

/** The progress line: done, to go and time to go on an open path; the lap position on a closed one. */
export function progressText(p) {
  if (!p || !Number.isFinite(p.done_m)) return '–';
  if (!Number.isFinite(p.remaining_m)) return `${metres(p.done_m)} into the lap (closed path: no end)`;
  if (p.remaining_m < 0.05) return `${metres(p.done_m)} done · at the end of the path`;
  return `${metres(p.done_m)} done · ${metres(p.remaining_m)} to go · ${duration(p.time_to_go_s)} at this speed`;
}

/** "trailer 1.23 m from the path (limit 1.00 m), heading error 4.1 deg (limit 45 deg), for 0.50 s". */
export function offPathText(f) {
  if (!f || !f.body) return '';
  const n = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '?');
  return `${f.body} ${n(f.cross_track_m, 2)} m from the path (limit ${n(f.max_cross_track_m, 2)} m), heading error ${n(
    f.heading_error_deg,
    1,
  )} deg (limit ${n(f.max_heading_deg, 0)} deg), for ${n(f.duration_s, 2)} s`;
}

export class StatusView {
  constructor() {
    this.connection = $('connection');
    this.disconnected = $('disconnected-banner');
    this.faultBanner = $('fault-banner');
    this.stateBanner = $('state-banner');
    this.completeBanner = $('complete-banner');
    this.authBanner = $('auth-banner');
    this.conn = { state: 'disconnected', reason: 'connecting', retryAt: 0, attempt: 0 };
    this.telemetryFaults = null;
    this.telemetryAtMs = 0;
    this.statusFaults = [];
    this.tripFaults = [];
    this.offPath = null;
    this.pathComplete = false;
    this.pathName = '';
    this.progress = null;
    this.state = '';
    this.stale = true;
    this.authNeeded = false;
    this.dropped = 0;
    setInterval(() => this.renderConnection(), 250);
    this.renderConnection();
  }

  setConnection(info) {
    this.conn = info;
    this.renderConnection();
  }

  renderConnection() {
    const { state, reason, retryAt, attempt } = this.conn;
    const connected = state === 'connected';
    if (this.connection.dataset.state !== state) this.connection.dataset.state = state;
    text('connection-text', connected ? 'Connected' : 'Disconnected');
    this.setStale(!connected);
    if (connected) {
      if (!this.disconnected.hidden) this.disconnected.hidden = true;
      return;
    }
    if (this.disconnected.hidden) this.disconnected.hidden = false;
    const wait = Math.max(0, (retryAt - Date.now()) / 1000);
    let detail;
    // A 401 means the vehicle is reachable: say that, not "cannot reach" (the token banner says what to do).
    if (this.authNeeded) detail = 'the vehicle answers, but not to this device without a token';
    else if (reason === 'connecting') detail = 'connecting to the vehicle…';
    else if (wait > 0.05) detail = `${reason}; retrying in ${wait.toFixed(1)} s (attempt ${attempt + 1})`;
    else detail = `${reason}; retrying now…`;
    text('disconnected-detail', detail);
  }

  /** 401 on a read: this address needs a token to read. */
  setAuthNeeded(needed) {
    this.authNeeded = needed;
    if (this.authBanner.hidden === !needed) return;
    this.authBanner.hidden = !needed;
    this.renderConnection();
  }

  onStatus(s) {
    if (!s) return;
    this.statusFaults = Array.isArray(s.faults) ? s.faults : [];
    const sup = s.supervisor || {};
    this.tripFaults = Array.isArray(sup.trip_faults) ? sup.trip_faults : [];
    // The stream is fresher than a poll: the poll sets mode/state only without live telemetry.
    if (!this.telemetryFresh()) {
      text('status-mode', s.mode || '–');
      this.setState(sup.state || '–');
      this.offPath = sup.off_path || null;
      this.pathComplete = Boolean(sup.path_complete);
      this.setProgress(s.progress);
    }
    const link = s.link || {};
    const frames = link.frames && Number.isFinite(link.frames.received) ? `${link.frames.received} frames received` : '';
    $('status-link').title = frames;
    text(
      'status-link',
      `${link.transport || '–'} · GNSS ${age(link.tractor_gnss_age_s)} / ${age(link.trailer_gnss_age_s)} · steer ${age(
        link.tractor_steer_age_s,
      )} / ${age(link.trailer_feedback_age_s)}`,
    );
    const traj = s.trajectory || {};
    this.pathName = traj.name || '';
    text('status-trajectory', traj.name || '–');
    const length = Number.isFinite(traj.length_m) ? ` · ${traj.length_m.toFixed(1)} m` : '';
    text(
      'status-trajectory-detail',
      traj.source === 'builtin' ? `built-in${length}` : `${traj.id || '?'} v${traj.version ?? '?'}${length}`,
    );
    text('status-run', s.run ? `run ${s.run.id}${Number.isFinite(s.run.samples) ? ` · ${s.run.samples} samples` : ''}` : 'none (not engaged)');
    const est = s.estimator;
    // A sample without a new GNSS fix hands the estimator no position, which it reports as
    // invalid_input and bridges with the model's prediction; the runtime accepts that
    // (control_loop.cpp), and the status says which body had no new fix.
    const fix = (est && est.new_fix) || {};
    const noFix = est && est.status === 'invalid_input' && (fix.tractor === false || fix.trailer === false);
    text('status-estimator', est ? (noFix ? 'predicted (no new GNSS fix this sample)' : `${est.status || '–'}`) : '–');
    $('status-estimator').title = est ? `estimator status: ${est.status}` : '';
    const loop = s.loop || {};
    text(
      'status-loop',
      `${Number.isFinite(loop.period_s) ? `${(loop.period_s * 1000).toFixed(0)} ms` : '–'} · overruns ${loop.overruns ?? '–'} · telemetry dropped ${
        loop.telemetry_dropped ?? '–'
      }`,
    );
    const st = s.storage || {};
    text(
      'status-storage',
      `${st.degraded ? 'DEGRADED · ' : ''}written ${st.samples_written ?? '–'} · queued ${st.queued ?? '–'} · dropped ${st.dropped ?? '–'}${
        st.last_error ? ` · ${st.last_error}` : ''
      }`,
    );
    text('status-version', s.version ? `hitch ${s.version}` : '');
    this.renderFaults();
  }

  onTelemetry(msg) {
    this.telemetryFaults = Array.isArray(msg.faults) ? msg.faults : [];
    // The same message that says "safe_state" says what tripped it (not the next 2 s poll).
    if (Array.isArray(msg.trip_faults)) this.tripFaults = msg.trip_faults;
    this.offPath = msg.off_path || null;
    this.pathComplete = Boolean(msg.path_complete);
    this.telemetryAtMs = Date.now();
    text('status-mode', msg.mode || '–');
    this.setState(msg.state || '–');
    this.setProgress(msg.progress);
    this.renderFaults();
  }

  setProgress(p) {
    this.progress = p || null;
    text('status-progress', progressText(this.progress));
    const e = $('status-progress');
    const remaining = this.progress && Number.isFinite(this.progress.remaining_m) ? this.progress.remaining_m.toFixed(2) : '';
    if (e.dataset.remainingM !== remaining) e.dataset.remainingM = remaining;
  }

  onDropped(count) {
    this.dropped += count;
    text('status-dropped', `${this.dropped} live messages lost (slow link)`);
  }

  telemetryFresh() {
    return this.conn.state === 'connected' && Date.now() - this.telemetryAtMs < 1500;
  }

  setState(state) {
    this.state = state;
    this.renderState();
  }

  /** Without the live stream the supervisor state shown is only the last one known: it must
   *  not keep saying "engaged" in green while nobody knows (the vehicle may be in its safe state). */
  setStale(stale) {
    if (this.stale === stale) return;
    this.stale = stale;
    this.renderState();
  }

  renderState() {
    const e = $('status-state');
    text('status-state', this.stale && this.state ? `${this.state} (last known)` : this.state || '–');
    if (e.dataset.state !== this.state) e.dataset.state = this.state;
    if (e.dataset.stale !== String(this.stale)) e.dataset.stale = String(this.stale);
  }

  renderFaults() {
    const faults = this.telemetryFresh() && this.telemetryFaults ? [...this.telemetryFaults] : [...this.statusFaults];
    // The poll adds the service's own faults if the stream has not (yet) carried them.
    for (const f of this.statusFaults) if (f === 'storage_degraded' && !faults.includes(f)) faults.push(f);
    const banner = this.faultBanner;
    if (!faults.length) {
      if (!banner.hidden) banner.hidden = true;
    } else {
      const severity = faults.every((f) => f === 'storage_degraded') ? 'warn' : 'fault';
      if (banner.dataset.severity !== severity) banner.dataset.severity = severity;
      const label = severity === 'warn' ? 'WARNING' : 'FAULT';
      const note = severity === 'warn' ? ' — samples are not being recorded; control continues' : '';
      text('fault-label', label);
      text('fault-names', faults.join(', '));
      text('fault-note', note);
      if (banner.hidden) banner.hidden = false;
    }
    const safe = this.state === 'safe_state';
    if (this.stateBanner.hidden === safe) this.stateBanner.hidden = !safe;
    if (safe) {
      text(
        'state-trip',
        this.tripFaults.length ? `tripped by ${this.tripFaults.join(', ')}` : 'cause not reported',
      );
    }
    // An off-path trip says where the vehicle was: which body, how far, for how long.
    const figures = safe && this.tripFaults.includes('off_path') ? offPathText(this.offPath) : '';
    text('state-figures', figures ? `Off the path: ${figures}.` : '');
    const figuresHidden = !figures;
    if ($('state-figures').hidden !== figuresHidden) $('state-figures').hidden = figuresHidden;
    const complete = this.state === 'standby' && this.pathComplete;
    if (this.completeBanner.hidden === complete) this.completeBanner.hidden = !complete;
    if (complete) {
      text('complete-path', this.pathName ? `"${this.pathName}"` : 'the path');
      const done = this.progress && Number.isFinite(this.progress.done_m) ? ` (${metres(this.progress.done_m)})` : '';
      text('complete-detail', done);
    }
  }
}
