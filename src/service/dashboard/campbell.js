// The service's Campbell SVG inlined, with hover (frequency, branch, class) and click (the
// mode at that point). The picture's root element publishes its plot box and axis ranges as
// data-* attributes; the points come from the result JSON, so nothing here depends on how
// the branches were tracked. A point that is missing or not finite is a gap.

const SVG_NS = "http://www.w3.org/2000/svg";
/** How near [picture px] the pointer must be to a point to pick it. */
const PICK_RADIUS_PX = 14;

function classOf(label) {
  return (label || "").split(/\s+/)[0] || "";
}

/** The plot's map from data to picture coordinates, read from the root element. */
function frameOf(svg) {
  const n = (name) => parseFloat(svg.getAttribute(`data-${name}`));
  const f = {
    left: n("plot-left"), top: n("plot-top"), width: n("plot-width"), height: n("plot-height"),
    s0: n("spin-min"), s1: n("spin-max"), f0: n("frequency-min-hz"), f1: n("frequency-max-hz"),
    unit: svg.getAttribute("data-spin-unit"),
  };
  const perRad = f.unit === "rpm" ? 60 / (2 * Math.PI) : 1;
  f.x = (spinRadS) => f.left + ((spinRadS * perRad - f.s0) / (f.s1 - f.s0)) * f.width;
  f.y = (hz) => f.top + f.height - ((hz - f.f0) / (f.f1 - f.f0)) * f.height;
  f.perRad = perRad;
  return f;
}

/** How much one zoom step (a button, a wheel notch) narrows or widens each axis. */
const ZOOM_STEP = 1.5;

/**
 * The axis ranges after zooming `frame` by `factor` (< 1 in, > 1 out) about the data point
 * under picture coordinates (`cx`, `cy`), or about the centre: `{f0, f1, s0, s1}` in Hz and
 * rad/s, the spin axis never below 0 and the frequency axis never below 0 Hz.
 */
export function zoomed(frame, factor, cx, cy) {
  const fx = cx === undefined ? 0.5 : (cx - frame.left) / frame.width;
  const fy = cy === undefined ? 0.5 : 1 - (cy - frame.top) / frame.height;
  const s0 = frame.s0 / frame.perRad, s1 = frame.s1 / frame.perRad;
  const sAt = s0 + fx * (s1 - s0), fAt = frame.f0 + fy * (frame.f1 - frame.f0);
  return clampRange({
    s0: sAt - fx * (s1 - s0) * factor, s1: sAt + (1 - fx) * (s1 - s0) * factor,
    f0: fAt - fy * (frame.f1 - frame.f0) * factor, f1: fAt + (1 - fy) * (frame.f1 - frame.f0) * factor,
  });
}

/** The axis ranges moved by (`dx`, `dy`) picture px (a drag), in Hz and rad/s. */
export function panned(frame, dx, dy) {
  const ds = (-dx / frame.width) * (frame.s1 - frame.s0) / frame.perRad;
  const df = (dy / frame.height) * (frame.f1 - frame.f0);
  return clampRange({ s0: frame.s0 / frame.perRad + ds, s1: frame.s1 / frame.perRad + ds, f0: frame.f0 + df, f1: frame.f1 + df });
}

function clampRange(r) {
  const shift = (lo, hi) => (lo < 0 ? [0, hi - lo] : [lo, hi]);
  const [s0, s1] = shift(r.s0, r.s1);
  const [f0, f1] = shift(r.f0, r.f1);
  return { s0, s1, f0, f1 };
}

/** The satellite's branches in the shape of the clamped ones, in `frameName` (the rigid
 * roots have mode 0; a point without an inertial frequency is a gap). */
export function coupledDiagram(sat, frameName) {
  const inertial = frameName === "inertial";
  // As the plot's labels: 12 %, 1.9 %, <0.1 %.
  const pct = (s) => (100 * s >= 9.5 ? `${(100 * s).toFixed(0)} %` : 100 * s >= 0.1 ? `${(100 * s).toFixed(1)} %` : "<0.1 %");
  const freq = (m) => (inertial ? m.inertial_frequency_hz : m.frequency_hz);
  const branches = sat.branches.map((b) => {
    const hz = [], modes = [];
    sat.spin_points.forEach((p) => {
      let f = null, k = 0;
      const m = p.modes.find((x) => x.branch === b.id);
      if (m) { f = freq(m); k = m.index; }
      else if (b.label === "nutation" && p.nutation) f = freq(p.nutation);
      else if (b.label === "tilt" && p.tilt) f = freq(p.tilt);
      hz.push(typeof f === "number" ? f : null);
      modes.push(k);
    });
    const family = typeof b.symmetry_family === "number" ? ` · family ${b.symmetry_family}` : "";
    return { id: b.id, label: `${b.class || b.label}${family} · hub ${pct(b.hub_share || 0)}`, root: b.label, frequency_hz: hz, mode_index: modes };
  });
  return { branches, spin_points: sat.spin_points };
}

/** As the service's `INERTIAL_DRAW_SHARE`: the smallest part of a clamped mode drawn. */
const INERTIAL_DRAW_SHARE = 0.1;

/** The clamped boom in the inertial frame, as the service draws it: each mode's part that
 * circles with the spin at `f + Omega/2pi`, against it at `|f - Omega/2pi|`, along the spin
 * axis at `f`, each part of a tenth or more on a branch of its own (clamped branch, part). */
export function clampedInertialDiagram(result) {
  const parts = [["forward", "forward_share", "forward_frequency_hz"], ["backward", "backward_share", "backward_frequency_hz"], ["along axis", "along_axis_share", null]];
  const keys = new Map();
  result.spin_points.forEach((p) => p.modes.forEach((m) => {
    if (!m.whirl) return;
    parts.forEach(([name, share], k) => {
      if (m.whirl[share] >= INERTIAL_DRAW_SHARE) keys.set(`${m.branch}/${k}`, [m.branch, k]);
    });
  }));
  const ordered = [...keys.values()].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const branches = ordered.map(([b, k], id) => {
    const source = result.branches.find((x) => x.id === b);
    const hz = [], modes = [];
    result.spin_points.forEach((p) => {
      const m = p.modes.find((x) => x.branch === b && x.whirl && x.whirl[parts[k][1]] >= INERTIAL_DRAW_SHARE);
      hz.push(m ? (parts[k][2] ? m.whirl[parts[k][2]] : m.frequency_hz) : null);
      modes.push(m ? m.index : 0);
    });
    return { id, label: `${source ? source.label : `branch ${b}`} · ${parts[k][0]}`, frequency_hz: hz, mode_index: modes };
  });
  return { branches, spin_points: result.spin_points };
}

/** Every drawn branch point in picture coordinates. */
function pointsOf(result, frame, shown) {
  const out = [];
  for (const b of result.branches) {
    if (!shown.has(String(b.id))) continue;
    result.spin_points.forEach((p, i) => {
      const hz = b.frequency_hz[i];
      if (typeof hz !== "number" || !Number.isFinite(hz)) return;
      const x = frame.x(p.spin_rad_s), y = frame.y(hz);
      // Outside the plot box a point is clipped from the picture: not to be picked either.
      if (x < frame.left - 0.5 || x > frame.left + frame.width + 0.5 || y < frame.top - 0.5 || y > frame.top + frame.height + 0.5) return;
      out.push({
        branch: b.id, label: b.label, cls: classOf(b.label), point: i,
        spin: p.spin_rad_s, hz, mode: (b.mode_index || [])[i] || 0, root: b.root,
        x, y,
      });
    });
  }
  return out;
}

/**
 * Puts `svgText` into `host` and wires the pointer: `tooltip` follows it, `onPick(point)`
 * gets {branch, label, cls, point, spin, hz, mode, root} on click. `result` holds the drawn
 * `branches` and `spin_points` (the result itself, or `coupledDiagram` of its satellite).
 */
export function showCampbell(host, tooltip, svgText, result, onPick, onZoom) {
  host.innerHTML = svgText;
  const svg = host.querySelector("svg");
  if (!svg) return null;
  const frame = frameOf(svg);
  const shown = new Set([...svg.querySelectorAll("path.branch")].map((p) => p.getAttribute("data-branch")));
  const points = pointsOf(result, frame, shown);
  const marker = document.createElementNS(SVG_NS, "circle");
  marker.setAttribute("r", "5");
  marker.setAttribute("fill", "none");
  marker.setAttribute("stroke", "#111");
  marker.setAttribute("stroke-width", "2");
  marker.setAttribute("visibility", "hidden");
  marker.setAttribute("class", "pick");
  svg.append(marker);

  const nearest = (ev) => {
    const ctm = svg.getScreenCTM();
    if (!ctm) return null;
    const pt = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(ctm.inverse());
    let best = null;
    let bestD = PICK_RADIUS_PX;
    for (const p of points) {
      const d = Math.hypot(p.x - pt.x, p.y - pt.y);
      if (d < bestD) { bestD = d; best = p; }
    }
    return best;
  };
  const unit = frame.unit;
  svg.addEventListener("mousemove", (ev) => {
    const p = nearest(ev);
    if (!p) {
      marker.setAttribute("visibility", "hidden");
      tooltip.hidden = true;
      return;
    }
    marker.setAttribute("cx", p.x.toFixed(2));
    marker.setAttribute("cy", p.y.toFixed(2));
    marker.setAttribute("visibility", "visible");
    tooltip.textContent =
      `${p.hz.toPrecision(4)} Hz at ${(p.spin * frame.perRad).toPrecision(4)} ${unit} · branch ${p.branch} ${p.label} · class ${p.cls} · mode ${p.mode}`;
    const box = host.parentElement.getBoundingClientRect();
    tooltip.style.left = `${ev.clientX - box.left + 12}px`;
    tooltip.style.top = `${ev.clientY - box.top + 12}px`;
    tooltip.hidden = false;
  });
  svg.addEventListener("mouseleave", () => {
    marker.setAttribute("visibility", "hidden");
    tooltip.hidden = true;
  });
  svg.addEventListener("click", (ev) => {
    if (dragged) { dragged = false; return; }
    const p = nearest(ev);
    if (p && (p.mode > 0 || p.root === "nutation" || p.root === "tilt")) onPick(p);
  });
  // Zoom with the wheel about the pointer, pan by dragging (both ask the server for the
  // picture of the new ranges through `onZoom`).
  const local = (ev) => {
    const ctm = svg.getScreenCTM();
    return ctm ? new DOMPoint(ev.clientX, ev.clientY).matrixTransform(ctm.inverse()) : null;
  };
  svg.addEventListener("wheel", (ev) => {
    const pt = local(ev);
    if (!pt || !onZoom) return;
    ev.preventDefault();
    onZoom(zoomed(frame, ev.deltaY < 0 ? 1 / ZOOM_STEP : ZOOM_STEP, pt.x, pt.y));
  }, { passive: false });
  let start = null;
  let dragged = false;
  svg.addEventListener("pointerdown", (ev) => { start = local(ev); });
  svg.addEventListener("pointerup", (ev) => {
    const end = local(ev);
    if (start && end && onZoom && Math.hypot(end.x - start.x, end.y - start.y) > 4) {
      dragged = true;
      onZoom(panned(frame, end.x - start.x, end.y - start.y));
    }
    start = null;
  });
  return frame;
}

export { ZOOM_STEP };
