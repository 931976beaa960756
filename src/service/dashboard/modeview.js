// A small 3-D view of a mode shape on a 2-D canvas (no WebGL: it draws the same in a
// headless browser without a GPU). The boom's surface quads and the tip box (for a coupled
// satellite, `model: satellite`: every boom, tip box and the hub's box) are projected
// (orthographic, turned by dragging), sorted back to front and filled by the displacement
// modulus of the moment; the displacement is animated as Re((re + i im) e^{i w t}). Beside the
// moving surface: the undeformed outline (the boom's edges and tip box at rest, dashed), the
// clamp at the root (hatched; for a satellite the hub's box is the moving body itself), the
// frame's axes (x, y along the boom, z; the satellite frame for a satellite) and a colour bar
// of the displacement modulus (0 to the mode's largest, 1 in the file).

/** Visual displacement: the largest displacement (1 in the file) drawn as this share of L. */
const AMPLITUDE_OF_LENGTH = 0.12;
/** The section is widened to at least this share of L, so that twist and distortion show. */
const SECTION_OF_LENGTH = 0.08;
/** Seconds per drawn cycle (whatever the mode's frequency). */
const CYCLE_S = 1.6;

export class ModeView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.yaw = -0.5;
    this.pitch = 0.35;
    this.set = null;
    this.running = false;
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      this.yaw += (e.clientX - drag.x) * 0.01;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
    });
  }

  /** Shows `set` (a ModeShapeSet with one mode) and starts the animation. */
  show(set) {
    this.set = set;
    const hub = set.mesh.hub_points_m || [];
    const pts = set.mesh.boom_points_m.concat(set.mesh.tip_points_m, hub);
    const lo = (c) => Math.min(...pts.map((p) => p[c]));
    const hi = (c) => Math.max(...pts.map((p) => p[c]));
    const ext = (c) => hi(c) - lo(c);
    this.satellite = set.model === "satellite";
    if (this.satellite) {
      // The whole satellite about the middle of its box, to scale (no widening).
      this.length = Math.max(ext(0), ext(1), ext(2), 1e-6);
      this.centre = [0, 1, 2].map((c) => (lo(c) + hi(c)) / 2);
      this.widen = 1;
    } else {
      this.length = Math.max(ext(1), 1e-6);
      this.centre = [0, this.length / 2, 0];
      const width = Math.max(ext(0), ext(2), 1e-9);
      this.widen = Math.max(1, (SECTION_OF_LENGTH * this.length) / width);
    }
    this.t0 = performance.now();
    if (!this.running) {
      this.running = true;
      const frame = () => {
        this.draw((performance.now() - this.t0) / 1000);
        if (this.running) requestAnimationFrame(frame);
      };
      requestAnimationFrame(frame);
    }
  }

  /** Draws the moment `t` [s] of the animation. */
  draw(t) {
    const { ctx, canvas, set } = this;
    ctx.fillStyle = "#fafafa";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!set) return;
    const mode = set.modes[0];
    const phase = (2 * Math.PI * t) / CYCLE_S;
    const c = Math.cos(phase), s = Math.sin(phase);
    const amp = AMPLITUDE_OF_LENGTH * this.length;
    const w = this.widen;
    const moved = (points, re, im) =>
      points.map((p, i) => {
        const d = [0, 1, 2].map((k) => re[i][k] * c - im[i][k] * s);
        return { p: [p[0] * w + amp * d[0], p[1] + amp * d[1], p[2] * w + amp * d[2]], m: Math.hypot(...d) };
      });
    const boom = moved(set.mesh.boom_points_m, mode.boom_re, mode.boom_im);
    const tip = moved(set.mesh.tip_points_m, mode.tip_re, mode.tip_im);
    const hub = moved(set.mesh.hub_points_m || [], mode.hub_re || [], mode.hub_im || []);
    const [c0, c1, c2] = this.centre;
    const cy = Math.cos(this.yaw), sy = Math.sin(this.yaw), cp = Math.cos(this.pitch), sp = Math.sin(this.pitch);
    // Boom axis (y) across the screen, z up, x towards the viewer; then yaw and pitch.
    const project = ({ p }) => {
      const [X, Y, Z] = [p[1] - c1, p[2] - c2 * w, p[0] - c0 * w];
      const x1 = X * cy + Z * sy, z1 = -X * sy + Z * cy;
      const y2 = Y * cp - z1 * sp, z2 = Y * sp + z1 * cp;
      return [x1, y2, z2];
    };
    const scale = (0.8 * canvas.width) / this.length;
    const ox = canvas.width / 2, oy = canvas.height / 2;
    const screen = (v) => { const [x, y] = project(v); return [ox + x * scale, oy - y * scale]; };
    const atRest = (points) => points.map((p) => ({ p: [p[0] * w, p[1], p[2] * w] }));
    this.outline(atRest(set.mesh.boom_points_m), set.mesh.boom_quads, screen);
    this.outline(atRest(set.mesh.tip_points_m), set.mesh.tip_quads, screen);
    if (!this.satellite) this.clamp(atRest(set.mesh.boom_points_m), screen);
    const faces = [];
    const add = (verts, quads) => {
      const proj = verts.map(project);
      for (const q of quads) {
        const depth = q.reduce((a, i) => a + proj[i][2], 0) / 4;
        const m = q.reduce((a, i) => a + verts[i].m, 0) / 4;
        faces.push({ q, proj, depth, m });
      }
    };
    add(boom, set.mesh.boom_quads);
    add(tip, set.mesh.tip_quads);
    add(hub, set.mesh.hub_quads || []);
    faces.sort((a, b) => a.depth - b.depth);
    ctx.lineWidth = 0.5;
    ctx.strokeStyle = "rgba(30,30,30,0.35)";
    for (const f of faces) {
      ctx.beginPath();
      f.q.forEach((i, k) => {
        const [x, y] = f.proj[i];
        const sx = ox + x * scale, sy2 = oy - y * scale;
        if (k === 0) ctx.moveTo(sx, sy2); else ctx.lineTo(sx, sy2);
      });
      ctx.closePath();
      ctx.fillStyle = colour(Math.min(1, f.m));
      ctx.fill();
      ctx.stroke();
    }
    this.axes(project, scale);
    this.colourBar();
  }

  /** The undeformed surface's outer edges (quad edges used once), dashed grey. */
  outline(points, quads, screen) {
    if (!points.length) return;
    const { ctx } = this;
    const count = new Map();
    for (const q of quads) {
      for (let k = 0; k < 4; k++) {
        const a = q[k], b = q[(k + 1) % 4];
        const key = a < b ? `${a},${b}` : `${b},${a}`;
        count.set(key, (count.get(key) || 0) + 1);
      }
    }
    ctx.save();
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = "rgba(90,90,90,0.7)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const [key, n] of count) {
      if (n !== 1) continue;
      const [a, b] = key.split(",").map(Number);
      const [x0, y0] = screen(points[a]), [x1, y1] = screen(points[b]);
      ctx.moveTo(x0, y0);
      ctx.lineTo(x1, y1);
    }
    ctx.stroke();
    ctx.restore();
  }

  /** The clamp: a hatched plate across the root section (the points at the smallest y). */
  clamp(points, screen) {
    const { ctx } = this;
    const y0 = Math.min(...points.map((v) => v.p[1]));
    const root = points.filter((v) => Math.abs(v.p[1] - y0) < 1e-12).map(screen);
    if (root.length < 2) return;
    const xs = root.map((p) => p[0]), ys = root.map((p) => p[1]);
    const [x0, x1, ya, yb] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
    const pad = 10;
    ctx.save();
    ctx.strokeStyle = "#333";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo((x0 + x1) / 2, ya - pad);
    ctx.lineTo((x0 + x1) / 2, yb + pad);
    ctx.stroke();
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let y = ya - pad; y <= yb + pad; y += 5) {
      ctx.moveTo((x0 + x1) / 2, y);
      ctx.lineTo((x0 + x1) / 2 - 6, y + 5);
    }
    ctx.stroke();
    ctx.fillStyle = "#333";
    ctx.font = "11px sans-serif";
    ctx.fillText("clamp", (x0 + x1) / 2 - 34, ya - pad - 3);
    ctx.restore();
  }

  /** The frame's axes, bottom left, turned with the view. */
  axes(project, scale) {
    const { ctx, canvas } = this;
    const [c0, c1, c2] = this.centre;
    const origin = project({ p: [c0 * this.widen, c1, c2 * this.widen] });
    const at = [38, canvas.height - 38];
    const unit = 26 / scale;
    const names = this.satellite ? ["x", "y", "z"] : ["x", "y (boom)", "z"];
    const colours = ["#d62728", "#2ca02c", "#1f77b4"];
    ctx.save();
    ctx.lineWidth = 1.5;
    ctx.font = "11px sans-serif";
    [0, 1, 2].forEach((k) => {
      const p = [c0 * this.widen, c1, c2 * this.widen];
      p[k] += unit;
      const e = project({ p });
      const dx = (e[0] - origin[0]) * scale, dy = -(e[1] - origin[1]) * scale;
      ctx.strokeStyle = colours[k];
      ctx.fillStyle = colours[k];
      ctx.beginPath();
      ctx.moveTo(at[0], at[1]);
      ctx.lineTo(at[0] + dx, at[1] + dy);
      ctx.stroke();
      ctx.fillText(names[k], at[0] + dx * 1.15 + 2, at[1] + dy * 1.15 + 4);
    });
    ctx.restore();
  }

  /** The colour scale of the displacement modulus, right edge. */
  colourBar() {
    const { ctx, canvas } = this;
    const [x, top, h, wBar] = [canvas.width - 28, 24, canvas.height - 60, 10];
    ctx.save();
    for (let i = 0; i < h; i++) {
      ctx.fillStyle = colour(1 - i / (h - 1));
      ctx.fillRect(x, top + i, wBar, 1);
    }
    ctx.strokeStyle = "#555";
    ctx.strokeRect(x, top, wBar, h);
    ctx.fillStyle = "#333";
    ctx.font = "10px sans-serif";
    ctx.textAlign = "right";
    ctx.fillText("max", x - 3, top + 8);
    ctx.fillText("0", x - 3, top + h);
    ctx.fillText("|u|", x + wBar, top - 6);
    ctx.restore();
  }
}

/** Blue (at rest) to red (the largest displacement). */
function colour(v) {
  const r = Math.round(40 + 200 * v), g = Math.round(90 + 60 * (1 - Math.abs(2 * v - 1))), b = Math.round(220 - 180 * v);
  return `rgb(${r},${g},${b})`;
}
