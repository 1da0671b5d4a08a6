// Canvas helpers shared by the live map and the trajectory preview: device-pixel-ratio aware
// sizing, the field-metres -> CSS-pixels view (x east to the right, y north up), a light metric
// grid, a metres scale bar, polylines and halo text legible in sunlight.

/** Sizes the canvas backing store to its CSS box times devicePixelRatio; returns the context
 *  scaled so that drawing happens in CSS pixels, with the CSS width and height. */
export function prepareCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const rect = canvas.getBoundingClientRect();
  const width = Math.max(1, Math.round(rect.width));
  const height = Math.max(1, Math.round(rect.height));
  const pw = Math.round(width * dpr);
  const ph = Math.round(height * dpr);
  if (canvas.width !== pw || canvas.height !== ph) {
    canvas.width = pw;
    canvas.height = ph;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, width, height);
  ctx.fillStyle = '#ffffff';
  ctx.fillRect(0, 0, width, height);
  return { ctx, width, height };
}

/** A view centred on (cx, cy) metres at `scale` CSS px per metre. */
export function makeView(width, height, cx, cy, scale) {
  return {
    width,
    height,
    cx,
    cy,
    scale,
    x: (mx) => width / 2 + (mx - cx) * scale,
    y: (my) => height / 2 - (my - cy) * scale,
  };
}

/** The view that fits a bounding box {minX, maxX, minY, maxY} with a margin in px. */
export function fitView(width, height, box, marginPx = 30) {
  const spanX = Math.max(box.maxX - box.minX, 1);
  const spanY = Math.max(box.maxY - box.minY, 1);
  const scale = Math.min(
    Math.max(width - 2 * marginPx, 10) / spanX,
    Math.max(height - 2 * marginPx, 10) / spanY,
  );
  return makeView(width, height, (box.minX + box.maxX) / 2, (box.minY + box.maxY) / 2, scale);
}

/** Grows a box to include the points [[x, y], ...] (non-finite values skipped). */
export function extendBox(box, points) {
  const b = box || { minX: Infinity, maxX: -Infinity, minY: Infinity, maxY: -Infinity };
  for (const p of points) {
    if (!p || !Number.isFinite(p[0]) || !Number.isFinite(p[1])) continue;
    b.minX = Math.min(b.minX, p[0]);
    b.maxX = Math.max(b.maxX, p[0]);
    b.minY = Math.min(b.minY, p[1]);
    b.maxY = Math.max(b.maxY, p[1]);
  }
  return b;
}

export function boxValid(box) {
  return box && Number.isFinite(box.minX) && Number.isFinite(box.maxY);
}

/** A "nice" length (1, 2, 5 x 10^k metres) close to `target` metres. */
export function niceLength(target) {
  const exp = Math.floor(Math.log10(Math.max(target, 1e-6)));
  const base = 10 ** exp;
  for (const m of [1, 2, 5, 10]) {
    if (m * base >= target) return m * base;
  }
  return 10 * base;
}

/** Light grid lines every `step` metres. */
export function drawGrid(ctx, view, step) {
  if (!(step > 0)) return;
  const x0 = view.cx - view.width / 2 / view.scale;
  const x1 = view.cx + view.width / 2 / view.scale;
  const y0 = view.cy - view.height / 2 / view.scale;
  const y1 = view.cy + view.height / 2 / view.scale;
  if ((x1 - x0) / step > 400 || (y1 - y0) / step > 400) return;
  ctx.save();
  ctx.strokeStyle = '#e3e6ea';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let gx = Math.ceil(x0 / step) * step; gx <= x1; gx += step) {
    const sx = Math.round(view.x(gx)) + 0.5;
    ctx.moveTo(sx, 0);
    ctx.lineTo(sx, view.height);
  }
  for (let gy = Math.ceil(y0 / step) * step; gy <= y1; gy += step) {
    const sy = Math.round(view.y(gy)) + 0.5;
    ctx.moveTo(0, sy);
    ctx.lineTo(view.width, sy);
  }
  ctx.stroke();
  ctx.restore();
}

/** Text with a white halo, readable over any line. */
export function haloText(ctx, text, x, y, { color = '#000', size = 16, align = 'left' } = {}) {
  ctx.save();
  ctx.font = `700 ${size}px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif`;
  ctx.textAlign = align;
  ctx.textBaseline = 'middle';
  ctx.lineJoin = 'round';
  ctx.lineWidth = 4;
  ctx.strokeStyle = '#ffffff';
  ctx.strokeText(text, x, y);
  ctx.fillStyle = color;
  ctx.fillText(text, x, y);
  ctx.restore();
}

/** The metres scale bar in the lower left corner; returns the bar length in metres. */
export function drawScaleBar(ctx, view) {
  const metres = niceLength(120 / view.scale);
  const px = metres * view.scale;
  const x = 16;
  const y = view.height - 22;
  ctx.save();
  ctx.fillStyle = 'rgba(255,255,255,0.85)';
  ctx.fillRect(x - 8, y - 30, px + 16, 44);
  ctx.strokeStyle = '#000';
  ctx.lineWidth = 5;
  ctx.lineCap = 'butt';
  ctx.beginPath();
  ctx.moveTo(x, y);
  ctx.lineTo(x + px, y);
  ctx.moveTo(x + 1, y - 9);
  ctx.lineTo(x + 1, y + 6);
  ctx.moveTo(x + px - 1, y - 9);
  ctx.lineTo(x + px - 1, y + 6);
  ctx.stroke();
  ctx.restore();
  const label = metres >= 1 ? `${metres} m` : `${Math.round(metres * 100)} cm`;
  haloText(ctx, label, x + px / 2, y - 17, { align: 'center', size: 16 });
  return metres;
}

/** A polyline through [[x, y], ...] (gaps at non-finite points). */
export function polyline(ctx, view, points, { color, width = 3, dash = null, alpha = 1 } = {}) {
  if (!points || points.length < 2) return;
  ctx.save();
  ctx.globalAlpha = alpha;
  ctx.strokeStyle = color;
  ctx.lineWidth = width;
  ctx.lineJoin = 'round';
  ctx.lineCap = 'round';
  if (dash) ctx.setLineDash(dash);
  ctx.beginPath();
  let pen = false;
  for (const p of points) {
    if (!p || !Number.isFinite(p[0]) || !Number.isFinite(p[1])) {
      pen = false;
      continue;
    }
    const sx = view.x(p[0]);
    const sy = view.y(p[1]);
    if (pen) ctx.lineTo(sx, sy);
    else ctx.moveTo(sx, sy);
    pen = true;
  }
  ctx.stroke();
  ctx.restore();
}
