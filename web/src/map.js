// Live map (canvas #map): the active path (GET /api/v1/trajectories/active -> preview_m), the
// tractor and the trailer drawn to scale at their estimated poses (and at their true poses,
// dashed and labelled "truth", when the stream's `truth` is not null), the last ~60 s of trails,
// the reference points, the predicted horizons, a metres scale bar and a light grid. "Follow
// vehicle" keeps the tractor centred at a zoom of the user's choice; otherwise the whole field
// (path and vehicle) is fitted. Telemetry updates the data-* attributes of the canvas at once;
// drawing happens at most once per animation frame.
//
// Geometry (control/include/hitch/control/types.hpp): tractor wheelbase L_t = 1.4 m, hitch
// L_d = 1.1 m behind the tractor's rear axle, trailer axle L_i = 1.3 m behind the hitch. The
// body outlines are APPROXIMATE (the real bodies are not modelled): each body is a 1.6 m wide
// rectangle oriented by its psi, the tractor from 0.3 m behind its rear axle to 2.2 m ahead
// of it (2.5 m), the trailer 2 m long centred on its axle.

import {
  boxValid,
  drawGrid,
  drawScaleBar,
  extendBox,
  fitView,
  haloText,
  makeView,
  niceLength,
  polyline,
  prepareCanvas,
} from './canvas.js';
import { COLORS } from './theme.js';

const TRAIL_S = 60;
const TRAIL_MAX = 2000;
const WHEELBASE_M = 1.4;
const HITCH_M = 1.1;
const DRAWBAR_M = 1.3;
const WIDTH_M = 1.6;
const TRACTOR = { back: -0.3, front: 2.2 };
const TRAILER = { back: -1.0, front: 1.0 };
const WHEEL = { length: 0.6, width: 0.28, track: 1.3 };

function pose(p) {
  return p && Number.isFinite(p.x_m) && Number.isFinite(p.y_m) && Number.isFinite(p.psi_rad)
    ? p
    : null;
}

/** Body-frame point (along, left) of a pose to field metres. */
function at(p, along, left) {
  const c = Math.cos(p.psi_rad);
  const s = Math.sin(p.psi_rad);
  return [p.x_m + along * c - left * s, p.y_m + along * s + left * c];
}

function rectangle(p, back, front, halfWidth) {
  return [
    at(p, back, -halfWidth),
    at(p, front, -halfWidth),
    at(p, front, halfWidth),
    at(p, back, halfWidth),
  ];
}

function pathOf(ctx, view, corners) {
  ctx.beginPath();
  corners.forEach((q, i) => (i ? ctx.lineTo(view.x(q[0]), view.y(q[1])) : ctx.moveTo(view.x(q[0]), view.y(q[1]))));
  ctx.closePath();
}

/** A wheel centred at body point (along, left), turned by `steer` rad relative to the body. */
function wheel(ctx, view, p, along, left, steer) {
  const centre = at(p, along, left);
  const w = { x_m: centre[0], y_m: centre[1], psi_rad: p.psi_rad + (steer || 0) };
  pathOf(ctx, view, rectangle(w, -WHEEL.length / 2, WHEEL.length / 2, WHEEL.width / 2));
  ctx.fill();
}

export class LiveMap {
  constructor(canvas, followButton, zoomIn, zoomOut, caption) {
    this.canvas = canvas;
    this.followButton = followButton;
    this.zoomIn = zoomIn;
    this.zoomOut = zoomOut;
    this.caption = caption;
    this.follow = true;
    this.spanM = 25; // width of the view in follow mode, metres
    this.path = [];
    this.pathBox = null;
    this.last = null; // last telemetry
    this.trails = { tractor: [], trailer: [], trueTractor: [], trueTrailer: [] };
    this.messages = 0;
    this.pending = false;
    followButton.addEventListener('click', () => this.setFollow(!this.follow));
    zoomIn.addEventListener('click', () => this.zoom(0.5));
    zoomOut.addEventListener('click', () => this.zoom(2));
    new ResizeObserver(() => this.requestDraw()).observe(canvas);
    this.setFollow(true);
    this.updateAttributes();
  }

  setFollow(follow) {
    this.follow = follow;
    this.followButton.setAttribute('aria-pressed', String(follow));
    this.zoomIn.disabled = !follow;
    this.zoomOut.disabled = !follow;
    this.caption.textContent = follow ? 'Following the vehicle' : 'Whole field';
    this.requestDraw();
  }

  zoom(factor) {
    this.spanM = Math.min(1000, Math.max(8, this.spanM * factor));
    this.requestDraw();
  }

  /** The active path: [[x, y], ...] in field metres (null: none). */
  setPath(points) {
    this.path = Array.isArray(points) ? points : [];
    this.pathBox = this.path.length ? extendBox(null, this.path) : null;
    this.updateAttributes();
    this.requestDraw();
  }

  /** One telemetry message of the stream. */
  onTelemetry(msg) {
    this.messages += 1;
    this.last = msg;
    const t = msg.time_unix_ms;
    const push = (trail, p) => {
      if (p && Number.isFinite(p.x_m) && Number.isFinite(p.y_m)) trail.push([p.x_m, p.y_m, t]);
      else if (trail.length && trail[trail.length - 1] !== null) trail.push(null);
    };
    push(this.trails.tractor, msg.estimate && msg.estimate.tractor);
    push(this.trails.trailer, msg.estimate && msg.estimate.trailer);
    push(this.trails.trueTractor, msg.truth && msg.truth.tractor);
    push(this.trails.trueTrailer, msg.truth && msg.truth.trailer);
    for (const key of Object.keys(this.trails)) {
      const trail = this.trails[key];
      let drop = 0;
      while (
        drop < trail.length &&
        (trail.length - drop > TRAIL_MAX || (trail[drop] && trail[drop][2] < t - TRAIL_S * 1000) || trail[drop] === null)
      ) {
        drop += 1;
      }
      if (drop) trail.splice(0, drop);
    }
    this.updateAttributes();
    this.requestDraw();
  }

  /** Forgets the trails (e.g. after the path changed). */
  clearTrails() {
    for (const key of Object.keys(this.trails)) this.trails[key] = [];
    this.requestDraw();
  }

  updateAttributes() {
    const c = this.canvas;
    const tractor = this.last && this.last.estimate && this.last.estimate.tractor;
    const horizon = this.last && this.last.horizon_m && this.last.horizon_m.tractor;
    c.dataset.tractorX = tractor && Number.isFinite(tractor.x_m) ? tractor.x_m.toFixed(2) : '';
    c.dataset.tractorY = tractor && Number.isFinite(tractor.y_m) ? tractor.y_m.toFixed(2) : '';
    c.dataset.pathPoints = String(this.path.length);
    c.dataset.horizonPoints = String(Array.isArray(horizon) ? horizon.length : 0);
    c.dataset.messages = String(this.messages);
  }

  requestDraw() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  view(width, height) {
    const m = this.last;
    const tractor = m && m.estimate && pose(m.estimate.tractor);
    if (this.follow && tractor) {
      return makeView(width, height, tractor.x_m, tractor.y_m, width / this.spanM);
    }
    let box = this.pathBox ? { ...this.pathBox } : null;
    if (m && m.estimate) {
      box = extendBox(box, [m.estimate.tractor, m.estimate.trailer].filter(Boolean).map((p) => [p.x_m, p.y_m]));
    }
    if (!boxValid(box)) box = { minX: -20, maxX: 20, minY: -20, maxY: 20 };
    return fitView(width, height, box, 40);
  }

  draw() {
    if (!this.canvas.isConnected || this.canvas.offsetParent === null) return;
    const { ctx, width, height } = prepareCanvas(this.canvas);
    const view = this.view(width, height);
    // What the map shows, in field metres (for the tests: follow vs whole field, zoom).
    this.canvas.dataset.viewCenterX = view.cx.toFixed(2);
    this.canvas.dataset.viewCenterY = view.cy.toFixed(2);
    this.canvas.dataset.viewWidthM = (width / view.scale).toFixed(2);
    drawGrid(ctx, view, niceLength(60 / view.scale));
    polyline(ctx, view, this.path, { color: COLORS.path, width: 4 });
    const m = this.last;
    const trail = (points, color, dash) =>
      polyline(ctx, view, points.map((q) => (q ? [q[0], q[1]] : null)), { color, width: 2.5, dash, alpha: 0.75 });
    trail(this.trails.trueTractor, COLORS.truth, [2, 5]);
    trail(this.trails.trueTrailer, COLORS.truth, [2, 5]);
    trail(this.trails.tractor, COLORS.tractor, null);
    trail(this.trails.trailer, COLORS.trailer, null);
    if (m) {
      if (m.truth) this.drawBodies(ctx, view, m.truth, m.measured_rad, true);
      if (m.estimate) this.drawBodies(ctx, view, m.estimate, m.measured_rad, false);
      // The horizons (a few metres: mostly under the bodies) on top, with a white halo.
      const hz = m.horizon_m || {};
      for (const [points, color] of [
        [hz.trailer, COLORS.trailer],
        [hz.tractor, COLORS.tractor],
      ]) {
        polyline(ctx, view, points, { color: '#ffffff', width: 7 });
        polyline(ctx, view, points, { color, width: 3.5, dash: [8, 5] });
        const last = Array.isArray(points) && points[points.length - 1];
        if (last) this.dot(ctx, view, last, color);
      }
      const ref = m.reference || {};
      this.drawReference(ctx, view, ref.trailer, COLORS.trailer);
      this.drawReference(ctx, view, ref.tractor, COLORS.tractor);
      if (m.truth && pose(m.truth.tractor)) {
        const t = m.truth.tractor;
        const x = view.x(t.x_m);
        const y = view.y(t.y_m);
        const lx = x + 34;
        const ly = y - 34;
        ctx.save();
        ctx.strokeStyle = COLORS.truth;
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.moveTo(x, y);
        ctx.lineTo(lx - 4, ly + 6);
        ctx.stroke();
        ctx.restore();
        haloText(ctx, 'truth', lx, ly, { size: 15 });
      }
    } else {
      haloText(ctx, 'Waiting for telemetry…', width / 2, height / 2, { align: 'center', size: 20 });
    }
    drawScaleBar(ctx, view);
  }

  drawBodies(ctx, view, poses, steer, truth) {
    const tractor = pose(poses.tractor);
    const trailer = pose(poses.trailer);
    const s = steer || {};
    const outline = (corners, fill, stroke) => {
      ctx.save();
      pathOf(ctx, view, corners);
      if (truth) {
        ctx.setLineDash([6, 4]);
        ctx.lineWidth = 2.5;
        ctx.strokeStyle = COLORS.truth;
        ctx.stroke();
      } else {
        ctx.fillStyle = fill;
        ctx.fill();
        ctx.lineWidth = 3;
        ctx.strokeStyle = stroke;
        ctx.stroke();
      }
      ctx.restore();
    };
    const hw = WIDTH_M / 2;
    ctx.save();
    // Drawbar: tractor rear axle -> hitch -> trailer axle.
    ctx.strokeStyle = truth ? COLORS.truth : '#222';
    ctx.lineWidth = truth ? 2 : 4;
    if (truth) ctx.setLineDash([6, 4]);
    ctx.beginPath();
    if (trailer) {
      const hitch = at(trailer, DRAWBAR_M, 0);
      ctx.moveTo(view.x(trailer.x_m), view.y(trailer.y_m));
      ctx.lineTo(view.x(hitch[0]), view.y(hitch[1]));
    }
    if (tractor) {
      const hitch = at(tractor, -HITCH_M, 0);
      ctx.moveTo(view.x(tractor.x_m), view.y(tractor.y_m));
      ctx.lineTo(view.x(hitch[0]), view.y(hitch[1]));
    }
    ctx.stroke();
    ctx.restore();
    if (trailer) {
      if (!truth) {
        ctx.fillStyle = '#111';
        wheel(ctx, view, trailer, 0, WHEEL.track / 2, s.trailer);
        wheel(ctx, view, trailer, 0, -WHEEL.track / 2, s.trailer);
      }
      outline(rectangle(trailer, TRAILER.back, TRAILER.front, hw), 'rgba(196, 60, 0, 0.35)', COLORS.trailer);
    }
    if (tractor) {
      if (!truth) {
        ctx.fillStyle = '#111';
        wheel(ctx, view, tractor, 0, WHEEL.track / 2, 0);
        wheel(ctx, view, tractor, 0, -WHEEL.track / 2, 0);
        wheel(ctx, view, tractor, WHEELBASE_M, WHEEL.track / 2, s.tractor);
        wheel(ctx, view, tractor, WHEELBASE_M, -WHEEL.track / 2, s.tractor);
      }
      outline(rectangle(tractor, TRACTOR.back, TRACTOR.front, hw), 'rgba(0, 56, 168, 0.35)', COLORS.tractor);
      // Heading: a triangle at the front.
      const tip = at(tractor, TRACTOR.front + 0.5, 0);
      const l = at(tractor, TRACTOR.front - 0.3, 0.45);
      const r = at(tractor, TRACTOR.front - 0.3, -0.45);
      ctx.save();
      pathOf(ctx, view, [tip, l, r]);
      ctx.fillStyle = truth ? 'rgba(0,0,0,0)' : COLORS.tractor;
      ctx.strokeStyle = truth ? COLORS.truth : '#ffffff';
      ctx.lineWidth = 1.5;
      if (truth) ctx.setLineDash([4, 3]);
      ctx.fill();
      ctx.stroke();
      ctx.restore();
    }
  }

  dot(ctx, view, p, color) {
    if (!Number.isFinite(p[0]) || !Number.isFinite(p[1])) return;
    ctx.save();
    ctx.beginPath();
    ctx.arc(view.x(p[0]), view.y(p[1]), 5, 0, 2 * Math.PI);
    ctx.fillStyle = color;
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 2;
    ctx.fill();
    ctx.stroke();
    ctx.restore();
  }

  drawReference(ctx, view, p, color) {
    if (!p || !Number.isFinite(p.x_m) || !Number.isFinite(p.y_m)) return;
    const x = view.x(p.x_m);
    const y = view.y(p.y_m);
    ctx.save();
    ctx.beginPath();
    ctx.moveTo(x, y - 9);
    ctx.lineTo(x + 9, y);
    ctx.lineTo(x, y + 9);
    ctx.lineTo(x - 9, y);
    ctx.closePath();
    ctx.fillStyle = color;
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = 2.5;
    ctx.fill();
    ctx.stroke();
    ctx.restore();
  }
}
