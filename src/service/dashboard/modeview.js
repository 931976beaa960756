// A small 3-D view of a mode shape on a 2-D canvas (no WebGL: it draws the same in a
// headless browser without a GPU). The boom's surface quads and the tip box (for a coupled
// satellite, `model: satellite`: every boom, tip box and the hub's box) are projected
// (orthographic, turned by dragging), sorted back to front and filled by the displacement
// modulus of the moment; the displacement is animated as Re((re + i im) e^{i w t}).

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
    const ox = canvas.width / 2, oy = canvas.height / 2;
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
  }
}

/** Blue (at rest) to red (the largest displacement). */
function colour(v) {
  const r = Math.round(40 + 200 * v), g = Math.round(90 + 60 * (1 - Math.abs(2 * v - 1))), b = Math.round(220 - 180 * v);
  return `rgb(${r},${g},${b})`;
}
