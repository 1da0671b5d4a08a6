// Trajectories: pick or drop a file (.json, .csv, .geojson; Content-Type from the extension),
// validate it WITHOUT storing (POST /api/v1/trajectories?dry_run=true, no name) and
// preview it on #trajectory-preview over the active path, with the result or every problem's
// message (422); then "Store" (POST without dry_run), the stored versions (GET
// /api/v1/trajectories) and "Activate" (POST .../activate?version=N, refused while engaged).
//
// The name: a JSON or GeoJSON file may carry its own ("name" member), and the API keeps it over
// the name parameter (docs/trajectories.md). So the dry run goes without a name: when its answer
// names the trajectory, the name field shows that name, read-only, saying why; otherwise (CSV,
// or a file without a name) the field is editable, filled with the file name.

import { api, describeError } from './api.js';
import { boxValid, drawGrid, drawScaleBar, extendBox, fitView, haloText, niceLength, polyline, prepareCanvas } from './canvas.js';
import { COLORS } from './theme.js';

const $ = (id) => document.getElementById(id);

const TYPES = { json: 'application/json', csv: 'text/csv', geojson: 'application/geo+json' };
const MAX_BYTES = 4 * 1024 * 1024;

function contentTypeOf(fileName) {
  const m = /\.([a-z0-9]+)$/i.exec(fileName || '');
  return m ? TYPES[m[1].toLowerCase()] || null : null;
}

/** "1 problem", "3 problems". */
function plural(n, noun) {
  return `${n} ${noun}${n === 1 ? '' : 's'}`;
}

function el(tag, text, attrs) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = text;
  if (attrs) for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

export class Trajectories {
  /** onActivated(): the active path changed (the map reloads it). activePath(): its points. */
  constructor({ onActivated, activePath, isOnline }) {
    this.onActivated = onActivated;
    this.activePath = activePath;
    this.isOnline = isOnline;
    this.candidate = null; // {text, contentType, name, preview}
    this.input = $('trajectory-file');
    this.drop = $('trajectory-drop');
    this.result = $('trajectory-result');
    this.preview = $('trajectory-preview');
    this.store = $('trajectory-store');
    this.nameInput = $('trajectory-name');
    this.nameNote = $('trajectory-name-note');
    this.message = $('trajectory-message');
    this.listBody = $('trajectory-list');
    this.listKey = '';
    this.store.disabled = true;
    this.preview.dataset.points = '0';
    // Choosing the same file again must reload it: forget the old choice when the picker opens.
    this.input.addEventListener('click', () => {
      this.input.value = '';
    });
    this.input.addEventListener('change', () => {
      const file = this.input.files && this.input.files[0];
      if (file) this.load(file);
    });
    for (const type of ['dragenter', 'dragover']) {
      this.drop.addEventListener(type, (e) => {
        e.preventDefault();
        this.drop.classList.add('over');
      });
    }
    for (const type of ['dragleave', 'dragend']) this.drop.addEventListener(type, () => this.drop.classList.remove('over'));
    this.drop.addEventListener('drop', (e) => {
      e.preventDefault();
      this.drop.classList.remove('over');
      const file = e.dataTransfer && e.dataTransfer.files && e.dataTransfer.files[0];
      if (file) this.load(file);
    });
    // A file dropped next to the zone must not navigate away from the dashboard.
    window.addEventListener('dragover', (e) => e.preventDefault());
    window.addEventListener('drop', (e) => e.preventDefault());
    this.store.addEventListener('click', () => this.storeCandidate());
    $('trajectory-builtin').addEventListener('click', () => this.activate('figure-8', null));
    new ResizeObserver(() => this.drawPreview()).observe(this.preview);
    this.drawPreview();
  }

  setResult(valid, lines) {
    this.result.dataset.valid = String(valid);
    this.result.textContent = '';
    const [head, ...rest] = lines;
    this.result.append(el('strong', head));
    if (rest.length) {
      const ul = el('ul');
      for (const line of rest) ul.append(el('li', line));
      this.result.append(ul);
    }
  }

  /** The name field: editable (the name parameter is used) or fixed by the file itself. */
  setName(name, fromFile) {
    this.nameInput.value = name;
    this.nameInput.readOnly = fromFile;
    this.nameInput.dataset.fromFile = String(fromFile);
    this.nameNote.textContent = fromFile ? 'named in the file' : '';
  }

  setMessage(ok, text) {
    this.message.textContent = text;
    this.message.dataset.ok = String(ok);
  }

  async load(file) {
    this.candidate = null;
    this.store.disabled = true;
    this.drawPreview();
    const contentType = contentTypeOf(file.name);
    if (!contentType) {
      this.setResult(false, [`${file.name}: not a .json, .csv or .geojson file.`]);
      return;
    }
    if (file.size > MAX_BYTES) {
      this.setResult(false, [`${file.name}: ${(file.size / 1048576).toFixed(1)} MiB, larger than 4 MiB.`]);
      return;
    }
    const text = await file.text();
    this.setName(file.name, false);
    this.setResult(false, [`${file.name}: validating…`]);
    delete this.result.dataset.valid;
    const answer = await api.uploadTrajectory(text, contentType, undefined, true);
    if (answer.ok && answer.data) {
      const g = answer.data.geometry || {};
      const preview = Array.isArray(answer.data.preview_m) ? answer.data.preview_m : [];
      // Without a name parameter the API says "unnamed" unless the file names itself.
      const ownName = typeof g.name === 'string' && g.name !== 'unnamed' ? g.name : null;
      if (ownName) this.setName(ownName, true);
      this.candidate = { text, contentType, preview, fileName: file.name, ownName };
      const facts = [
        Number.isFinite(g.length_m) ? `${g.length_m.toFixed(1)} m long` : null,
        g.closed === undefined ? null : g.closed ? 'closed' : 'open',
        Number.isFinite(g.elements) ? `${g.elements} ${g.source_format === 'json_segments' ? 'segments' : 'points'}` : null,
        Number.isFinite(g.max_abs_curvature_per_m) ? `max curvature ${g.max_abs_curvature_per_m.toFixed(3)} 1/m` : null,
        g.source_format || null,
      ].filter(Boolean);
      this.setResult(true, [`${file.name}: valid, not stored yet`, facts.join(' · ')]);
      this.store.disabled = false;
    } else if (answer.status === 422 && answer.error) {
      const problems = Array.isArray(answer.error.problems) ? answer.error.problems : [];
      const lines = problems.map((p) => (p.line && !/\bline\b/.test(p.message) ? `line ${p.line}: ${p.message}` : p.message));
      const omitted = answer.error.omitted_problems || 0;
      if (omitted > 0) lines.push(`… and ${plural(omitted, 'more problem')}`);
      this.setResult(false, [`${file.name}: rejected (${plural(problems.length + omitted, 'problem')})`, ...lines]);
    } else {
      this.setResult(false, [`${file.name}: ${describeError(answer)}`]);
    }
    this.drawPreview();
  }

  async storeCandidate() {
    const c = this.candidate;
    if (!c || c.stored) return;
    this.store.disabled = true;
    const name = c.ownName || this.nameInput.value.trim() || c.fileName;
    const answer = await api.uploadTrajectory(c.text, c.contentType, name, false);
    if (answer.ok && answer.data && answer.data.trajectory) {
      const t = answer.data.trajectory;
      this.setMessage(
        true,
        answer.data.created
          ? `Stored "${t.name}" as ${t.id} version ${t.version}.`
          : `Already stored: "${t.name}" is ${t.id} version ${t.version}.`,
      );
      this.candidate = { ...c, stored: true };
      await this.refresh();
    } else {
      this.store.disabled = false;
      this.setMessage(false, `Store: ${describeError(answer)}`);
    }
  }

  async activate(id, version) {
    const answer = await api.activateTrajectory(id, version ?? undefined);
    if (answer.ok && answer.data) {
      const t = answer.data.trajectory || {};
      const remembered = answer.data.remembered === false ? ' (followed now, but the store could not remember it)' : '';
      this.setMessage(true, `Activated ${t.name || id}${t.version ? ` version ${t.version}` : ''}${remembered}.`);
      this.onActivated();
      await this.refresh();
    } else {
      this.setMessage(false, `Activate: ${describeError(answer)}`);
    }
  }

  /** Reloads the list of stored versions (quietly nothing while offline). */
  async refresh() {
    if (!this.isOnline()) return;
    const answer = await api.trajectories();
    if (!answer.ok || !answer.data) return;
    const list = Array.isArray(answer.data.trajectories) ? answer.data.trajectories : [];
    const key = JSON.stringify(list);
    if (key === this.listKey) return;
    this.listKey = key;
    $('trajectory-empty').hidden = list.length > 0;
    const rows = list.map((t) => {
      const tr = el('tr', null, { 'data-id': t.id, 'data-version': String(t.version) });
      if (t.active) tr.classList.add('active');
      tr.append(
        el('td', t.name),
        el('td', `${t.id} v${t.version}`),
        el('td', t.format),
        el('td', Number.isFinite(t.created_unix_ms) ? new Date(t.created_unix_ms).toLocaleString() : '–'),
      );
      const cell = el('td');
      if (t.active) cell.append(el('span', 'active', { class: 'badge' }));
      const button = el('button', 'Activate', { type: 'button', class: 'trajectory-activate' });
      button.addEventListener('click', () => this.activate(t.id, t.version));
      cell.append(button);
      tr.append(cell);
      return tr;
    });
    this.listBody.replaceChildren(...rows);
  }

  drawPreview() {
    const canvas = this.preview;
    const points = this.candidate ? this.candidate.preview : [];
    canvas.dataset.points = String(points.length);
    if (canvas.offsetParent === null) return; // hidden: drawn when the view is shown
    const { ctx, width, height } = prepareCanvas(canvas);
    const active = this.activePath() || [];
    const box = extendBox(null, points.length ? points : active);
    if (!boxValid(box)) {
      haloText(ctx, 'Choose or drop a file to preview it here', width / 2, height / 2, { align: 'center', size: 18 });
      return;
    }
    const view = fitView(width, height, box, 36);
    drawGrid(ctx, view, niceLength(60 / view.scale));
    polyline(ctx, view, active, { color: '#8a8f96', width: 3, dash: [8, 6] });
    polyline(ctx, view, points, { color: COLORS.tractor, width: 4 });
    if (points.length) {
      const p = points[0];
      ctx.fillStyle = COLORS.tractor;
      ctx.beginPath();
      ctx.arc(view.x(p[0]), view.y(p[1]), 7, 0, 2 * Math.PI);
      ctx.fill();
      haloText(ctx, 'start', view.x(p[0]) + 12, view.y(p[1]) - 12, { size: 15 });
    }
    drawScaleBar(ctx, view);
  }
}
