// The dashboard: the job list (live), a form from a preset with the what-if fields, and the
// job page (progress from the event stream, Campbell diagram, mode view, critical speeds,
// downloads). Plain ES modules, no framework; every number comes from the API.

import { ApiProblem, download, getJson, getText, postJson, setToken, streamEvents, token } from "./api.js";
import { clampedInertialDiagram, coupledDiagram, showCampbell, zoomed, ZOOM_STEP } from "./campbell.js";
import { ModeView } from "./modeview.js";

const $ = (sel) => document.querySelector(sel);
const RPM_PER_RAD_S = 60 / (2 * Math.PI);
/** How often the job list is refreshed [ms] while the home page shows. */
const LIST_REFRESH_MS = 2000;

let listTimer = null;
let jobAbort = null;
let modeView = null;
let current = { id: null, result: null, pick: null, zoom: null, frame: null };

function fmt(v, digits = 4) {
  return typeof v === "number" && Number.isFinite(v) ? Number(v.toPrecision(digits)).toString() : "–";
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}

// ---- the token -------------------------------------------------------------------------

function initToken() {
  $("#token").value = token();
  $("#token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    setToken($("#token").value.trim());
    route();
  });
}

// ---- home: the form and the list ---------------------------------------------------------

function number(form, name) {
  const raw = form.elements[name].value.trim();
  // Not a number: sent as the text, so that the server names the field.
  if (raw === "") return raw;
  const v = Number(raw);
  return Number.isFinite(v) ? v : raw;
}

/** The preset with the form's what-if fields. */
function requestOf(preset, form) {
  const r = structuredClone(preset);
  const ratio = number(form, "tip_mass_ratio");
  if (ratio === "") {
    // Empty: the preset's own tip load (the cubesat's 30 g sensors).
  } else if (ratio === 0) {
    delete r.tip_load;
  } else {
    r.tip_load = r.tip_load || {};
    delete r.tip_load.mass_kg;
    r.tip_load.mass_ratio = ratio;
    r.tip_load.size = {
      along_y_m: number(form, "tip_y"),
      along_x_m: number(form, "tip_x"),
      along_z_m: number(form, "tip_z"),
    };
  }
  if (r.satellite) {
    // The mounts give each boom's base radius: the hub stays the preset's (none).
    r.satellite.hub.mass_kg = number(form, "hub_mass_kg");
    if (r.satellite.boom_pattern) r.satellite.boom_pattern.count = number(form, "boom_count");
    r.satellite.spin = form.elements.spin_model.value;
  } else {
    r.hub = r.hub || {};
    delete r.hub.base_radius_m;
    r.hub.base_radius_ratio = number(form, "base_radius_ratio");
  }
  r.spin = { from_rad_s: number(form, "spin_from"), to_rad_s: number(form, "spin_to"), steps: number(form, "spin_steps") };
  r.output = r.output || {};
  r.output.modes = number(form, "modes");
  return r;
}

function clearErrors(form) {
  for (const e of form.querySelectorAll(".field-error")) e.remove();
  for (const i of form.querySelectorAll("[aria-invalid]")) i.removeAttribute("aria-invalid");
  $("#form-errors").textContent = "";
}

/** Each problem pointer at its field (or the box below the form). */
function showErrors(form, problem) {
  const rest = [];
  for (const e of problem.errors || []) {
    const input = form.querySelector(`[data-pointer="${CSS.escape(e.pointer)}"]`);
    if (input) {
      input.setAttribute("aria-invalid", "true");
      input.after(el("span", { class: "field-error", "data-pointer": e.pointer }, e.message));
    } else {
      rest.push(`${e.pointer}: ${e.message}`);
    }
  }
  $("#form-errors").textContent = [problem.detail, ...rest].filter(Boolean).join(" — ");
}

/** The form for the chosen preset: the satellite's fields from it, or hidden. */
async function presetChanged(form) {
  try {
    const preset = await getJson(`/v1/presets/${encodeURIComponent(form.elements.preset.value)}`);
    const sat = preset.satellite;
    $("#satellite-fields").hidden = !sat;
    form.elements.base_radius_ratio.disabled = Boolean(sat);
    if (sat) {
      form.elements.hub_mass_kg.value = sat.hub.mass_kg;
      form.elements.boom_count.value = sat.boom_pattern ? sat.boom_pattern.count : "";
      form.elements.spin_model.value = sat.spin || "free";
      form.elements.tip_mass_ratio.value = "";
      form.elements.modes.value = preset.output.modes;
    } else {
      form.elements.tip_mass_ratio.value = "0";
    }
  } catch (e) {
    $("#form-errors").textContent = String(e.message || e);
  }
}

function initForm() {
  const form = $("#new-form");
  form.elements.preset.addEventListener("change", () => presetChanged(form));
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    clearErrors(form);
    // Every field that is not a number is marked at once (the server's parse stops at the
    // first); the ranges are the server's to judge.
    const ratio = form.elements.tip_mass_ratio.value.trim();
    const used = (i) => {
      if (i.disabled || i.closest("[hidden]")) return false;
      if (i.name === "tip_mass_ratio") return ratio !== ""; // empty: the preset's tip load
      if (i.name.startsWith("tip_")) return ratio !== "" && Number(ratio) !== 0;
      return true;
    };
    const notNumbers = [...form.querySelectorAll("input[inputmode]")]
      .filter((i) => used(i) && (i.value.trim() === "" || !Number.isFinite(Number(i.value.trim()))))
      .map((i) => ({ pointer: i.getAttribute("data-pointer"), message: `${JSON.stringify(i.value)} is not a number` }));
    if (notNumbers.length) {
      showErrors(form, { detail: `${notNumbers.length} field${notNumbers.length > 1 ? "s are" : " is"} not a number`, errors: notNumbers });
      return;
    }
    try {
      const preset = await getJson(`/v1/presets/${encodeURIComponent(form.elements.preset.value)}`);
      const job = await postJson("/v1/analyses", requestOf(preset, form));
      location.hash = `#/jobs/${job.id}`;
    } catch (e) {
      if (e instanceof ApiProblem) showErrors(form, e.problem);
      else $("#form-errors").textContent = String(e);
    }
  });
}

async function refreshList() {
  try {
    const page = await getJson("/v1/analyses?limit=20");
    const body = $("#jobs tbody");
    body.replaceChildren(
      ...page.items.map((j) => {
        const p = j.progress || {};
        const done = p.points_total ? `${p.points_done}/${p.points_total}` : "";
        return el(
          "tr",
          { "data-job": j.id },
          el("td", {}, el("a", { href: `#/jobs/${j.id}` }, j.id)),
          el("td", {}, j.label || ""),
          el("td", {}, el("span", { class: `status ${j.status}` }, j.status)),
          el("td", { class: "num" }, done),
          el("td", {}, (j.created_at || "").replace("T", " ").replace("Z", "")),
        );
      }),
    );
    $("#jobs-error").textContent = "";
  } catch (e) {
    $("#jobs-error").textContent = e instanceof ApiProblem && e.status === 401 ? "this server needs a token (top right)" : String(e.message || e);
  }
}

// ---- the job page --------------------------------------------------------------------------

function showStatus(s) {
  $("#job-status").textContent = s.status;
  $("#job-status").className = `status ${s.status}`;
  const p = s.progress || {};
  if (p.points_total) {
    $("#job-progress").max = p.points_total;
    $("#job-progress").value = p.points_done;
    // While running: the phase (its words) and the estimated time left.
    const phase = p.phase ? ` · ${p.phase.replace("_", " ")}` : "";
    const left = typeof p.seconds_left === "number" ? ` · about ${p.seconds_left < 10 ? p.seconds_left.toFixed(1) : Math.round(p.seconds_left)} s left` : "";
    $("#job-progress-text").textContent = `${p.points_done} of ${p.points_total} spin points${phase}${left}`;
  }
  if (s.error) $("#job-error").textContent = `${s.error.kind}: ${s.error.message}`;
}

async function openJob(id) {
  current = { id, result: null, pick: null, zoom: null, frame: null };
  $("#job-id").textContent = id;
  $("#job-error").textContent = "";
  $("#job-result").hidden = true;
  $("#job-progress").value = 0;
  $("#job-progress-text").textContent = "";
  jobAbort = new AbortController();
  const signal = jobAbort.signal;
  let last = null;
  try {
    last = await getJson(`/v1/analyses/${id}`);
    showStatus(last);
    if (last.status === "queued" || last.status === "running") {
      await streamEvents(`/v1/analyses/${id}/events`, (name, data) => {
        const v = JSON.parse(data);
        if (name === "status") { last = v; showStatus(v); }
        else if (name === "progress") showStatus({ status: v.status, progress: v });
      }, signal);
      last = await getJson(`/v1/analyses/${id}`);
      showStatus(last);
    }
    if (last.status === "succeeded" && !signal.aborted) await showResult(id);
    // A cancelled job keeps the spin points it finished as a partial result (409 without).
    if (last.status === "cancelled" && !signal.aborted) await showPartial(id);
  } catch (e) {
    if (!signal.aborted) $("#job-error").textContent = String(e.message || e);
  }
}

async function showPartial(id) {
  let result;
  try {
    result = await getJson(`/v1/analyses/${id}/result`);
  } catch (e) {
    if (e instanceof ApiProblem && e.status === 409) return;
    throw e;
  }
  const p = result.partial || {};
  $("#job-progress-text").textContent = `partial result: cancelled after ${p.points_done} of ${p.points_total} spin points (no critical speeds, error estimate, mode shapes or satellite)`;
  await showResult(id, result);
}

async function showResult(id, given) {
  const result = given || (await getJson(`/v1/analyses/${id}/result`));
  current.result = result;
  $("#job-result").hidden = false;
  const sat = result.satellite;
  // A satellite: the coupled model first (the clamped boom is the comparison section).
  $("#model").hidden = !sat;
  $("#model").value = sat ? "satellite" : "clamped";
  $("#frame").value = "rotating";
  showVerdict(sat);
  await drawCampbell();
  criticalTable(result);
  $("#notes").replaceChildren(...result.notes.concat(sat ? sat.notes || [] : []).map((n) => el("li", {}, n)));
  // The first mode at the first spin point until a point is clicked (a partial result has
  // no mode shapes to ask for).
  if (result.partial) return;
  const d = diagram();
  const b0 = d.branches.find((b) => b.mode_index.some((k) => k > 0));
  if (b0) {
    const i = Math.max(0, b0.mode_index.findIndex((k) => k > 0));
    await pick({ branch: b0.id, label: b0.label, mode: b0.mode_index[i], spin: d.spin_points[i].spin_rad_s, hz: b0.frequency_hz[i], root: b0.root });
  }
}

/** The model the page shows: `satellite` (coupled) or `clamped`. */
function model() {
  return current.result && current.result.satellite && $("#model").value === "satellite" ? "satellite" : "clamped";
}

/** The drawn branches and points of the model and frame shown. */
function diagram() {
  const r = current.result;
  if (model() === "satellite") return coupledDiagram(r.satellite, $("#frame").value);
  return $("#frame").value === "inertial" ? clampedInertialDiagram(r) : r;
}

/** The satellite's verdict, prominent: stable or not, the rule, the nutation's rate. */
function showVerdict(sat) {
  const box = $("#verdict");
  box.hidden = !sat;
  if (!sat) return;
  const st = sat.stability;
  box.className = `card verdict ${st.verdict}`;
  $("#verdict-word").textContent = st.verdict;
  const parts = [`${st.rule} rule`];
  if (st.decided_by) parts.push(`decided by the ${st.decided_by}`);
  if (typeof st.first_unstable_spin_rad_s === "number") parts.push(`first unstable at ${fmt(st.first_unstable_spin_rad_s)} rad/s`);
  if (typeof st.nutation_real_part_per_s === "number") {
    const grows = st.nutation_real_part_per_s > 0;
    parts.push(`damped nutation ${grows ? "grows" : "decays"}: Re(λ) = ${fmt(st.nutation_real_part_per_s)} 1/s, time constant ${fmt(st.nutation_time_constant_s)} s${st.nutation_damping_ratio !== undefined ? `, damping ratio ${fmt(st.nutation_damping_ratio)}, log decrement ${fmt(st.nutation_log_decrement)}` : ""} at ${fmt(st.at_spin_rad_s)} rad/s`);
  }
  parts.push(`rigid-body rule: ${st.rigid_body_rule}`);
  $("#verdict-detail").textContent = `${parts.join("; ")}. ${st.explanation}`;
}

/** Columns of the frequency table at most (evenly spread over the sweep, ends included). */
const TABLE_COLUMNS = 7;

/** The frequency table of the model shown: one row per branch (lowest first), its label, the
 * frequency at up to TABLE_COLUMNS spin rates ("–" where the branch is not reported). */
function frequencyTable() {
  const d = diagram();
  const n = d.spin_points.length;
  const cols = [];
  for (let i = 0; i < Math.min(n, TABLE_COLUMNS); i++) {
    const p = n <= TABLE_COLUMNS ? i : Math.round((i * (n - 1)) / (TABLE_COLUMNS - 1));
    if (!cols.includes(p)) cols.push(p);
  }
  const lowest = (b) => Math.min(...b.frequency_hz.filter((f) => typeof f === "number" && Number.isFinite(f)));
  const rows = [...d.branches].sort((a, b) => lowest(a) - lowest(b));
  const head = el("tr", {}, el("th", {}, "branch \\ spin [rad/s]"), ...cols.map((p) => el("th", { class: "num" }, fmt(d.spin_points[p].spin_rad_s))));
  $("#freq-table thead").replaceChildren(head);
  $("#freq-table tbody").replaceChildren(...rows.map((b) =>
    el("tr", { "data-branch": String(b.id) }, el("td", {}, b.label), ...cols.map((p) => el("td", { class: "num" }, fmt(b.frequency_hz[p]))))));
  $("#freq-caption").textContent = `${model() === "satellite" ? "coupled satellite" : "clamped boom"}, ${$("#frame").value} frame${cols.length < n ? `; ${cols.length} of ${n} spin rates (all in the CSV)` : ""}`;
}

async function drawCampbell() {
  const { id } = current;
  const unit = $("#spin-unit").value;
  const m = model();
  const frame = $("#frame").value;
  const z = current.zoom;
  const range = z ? `&f_min_hz=${z.f0}&f_max_hz=${z.f1}&spin_min_rad_s=${z.s0}&spin_max_rad_s=${z.s1}` : "";
  const svg = await getText(`/v1/analyses/${id}/campbell.svg?spin_unit=${unit}&model=${m}&frame=${frame}${range}`);
  current.frame = showCampbell($("#campbell"), $("#tooltip"), svg, diagram(), (p) => pick(p), zoomTo);
  $("#zoom-reset").disabled = !z;
  frequencyTable();
}

/** Redraws the diagram over new axis ranges (Hz, rad/s), `null` for the automatic ones. */
function zoomTo(range) {
  current.zoom = range;
  if (current.result) drawCampbell();
}

async function pick(p) {
  current.pick = p;
  const coupled = model() === "satellite";
  const k = coupled && (p.root === "nutation" || p.root === "tilt") ? p.root : p.mode;
  $("#mode-info").textContent = `${coupled ? "coupled " : ""}mode ${k} at ${fmt(p.spin)} rad/s (${p.label}, ${fmt(p.hz)} Hz)`;
  const path = coupled ? `satellite/modes/${k}` : `modes/${k}`;
  const set = await getJson(`/v1/analyses/${current.id}/${path}?spin=${p.spin}`);
  current.pick.path = path;
  modeView = modeView || new ModeView($("#mode-canvas"));
  modeView.show(set);
  $("#mode-canvas").setAttribute("data-mode", String(k));
  $("#mode-canvas").setAttribute("data-model", coupled ? "satellite" : "clamped");
  $("#mode-canvas").setAttribute("data-spin", String(set.spin_rad_s));
}

function criticalTable(result) {
  const cs = result.critical_speeds;
  const row = (kind, spin, what) =>
    el("tr", {}, el("td", {}, kind), el("td", { class: "num" }, fmt(spin)), el("td", { class: "num" }, fmt(spin * RPM_PER_RAD_S)), el("td", {}, what));
  const rows = [
    ...cs.divergence.map((d) => row("divergence", d.spin_rad_s, d.label)),
    ...cs.resonances.map((r) => row(`resonance EO ${r.engine_order}`, r.spin_rad_s, `branch ${r.branch} ${r.label} at ${fmt(r.frequency_hz)} Hz`)),
    ...cs.instability_ranges.map((u) => {
      // The bisected onset and end where the result has them (flutter), the sweep points otherwise.
      const from = typeof u.onset_rad_s === "number" ? u.onset_rad_s : u.from_rad_s;
      const to = typeof u.end_rad_s === "number" ? u.end_rad_s : u.to_rad_s;
      const partner = typeof u.partner_branch === "number" ? ` with branch ${u.partner_branch}` : "";
      return row(`${u.kind} range`, from, `to ${fmt(to)} rad/s, branch ${u.branch}${partner}`);
    }),
  ];
  if (!rows.length) rows.push(el("tr", {}, el("td", { colspan: "4" }, `none up to ${fmt(cs.searched_up_to_rad_s)} rad/s`)));
  // A satellite: its rows first (the coupled model: the verdict and the rule that decided,
  // the nutation at the top spin, the coupled branches' engine-order crossings), then the
  // clamped comparison's, each named so.
  const sat = result.satellite;
  if (sat) {
    const clamped = rows.map((r) => {
      r.firstChild.textContent = `clamped comparison: ${r.firstChild.textContent}`;
      return r;
    });
    rows.length = 0;
    const st = sat.stability;
    const first = typeof st.first_unstable_spin_rad_s === "number" ? st.first_unstable_spin_rad_s : NaN;
    rows.push(row(`satellite: ${st.verdict}`, first, `${st.rule} rule: ${st.explanation}`));
    const top = sat.spin_points[sat.spin_points.length - 1];
    if (top && top.nutation) {
      rows.push(row("satellite nutation", top.spin_rad_s, `${fmt(top.nutation.frequency_hz)} Hz spinning, ${fmt(top.nutation.inertial_frequency_hz)} Hz inertial (${top.nutation.whirl})`));
    }
    for (const u of sat.instability_ranges || []) {
      // The onset and end bisected on the coupled model where the result has them.
      const b = sat.branches[u.branch];
      const from = typeof u.onset_rad_s === "number" ? u.onset_rad_s : u.from_rad_s;
      const to = typeof u.end_rad_s === "number" ? u.end_rad_s : u.to_rad_s;
      const what = b ? (b.class && b.class !== b.label ? `${b.class}, ${b.label}` : b.label) : `branch ${u.branch}`;
      rows.push(row(`satellite ${u.kind} range`, from, `to ${fmt(to)} rad/s, branch ${u.branch} (${what})`));
    }
    for (const c of sat.crossings) {
      const b = sat.branches[c.branch];
      const what = b && b.class ? `${b.class}, ${c.branch_label}` : c.branch_label;
      rows.push(row(`satellite EO ${c.engine_order}`, c.spin_rad_s, `branch ${c.branch} (${what}) at ${fmt(c.frequency_hz)} Hz`));
    }
    rows.push(...clamped);
  }
  $("#critical tbody").replaceChildren(...rows);
}

function initJobPage() {
  $("#spin-unit").addEventListener("change", () => current.result && drawCampbell());
  $("#model").addEventListener("change", () => { current.zoom = null; if (current.result) drawCampbell(); });
  $("#frame").addEventListener("change", () => current.result && drawCampbell());
  $("#zoom-in").addEventListener("click", () => current.frame && zoomTo(zoomed(current.frame, 1 / ZOOM_STEP)));
  $("#zoom-out").addEventListener("click", () => current.frame && zoomTo(zoomed(current.frame, ZOOM_STEP)));
  $("#zoom-reset").addEventListener("click", () => zoomTo(null));
  $("#downloads").addEventListener("click", async (ev) => {
    const kind = ev.target.getAttribute("data-download");
    if (!kind || !current.id) return;
    ev.preventDefault();
    const id = current.id;
    const p = current.pick;
    const files = {
      result: [`/v1/analyses/${id}/result`, `result-${id}.json`],
      csv: [`/v1/analyses/${id}/campbell.csv?model=${model()}`, `campbell-${id}.csv`],
      svg: [`/v1/analyses/${id}/campbell.svg?spin_unit=${$("#spin-unit").value}&model=${model()}`, `campbell-${id}.svg`],
      vtu: p && p.path ? [`/v1/analyses/${id}/${p.path}.vtu?spin=${p.spin}`, `${p.path.startsWith("satellite") ? "satellite-" : ""}mode-${p.path.split("/").pop()}-${id}.vtu`] : null,
    };
    if (!files[kind]) return;
    try { await download(...files[kind]); } catch (e) { $("#job-error").textContent = String(e.message || e); }
  });
}

// ---- routing ---------------------------------------------------------------------------------

function route() {
  if (jobAbort) jobAbort.abort();
  clearInterval(listTimer);
  const m = location.hash.match(/^#\/jobs\/([^/]+)$/);
  $("#home").hidden = !!m;
  $("#job").hidden = !m;
  if (m) {
    openJob(decodeURIComponent(m[1]));
  } else {
    refreshList();
    listTimer = setInterval(refreshList, LIST_REFRESH_MS);
  }
}

initToken();
initForm();
initJobPage();
window.addEventListener("hashchange", route);
route();
