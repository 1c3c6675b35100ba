// antroute serve: the live planning page. A plain canvas over the JSON API of antroute.serve;
// every check is the server's (the core's messages), this page only edits, draws and streams.
"use strict";

const $ = (id) => document.getElementById(id);
const COLOURS = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f", "#4e342e"];
const FINAL = "#ff00c8";
const FLYABLE = "#00c853";

const state = {
  scenario: null, // the scenario's JSON object (Scenario.to_json's keys)
  undo: [], redo: [],
  mode: "move", selected: null, drag: null, zone: null,
  planners: [], choices: {}, exportFormats: [],
  run: null, queue: [], head: 0, final: null, paused: false, history: [], live: null, result: null, compared: [],
  valid: false,
};
window.antroute = state; // for the browser tests and the curious

// what terrain.js, fly.js and fleet.js add to the page: layers drawn under the threats and over
// the routes, handlers of a changed scenario, of a result, of a display reset and of the core's
// error, map modes of their own, and things on the map of their own to press (`hits`, each
// giving a hit or null), drag (`drags`, by the hit's kind) and delete when selected (`remove`,
// by the selection's kind)
const hooks = { under: [], over: [], changed: [], result: [], reset: [], error: [], modes: {}, hits: [], drags: {}, remove: {} };

// ---- the API -------------------------------------------------------------------------------
async function call(method, path, body) {
  const r = await fetch(path, {
    method, headers: body === undefined ? {} : { "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  let data = null;
  try { data = JSON.parse(text); } catch (e) { data = text; }
  if (!r.ok) {
    const d = data && data.detail;
    const message = d && d.message ? d.message : (typeof d === "string" ? d : JSON.stringify(d));
    const err = new Error(message);
    err.field = d && d.field; err.status = r.status;
    throw err;
  }
  return data;
}

function say(text) { $("message").textContent = text || ""; }

// ---- the scenario and its history ------------------------------------------------------------
const copy = (x) => JSON.parse(JSON.stringify(x));

function edit(change) {
  const before = copy(state.scenario);
  change(state.scenario);
  // a change that changes nothing (a field's second change event, on its blur) is no step
  if (JSON.stringify(before) === JSON.stringify(state.scenario)) return;
  state.undo.push(before);
  if (state.undo.length > 200) state.undo.shift();
  state.redo = [];
  changed();
}

function undo() {
  if (!state.undo.length) return;
  state.redo.push(copy(state.scenario));
  state.scenario = state.undo.pop();
  changed();
}

function redo() {
  if (!state.redo.length) return;
  state.undo.push(copy(state.scenario));
  state.scenario = state.redo.pop();
  changed();
}

let validating = 0;
async function changed() {
  fillFields();
  draw();
  hooks.changed.forEach((h) => h(state.scenario));
  const mine = ++validating;
  try {
    const v = await call("POST", "/api/validate", { scenario: state.scenario });
    if (mine !== validating) return;
    state.valid = true;
    $("rmin").textContent = v.r_min_km.toFixed(2);
    showTurnModel(v);
    showScenarioError(null);
    say(v.warnings.length ? "warning: " + v.warnings.join("; ") : "");
  } catch (e) {
    if (mine !== validating) return;
    state.valid = false;
    $("rmin").textContent = "-";
    $("rmin-model").textContent = "";
    showScenarioError(e);
  }
}

// the turn model of R_min: eq. 3 of the paper (a load factor), or a level turn (a load factor
// with turn_model = "level", or a bank angle, which gives only a level turn)
function showTurnModel(v) {
  const uav = state.scenario.uav || {}, bank = uav.max_bank_deg;
  const model = $("rmin-model");
  model.textContent = bank != null ? `(a level turn at ${bank} deg bank)`
    : v.turn_model === "level" ? "(a level turn)" : "(eq. 3)";
  const select = document.querySelector("[data-key='uav.turn_model']");
  select.value = v.turn_model;
  select.disabled = bank != null; // a bank gives only the level turn
  // the load factor a bank means, 1 / cos(bank), shown where the load factor would be typed
  document.querySelector("[data-key='uav.max_load_factor']").placeholder =
    bank != null ? `${(1 / Math.cos((bank * Math.PI) / 180)).toFixed(3)} (the bank's)` : "";
}

// the fields of the scenario's keys: the scenario's and the fleet's (fleet.js's panel)
const FIELDS = "#scenario-fields [data-key], #fleet-fields [data-key]";

function showScenarioError(e) {
  const fields = document.querySelectorAll(FIELDS), message = $("scenario-error");
  fields.forEach((i) => i.classList.remove("bad"));
  message.textContent = e ? e.message : "";
  // the core names a member's key `member[2].speed_kmh`, its field's key is member.2.speed_kmh
  const field = e && e.field ? e.field.replace(/\[(\d+)\]/g, ".$1") : null;
  // the message goes below the field it names (uav.turn_limit_deg, map.cells, ...), after the
  // field's label, never inside it (where it would widen the input); a fleet's key's at the end
  // of the fleet's panel; else at the scenario fieldset's end
  const bad = field ? [...fields].filter((i) => i.dataset.key.startsWith(field)) : [];
  bad.forEach((i) => i.classList.add("bad"));
  const label = bad.length ? bad[bad.length - 1].closest("#scenario-fields label") : null;
  if (label) label.after(message);
  else if (field && /^(member|fleet)\b/.test(field)) $("fleet-fields").append(message);
  else $("scenario-fields").append(message);
  hooks.error.forEach((h) => h(field));
}

function getKey(obj, key) {
  return key.split(".").reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

function setKey(obj, key, value) {
  const parts = key.split(".");
  let o = obj;
  parts.slice(0, -1).forEach((k, i) => {
    if (o[k] == null) o[k] = /^\d+$/.test(parts[i + 1]) ? [] : {};
    o = o[k];
  });
  o[parts[parts.length - 1]] = value;
}

// the keys whose blank field removes them
const BLANK_DROPS = /^(uav\.max_bank_deg|fleet\.\w+|member\.\d+\.\w+)$/;

function dropKey(obj, key) {
  const parts = key.split("."), o = getKey(obj, parts.slice(0, -1).join("."));
  if (o != null) delete o[parts[parts.length - 1]];
}

function fillFields() {
  document.querySelectorAll("#scenario-fields input, #fleet-fields input[data-key]").forEach((input) => {
    if (document.activeElement === input) return;
    const v = getKey(state.scenario, input.dataset.key);
    input.value = v == null ? "" : v;
  });
}

function fieldChanged(input) {
  const key = input.dataset.key;
  const raw = input.value.trim();
  edit((s) => {
    if (key.startsWith("map.geo_origin")) {
      const lat = document.querySelector('[data-key="map.geo_origin.0"]').value.trim();
      const lon = document.querySelector('[data-key="map.geo_origin.1"]').value.trim();
      if (lat === "" && lon === "") delete s.map.geo_origin;
      else s.map.geo_origin = [Number(lat), Number(lon)];
      return;
    }
    const value = input.type === "number" ? (raw === "" ? null : Number(raw)) : raw;
    // a blank optional key is no key: no bank (the load factor's turn), a member's own value
    // (the scenario's then), a fleet's (its default)
    if (value === null && BLANK_DROPS.test(key)) dropKey(s, key);
    else setKey(s, key, value);
    // the steepest bank and the load factor are alternatives: giving one drops the other
    if (key === "uav.max_bank_deg" && value !== null) { delete s.uav.max_load_factor; delete s.uav.turn_model; }
    if (key === "uav.max_load_factor" && value !== null) delete s.uav.max_bank_deg;
  });
}

// ---- the map: cells to canvas and back ---------------------------------------------------------
const canvas = $("map");
const ctx = canvas.getContext("2d");
const MARGIN = 28;

function frame() {
  const m = state.scenario.map;
  const [x0, y0] = m.origin, [cols, rows] = m.cells;
  const side = Math.max(cols, rows);
  const scale = (canvas.width - 2 * MARGIN) / side;
  return { x0: x0 - 0.5, y0: y0 - 0.5, cols, rows, scale };
}

function toCanvas(x, y) {
  const f = frame();
  return [MARGIN + (x - f.x0) * f.scale, canvas.height - MARGIN - (y - f.y0) * f.scale];
}

function toCells(px, py) {
  const f = frame();
  return [(px - MARGIN) / f.scale + f.x0, (canvas.height - MARGIN - py) / f.scale + f.y0];
}
state.toCanvas = toCanvas;

function draw() {
  if (!state.scenario) return;
  const s = state.scenario, f = frame();
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#fafafa";
  const [ax, ay] = toCanvas(f.x0, f.y0 + f.rows), [bx, by] = toCanvas(f.x0 + f.cols, f.y0);
  ctx.fillRect(ax, ay, bx - ax, by - ay);
  hooks.under.forEach((h) => h(ax, ay, bx, by));
  drawPheromone(f);
  drawAxes(f, ax, ay, bx, by);
  (s.no_fly || []).forEach((z, i) => {
    ctx.beginPath();
    z.polygon.forEach(([x, y], k) => { const [px, py] = toCanvas(x, y); k ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.closePath();
    ctx.fillStyle = "rgba(183, 28, 28, 0.25)"; ctx.fill();
    ctx.strokeStyle = isSelected("zone", i) ? "#000" : "#b71c1c"; ctx.lineWidth = isSelected("zone", i) ? 2.5 : 1.5; ctx.stroke();
    z.polygon.forEach(([x, y]) => dot(x, y, 3, "#b71c1c"));
    // QGroundControl's mid-edge handles: press one to add a vertex there (and drag it)
    if (state.mode === "move") midpoints(z.polygon).forEach(([x, y]) => handle(x, y));
  });
  (s.radar || []).forEach((r, i) => {
    const [cx, cy] = toCanvas(r.center[0], r.center[1]);
    ctx.beginPath(); ctx.arc(cx, cy, r.radius * f.scale, 0, 2 * Math.PI);
    ctx.fillStyle = "rgba(96, 96, 96, 0.28)"; ctx.fill();
    ctx.strokeStyle = isSelected("radar", i) ? "#000" : "#555"; ctx.lineWidth = isSelected("radar", i) ? 2.5 : 1.2; ctx.stroke();
    dot(r.center[0], r.center[1], 3, "#333");
  });
  if (state.zone) {
    ctx.beginPath();
    state.zone.forEach(([x, y], k) => { const [px, py] = toCanvas(x, y); k ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.strokeStyle = "#b71c1c"; ctx.setLineDash([4, 3]); ctx.stroke(); ctx.setLineDash([]);
  }
  state.compared.forEach((c) => c.result.waypoints && line(c.result.waypoints, c.colour, 2.2));
  const live = state.live;
  if (live && !state.result) {
    if (live.route) line(live.route, "#90a4ae", 1.5);
    if (live.best_route) line(live.best_route, "#2e7d32", 2.5);
  }
  if (state.result && state.result.status === "found") line(state.result.waypoints, FINAL, 3.5);
  if (state.result && state.result.trajectory) line(state.result.trajectory.points, FLYABLE, 2);
  hooks.over.forEach((h) => h());
  marker(s.start, "#1b5e20", "S");
  marker(s.target, "#0d47a1", "T");
}

function drawAxes(f, ax, ay, bx, by) {
  ctx.strokeStyle = "#777"; ctx.lineWidth = 1; ctx.strokeRect(ax, ay, bx - ax, by - ay);
  ctx.fillStyle = "#555"; ctx.font = "10px system-ui"; ctx.textAlign = "center";
  const km = state.scenario.map.cell_km;
  const step = Math.max(1, Math.round(f.cols / 8));
  for (let x = Math.ceil(f.x0); x <= f.x0 + f.cols; x += step) {
    const [px] = toCanvas(x, f.y0); ctx.fillText((x * km).toFixed(0), px, by + 12);
  }
  ctx.textAlign = "right";
  for (let y = Math.ceil(f.y0); y <= f.y0 + f.rows; y += step) {
    const [, py] = toCanvas(f.x0, y); ctx.fillText((y * km).toFixed(0), ax - 3, py + 3);
  }
  ctx.textAlign = "left"; ctx.fillText("km", bx - 14, by + 24);
}

function drawPheromone(f) {
  const live = state.live;
  if (!live || !live.pheromone) return;
  const p = live.pheromone, kx = f.cols / p.columns, ky = f.rows / p.rows;
  for (let r = 0; r < p.rows; r++) {
    for (let c = 0; c < p.columns; c++) {
      const v = p.levels[r * p.columns + c];
      if (v < 4) continue;
      const [px, py] = toCanvas(f.x0 + c * kx, f.y0 + (r + 1) * ky);
      ctx.fillStyle = `rgba(230, ${Math.round(180 - v * 0.5)}, 0, ${(v / 255) * 0.75})`;
      ctx.fillRect(px, py, kx * f.scale + 0.5, ky * f.scale + 0.5);
    }
  }
}

function line(points, colour, width) {
  ctx.beginPath();
  points.forEach(([x, y], k) => { const [px, py] = toCanvas(x, y); k ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.lineJoin = "round"; ctx.stroke();
}

function dot(x, y, r, colour) {
  const [px, py] = toCanvas(x, y);
  ctx.beginPath(); ctx.arc(px, py, r, 0, 2 * Math.PI); ctx.fillStyle = colour; ctx.fill();
}

// the midpoint of each edge of a polygon, edge k running from vertex k to vertex k + 1
function midpoints(poly) {
  return poly.map((a, k) => { const b = poly[(k + 1) % poly.length]; return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]; });
}
state.midpoints = midpoints;

function handle(x, y) {
  const [px, py] = toCanvas(x, y);
  ctx.beginPath(); ctx.arc(px, py, 4, 0, 2 * Math.PI);
  ctx.fillStyle = "rgba(255, 255, 255, 0.85)"; ctx.fill();
  ctx.strokeStyle = "#b71c1c"; ctx.lineWidth = 1.2; ctx.stroke();
  ctx.beginPath(); ctx.moveTo(px - 2.5, py); ctx.lineTo(px + 2.5, py); ctx.moveTo(px, py - 2.5); ctx.lineTo(px, py + 2.5); ctx.stroke();
}

function marker(p, colour, label) {
  const [px, py] = toCanvas(p[0], p[1]);
  ctx.beginPath(); ctx.arc(px, py, 7, 0, 2 * Math.PI); ctx.fillStyle = colour; ctx.fill();
  ctx.fillStyle = "#fff"; ctx.font = "bold 9px system-ui"; ctx.textAlign = "center"; ctx.fillText(label, px, py + 3);
}

const isSelected = (kind, i) => state.selected && state.selected.kind === kind && state.selected.index === i;

// ---- editing on the map -----------------------------------------------------------------------
function hit(px, py) {
  const s = state.scenario, f = frame();
  const near = (p, tol = 9) => { const [x, y] = toCanvas(p[0], p[1]); return Math.hypot(x - px, y - py) <= tol; };
  for (const h of hooks.hits) { const found = h(s, near); if (found) return found; }
  if (near(s.start)) return { kind: "start" };
  if (near(s.target)) return { kind: "target" };
  for (let i = (s.no_fly || []).length - 1; i >= 0; i--) {
    const k = s.no_fly[i].polygon.findIndex((v) => near(v, 7));
    if (k >= 0) return { kind: "vertex", index: i, vertex: k };
  }
  for (let i = (s.no_fly || []).length - 1; i >= 0; i--) {
    const k = midpoints(s.no_fly[i].polygon).findIndex((m) => near(m, 6));
    if (k >= 0) return { kind: "midpoint", index: i, edge: k };
  }
  for (let i = (s.radar || []).length - 1; i >= 0; i--) {
    const r = s.radar[i];
    const [cx, cy] = toCanvas(r.center[0], r.center[1]);
    const d = Math.hypot(cx - px, cy - py), edge = r.radius * f.scale;
    if (Math.abs(d - edge) <= 6) return { kind: "edge", index: i };
    if (d < edge) return { kind: "radar", index: i };
  }
  const [x, y] = toCells(px, py);
  for (let i = (s.no_fly || []).length - 1; i >= 0; i--) {
    if (inside(s.no_fly[i].polygon, x, y)) return { kind: "zone", index: i };
  }
  return null;
}

function inside(poly, x, y) {
  let c = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i], [xj, yj] = poly[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) c = !c;
  }
  return c;
}

const round = (v, k = 10) => Math.round(v * k) / k;

function pointer(e) {
  const b = canvas.getBoundingClientRect();
  return [(e.clientX - b.left) * (canvas.width / b.width), (e.clientY - b.top) * (canvas.height / b.height)];
}

canvas.addEventListener("mousedown", (e) => {
  if (!state.scenario) return;
  const [px, py] = pointer(e);
  const [x, y] = toCells(px, py);
  if (hooks.modes[state.mode]) { hooks.modes[state.mode](x, y); return; }
  if (state.mode === "radar") {
    edit((s) => { (s.radar = s.radar || []).push({ center: [round(x), round(y)], radius: 3 }); });
    state.selected = { kind: "radar", index: state.scenario.radar.length - 1 };
    draw();
    return;
  }
  if (state.mode === "zone") {
    state.zone = state.zone || [];
    state.zone.push([round(x), round(y)]);
    draw();
    return;
  }
  const h = hit(px, py);
  state.selected = h && h.select ? h.select : h && ["radar", "edge"].includes(h.kind) ? { kind: "radar", index: h.index }
    : h && ["zone", "vertex", "midpoint"].includes(h.kind) ? { kind: "zone", index: h.index } : null;
  if (h && h.kind === "midpoint") {
    // the new vertex goes between the edge's ends and is dragged from there; pressing the
    // handle is already an edit, so that a click alone adds the vertex (one step to undo)
    const before = copy(state.scenario), poly = state.scenario.no_fly[h.index].polygon;
    const [mx, my] = midpoints(poly)[h.edge];
    poly.splice(h.edge + 1, 0, [round(mx), round(my)]);
    state.drag = { kind: "vertex", index: h.index, vertex: h.edge + 1, before, moved: true };
  } else if (h && h.kind !== "zone") {
    state.drag = { ...h, before: copy(state.scenario), moved: false };
  }
  draw();
});

canvas.addEventListener("mousemove", (e) => {
  const d = state.drag;
  if (!d) return;
  const [x, y] = toCells(...pointer(e));
  const s = state.scenario;
  d.moved = true;
  if (d.kind === "start" || d.kind === "target") s[d.kind] = [Math.round(x), Math.round(y)];
  else if (d.kind === "radar") s.radar[d.index].center = [round(x), round(y)];
  else if (d.kind === "edge") {
    const c = s.radar[d.index].center;
    s.radar[d.index].radius = Math.max(0.1, round(Math.hypot(x - c[0], y - c[1])));
  } else if (d.kind === "vertex") s.no_fly[d.index].polygon[d.vertex] = [round(x), round(y)];
  else if (hooks.drags[d.kind]) hooks.drags[d.kind](s, d, x, y);
  draw();
});

window.addEventListener("mouseup", () => {
  const d = state.drag;
  state.drag = null;
  if (!d || !d.moved) return;
  // one drag is one step of the history
  state.undo.push(d.before); state.redo = [];
  changed();
});

canvas.addEventListener("dblclick", () => closeZone());

function closeZone() {
  if (state.mode !== "zone" || !state.zone) return;
  const z = state.zone;
  state.zone = null;
  // a double click adds its point twice
  const pts = z.filter((p, i) => i === 0 || p[0] !== z[i - 1][0] || p[1] !== z[i - 1][1]);
  if (pts.length >= 3) edit((s) => { (s.no_fly = s.no_fly || []).push({ polygon: pts }); });
  else draw();
}

function deleteSelected() {
  const sel = state.selected;
  if (!sel) return;
  edit((s) => {
    if (hooks.remove[sel.kind]) hooks.remove[sel.kind](s, sel.index);
    else (sel.kind === "radar" ? s.radar : s.no_fly).splice(sel.index, 1);
  });
  state.selected = null;
  draw();
}

document.addEventListener("keydown", (e) => {
  const typing = ["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement.tagName);
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "z" && !typing) {
    e.preventDefault();
    e.shiftKey ? redo() : undo();
  } else if (e.key === "Enter" && !typing) closeZone();
  else if ((e.key === "Delete" || e.key === "Backspace") && !typing) deleteSelected();
  else if (e.key === "Escape") { state.zone = null; state.memberDraft = null; draw(); }
});

// ---- planners and their parameters ------------------------------------------------------------
function fillPlanners() {
  // the fleet's planners apart, after the one-UAV planners (which plan each member alone)
  const option = (p) => `<option value="${p.name}" title="${p.summary}">${p.name}</option>`;
  const one = state.planners.filter((p) => !p.fleet), fleet = state.planners.filter((p) => p.fleet);
  $("planner").innerHTML = one.map(option).join("") +
    (fleet.length ? `<optgroup label="fleet planners">${fleet.map(option).join("")}</optgroup>` : "");
  $("compare-planners").innerHTML = one.map((p) =>
    `<label><span>${p.name}</span><input type="checkbox" value="${p.name}" ${["aco", "optimal", "theta-star"].includes(p.name) ? "checked" : ""}></label>`).join("");
  fillParameters();
}

function fillParameters() {
  const p = state.planners.find((q) => q.name === $("planner").value);
  $("parameters").innerHTML = Object.entries(p.defaults).map(([name, v]) => {
    const choices = state.choices[name];
    let input;
    if (choices) input = `<select data-param="${name}">${choices.map((c) => `<option ${c === v ? "selected" : ""}>${c}</option>`).join("")}</select>`;
    else if (typeof v === "boolean") input = `<input data-param="${name}" type="checkbox" ${v ? "checked" : ""}>`;
    else input = `<input data-param="${name}" type="number" step="any" value="${v == null ? "" : v}" placeholder="${v == null ? "auto" : ""}">`;
    return `<label>${name} ${input}</label>`;
  }).join("");
}

function parameters() {
  const p = state.planners.find((q) => q.name === $("planner").value);
  const out = {};
  document.querySelectorAll("#parameters [data-param]").forEach((el) => {
    const name = el.dataset.param, d = p.defaults[name];
    let v = el.type === "checkbox" ? el.checked : el.value;
    if (el.type === "number") { if (v === "") return; v = Number(v); }
    if (v !== d) out[name] = v; // only what the user changed: the rest are the core's defaults
  });
  return out;
}

// the key under the map: the plan's (null), or another's (a comparison's planners, a flight's lines)
function showLegend(keys) {
  $("legend").hidden = !!keys;
  $("key").hidden = !keys;
  $("key").innerHTML = (keys || []).map((k) =>
    `<span class="entry" style="color:${k.colour}"><span class="k" style="background:${k.colour}"></span>${k.name}</span>`).join("");
}

// ---- export ----------------------------------------------------------------------------------
const EXPORT_NAMES = { "qgc-plan": "QGC .plan", wpl: "WPL", kml: "KML", geojson: "GeoJSON", csv: "CSV", json: "result JSON" };

// what the export buttons export: the plan shown, or the flight shown (its flown mission, in
// the world at the flight's end, as `antroute fly --export` writes it), with a line saying which
function exportable() {
  const r = state.result, f = state.flight;
  if (r && r.fleet) return { what: "a fleet: antroute plan --out writes its files (a plan per member); the page exports one UAV's" };
  if (r) {
    return r.status === "found" ? { data: r, what: `the plan: ${r.planner}, ${r.length_km.toFixed(2)} km` }
      : { what: `the plan found no route (${r.termination || r.status}): nothing to export` };
  }
  if (f && f.fleet) return { what: "a fleet's flight: antroute fly --json writes it (a record per member); the page exports one UAV's" };
  if (f) {
    const flight = f.out.flight, n = f.popUps.length;
    const pops = n ? `, ${n} pop-up${n === 1 ? "" : "s"} replanned around` : "";
    return ["arrived", "unavoidable"].includes(flight.status)
      ? { data: f.out, what: `the flight: the path flown, ${flight.flown_length_km.toFixed(2)} km${pops} (as antroute fly --export)` }
      : { what: `the flight did not reach its target (${flight.status}): nothing to export` };
  }
  return { what: "nothing yet: Run a plan or Fly it" };
}

function fillExports() {
  const e = exportable();
  $("export-what").textContent = e.what;
  $("export-error").textContent = "";
  $("exports").innerHTML = state.exportFormats.map((f) =>
    `<button data-export="${f}" ${e.data ? "" : "disabled"}>${EXPORT_NAMES[f] || f}</button>`).join("");
}

async function download(fmt) {
  $("export-error").textContent = "";
  const data = exportable().data;
  if (!data) return;
  const r = await fetch(`/api/export?format=${fmt}`, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(data) });
  if (!r.ok) {
    const d = (await r.json()).detail;
    $("export-error").textContent = d.message || JSON.stringify(d);
    return;
  }
  const name = (r.headers.get("Content-Disposition").match(/filename="([^"]+)"/) || [])[1] || "route";
  saveBlob(await r.blob(), name);
}

function saveBlob(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// ---- loading and saving scenarios --------------------------------------------------------------
async function loadPreset(name) {
  const p = await call("GET", `/api/presets/${encodeURIComponent(name)}`);
  setScenario(p.scenario);
  showSource(null);
}

// the preset box names where the scenario came from: a preset, or a file opened (its own
// entry, so that choosing the preset it replaced loads that preset again)
function showSource(file) {
  const box = $("preset");
  let entry = box.querySelector("option[data-file]");
  if (!file) { if (entry) entry.remove(); return; }
  if (!entry) { entry = document.createElement("option"); entry.dataset.file = "1"; entry.value = ""; box.prepend(entry); }
  entry.textContent = `file: ${file}`;
  entry.title = `the scenario of the file ${file}`;
  box.value = "";
}

function setScenario(s) {
  if (state.scenario) { state.undo.push(copy(state.scenario)); state.redo = []; }
  resetDisplay();
  state.scenario = s; state.selected = null;
  changed(); fillExports();
}

async function openFile(file) {
  const text = await file.text();
  try {
    const v = await call("POST", "/api/validate", { scenario: text });
    setScenario(v.scenario);
    showSource(file.name);
  } catch (e) { showScenarioError(e); say(`${file.name}: ${e.message}`); }
}

async function saveToml() {
  try {
    const v = await call("POST", "/api/validate", { scenario: state.scenario });
    saveBlob(new Blob([v.toml], { type: "application/toml" }), `${state.scenario.name || "scenario"}.toml`);
  } catch (e) { showScenarioError(e); }
}

// ---- start ------------------------------------------------------------------------------------
async function main() {
  const info = await call("GET", "/api/planners");
  state.planners = info.planners; state.choices = info.choices; state.exportFormats = info.export_formats;
  fillPlanners(); fillExports();
  const presets = await call("GET", "/api/presets");
  $("preset").innerHTML = presets.map((p) => `<option value="${p.name}" title="${p.description}">${p.name}</option>`).join("");
  $("preset").value = "paper-four-threats";
  await loadPreset("paper-four-threats");
  state.undo = [];
  $("preset").onchange = () => $("preset").value && loadPreset($("preset").value);
  $("open").onchange = (e) => e.target.files[0] && openFile(e.target.files[0]);
  $("save").onclick = saveToml;
  $("undo").onclick = undo; $("redo").onclick = redo;
  $("planner").onchange = fillParameters;
  $("run").onclick = startRun; $("stop").onclick = stopRun;
  $("delete").onclick = deleteSelected;
  $("speed").oninput = () => { const v = Number($("speed").value); $("speed-shown").textContent = v >= 60 ? "live" : `${v} iterations/s`; };
  $("pause").onclick = togglePause; $("step").onclick = step;
  $("exports").onclick = (e) => e.target.dataset.export && download(e.target.dataset.export);
  document.querySelectorAll("#scenario-fields [data-key]").forEach((i) => { i.onchange = () => fieldChanged(i); });
  document.querySelectorAll("#tools [data-mode]").forEach((b) => {
    b.onclick = () => {
      state.mode = b.dataset.mode; state.zone = null; state.memberDraft = null;
      document.querySelectorAll("#tools [data-mode]").forEach((o) => o.classList.toggle("on", o === b));
      draw();
    };
  });
  document.body.dataset.ready = "1";
}

// once every script of the page has run (run.js, compare.js, terrain.js and fly.js add to this one)
document.addEventListener("DOMContentLoaded", () => main().catch((e) => say("could not start: " + e.message)));
