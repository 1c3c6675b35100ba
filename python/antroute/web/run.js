// antroute serve: a live run (POST /api/runs and its event stream), replayed at the display
// speed, and its statistics and convergence chart. Loaded after app.js, whose helpers it uses.
"use strict";

// the most convergence rows the page keeps while a run streams (the chart thins beyond it)
const MAX_HISTORY = 20000;

// ---- a live run -----------------------------------------------------------------------------
// The display replays the run on its own clock, one iteration at a time at the chosen speed
// (all that has arrived at once when "live"); the planner is never slowed. Each iteration
// received waits in `state.queue` as its row of the convergence history; the routes and the
// pheromone an event carries go with the last of its rows (the server sends at most about 30
// events a second and coalesces them for a slow reader, its `history` rows accumulating), so a
// replayed frame shows that iteration's row in the statistics and the chart, and the routes
// received at or before it. The result (or the error) is shown once every iteration before it
// has been.

// the most iterations (and routes) waiting for the display; beyond, the oldest are shown at once
const MAX_WAITING = 20000, MAX_WAITING_ROUTES = 600;
let source = null;

function resetDisplay() {
  stopDisplay();
  Object.assign(state, { result: null, live: null, history: [], queue: [], head: 0, final: null,
    compared: [], shown: null, steps: 0, total: null, paused: false, routesWaiting: 0,
    flight: null }); // a new run, comparison, flight or scenario replaces what was shown
  $("pause").textContent = "Pause";
  showLegend(null);
  hooks.reset.forEach((h) => h());
  setStats({ iteration: "-", length: "-", turn: "-", steps: "-", time: "-", status: "-", trajectory: "-" });
  if (state.scenario) chart();
}

async function startRun() {
  resetDisplay();
  $("parameter-error").textContent = "";
  setStats({ status: "starting", trajectory: "-" });
  let run;
  try {
    run = await call("POST", "/api/runs", {
      scenario: state.scenario, planner: $("planner").value,
      seed: Number($("seed").value || 0), parameters: parameters(), trajectory: $("trajectory").checked,
    });
  } catch (e) {
    $("parameter-error").textContent = e.message;
    setStats({ status: "refused" });
    return;
  }
  state.run = run.id;
  $("run").disabled = true; $("stop").disabled = false; $("pause").disabled = false;
  setStats({ status: run.status + (run.ahead ? ` (${run.ahead} ahead)` : "") });
  source = new EventSource(`/api/runs/${run.id}/events`);
  source.addEventListener("status", (m) => { const d = JSON.parse(m.data); setStats({ status: d.status + (d.ahead ? ` (${d.ahead} ahead)` : "") }); });
  source.addEventListener("iteration", (m) => receive(JSON.parse(m.data)));
  source.addEventListener("result", (m) => { state.final = { result: JSON.parse(m.data) }; streamEnded(); });
  source.addEventListener("error", (m) => {
    if (m.data) state.final = { error: JSON.parse(m.data).message };
    else if (source.readyState === EventSource.CLOSED && !state.final) state.final = { error: "the stream was cut" };
    streamEnded();
  });
  display();
}

// an `iteration` event: its rows join the queue, its routes go with the last of them
function receive(f) {
  const { history, ...routes } = f;
  state.total = f.total;
  if (routes.pheromone) routes.pheromone.levels = Uint8Array.from(routes.pheromone.levels);
  const rows = history.length ? history : [null];
  rows.forEach((row, i) => state.queue.push(i === rows.length - 1 ? { row, routes } : { row }));
  state.routesWaiting++;
  while (waiting() > MAX_WAITING || state.routesWaiting > MAX_WAITING_ROUTES) advance();
}

// the iterations waiting: state.queue from state.head on (a shift would move them all)
const waiting = () => state.queue.length - state.head;
state.waiting = waiting;

// show the next iteration waiting (its row; its routes, if it has them)
function advance() {
  if (!waiting()) return false;
  const e = state.queue[state.head++];
  if (state.head > 4096 && 2 * state.head > state.queue.length) { state.queue = state.queue.slice(state.head); state.head = 0; }
  if (e.row) {
    // a loop, not push(...rows); past MAX_HISTORY rows every other row is dropped, so a run
    // of a million iterations stays small
    state.history.push(e.row);
    if (state.history.length > MAX_HISTORY) state.history = state.history.filter((_, i) => i % 2 === 0);
    state.shown = e.row; state.steps += e.row.steps;
  }
  if (e.routes) {
    state.routesWaiting--;
    const keep = state.live && state.live.pheromone;
    state.live = e.routes;
    if (!e.routes.pheromone) e.routes.pheromone = keep;
  }
  return true;
}

let timer = null;
function display() {
  timer = null;
  const rate = Number($("speed").value), live = rate >= 60;
  if (!state.paused) {
    let moved = false;
    if (live) while (advance()) moved = true;
    else moved = advance();
    if (moved) showIteration();
    else if (state.final) { showFinal(); return; }
  }
  showWaiting();
  timer = setTimeout(display, live ? 30 : 1000 / rate);
}

// the Step button: one iteration (or, when none waits, the result), the display paused
function step() {
  if (!state.paused) togglePause();
  if (advance()) showIteration();
  else if (state.final) showFinal();
  showWaiting();
}

function togglePause() {
  state.paused = !state.paused;
  $("pause").textContent = state.paused ? "Resume" : "Pause";
  $("step").disabled = !state.paused;
}

function showWaiting() {
  const n = waiting();
  $("waiting").textContent = n ? `${n.toLocaleString()} iteration${n === 1 ? "" : "s"} waiting` + (state.paused ? ", paused" : "") : state.paused ? "paused" : "";
}

function stopDisplay() {
  if (timer) clearTimeout(timer);
  timer = null;
  if (source) source.close();
  $("pause").disabled = true; $("step").disabled = true;
}

// the stream has ended (the planner is done): Run again; the display goes on replaying
function streamEnded() {
  source.close();
  $("run").disabled = false; $("stop").disabled = true;
  state.run = null;
  if (waiting()) setStats({ status: "replaying (the planner is done)" });
}

function showFinal() {
  const f = state.final;
  state.queue = []; state.head = 0;
  $("pause").disabled = true; $("step").disabled = true; $("waiting").textContent = "";
  if (f.error) { $("parameter-error").textContent = f.error; setStats({ status: "error" }); return; }
  state.result = f.result;
  const r = f.result;
  if (r.fleet) { // a fleet's result: fleet.js shows its figures
    draw(); chart(); fillExports();
    hooks.result.forEach((h) => h(r));
    return;
  }
  setStats({
    iteration: r.iterations == null ? "-" : r.iterations,
    length: r.length_km == null ? "no route" : r.length_km.toFixed(2) + " km",
    turn: r.max_turn_deg == null ? "-" : r.max_turn_deg.toFixed(1) + " deg",
    steps: r.steps_total == null ? "-" : r.steps_total.toLocaleString(),
    time: r.elapsed_ms.toFixed(1) + " ms",
    status: (r.feasible ? "feasible" : "NOT feasible") + (r.termination ? ", " + r.termination : ""),
    trajectory: r.trajectory ? `${r.trajectory_length_km.toFixed(2)} km (${r.trajectory.source})` +
      (r.bound_length_km == null ? "" : `, bound ${r.bound_length_km.toFixed(2)} km`) +
      (r.trajectory.clear ? "" : ", NOT clear: fly the route (see the result's warnings)") : "-",
  });
  if (r.warnings && r.warnings.length) say("warning: " + r.warnings.join("; "));
  if (r.per_iteration && r.per_iteration.length) state.history = r.per_iteration;
  draw(); chart(); fillExports();
  hooks.result.forEach((h) => h(r));
}

function showIteration() {
  const row = state.shown, live = state.live, km = state.scenario.map.cell_km;
  setStats({
    iteration: row ? row.iteration + (state.total ? ` / ${state.total}` : "") : "-",
    length: row && row.best_so_far_cells != null ? (row.best_so_far_cells * km).toFixed(2) + " km" : "-",
    turn: live && live.best_route ? maxTurn(live.best_route).toFixed(1) + " deg" : "-",
    steps: state.steps.toLocaleString(),
    status: state.run ? "running" : "replaying (the planner is done)",
  });
  draw(); chart();
}

function maxTurn(route) {
  let m = 0;
  for (let i = 2; i < route.length; i++) {
    const a = Math.atan2(route[i - 1][1] - route[i - 2][1], route[i - 1][0] - route[i - 2][0]);
    const b = Math.atan2(route[i][1] - route[i - 1][1], route[i][0] - route[i - 1][0]);
    let d = Math.abs(b - a) * 180 / Math.PI;
    if (d > 180) d = 360 - d;
    m = Math.max(m, d);
  }
  return m;
}

async function stopRun() {
  if (!state.run) return;
  $("stop").disabled = true;
  setStats({ status: "stopping" });
  try { await call("DELETE", `/api/runs/${state.run}`); } catch (e) { say(e.message); }
}

const started = { t: 0 };
function setStats(s) {
  if (s.status === "starting") started.t = performance.now();
  for (const [k, v] of Object.entries(s)) $("s-" + k).textContent = v;
  if (s.time === undefined && started.t && state.run) $("s-time").textContent = ((performance.now() - started.t) / 1000).toFixed(1) + " s";
}

// the convergence chart: best and mean route length per iteration (the paper's Figure 3)
function chart() {
  const c = $("chart"), g = c.getContext("2d"), h = state.history;
  g.clearRect(0, 0, c.width, c.height);
  const km = state.scenario.map.cell_km;
  const vals = h.flatMap((r) => [r.best_length_cells, r.mean_length_cells]).filter((v) => v != null);
  if (!vals.length) return;
  // min and max by a loop: Math.min(...vals) overflows the call stack on long runs
  let lo = Infinity, hi = -Infinity;
  for (const v of vals) { if (v < lo) lo = v; if (v > hi) hi = v; }
  lo *= km; hi *= km;
  const n = h.length;
  const X = (i) => 30 + (i / Math.max(1, n - 1)) * (c.width - 36);
  const Y = (v) => c.height - 18 - ((v * km - lo) / Math.max(1e-9, hi - lo)) * (c.height - 30);
  const series = (key, colour) => {
    g.beginPath(); let on = false;
    h.forEach((r, i) => { const v = r[key]; if (v == null) { on = false; return; } on ? g.lineTo(X(i), Y(v)) : g.moveTo(X(i), Y(v)); on = true; });
    g.strokeStyle = colour; g.lineWidth = 1.5; g.stroke();
  };
  series("mean_length_cells", "#90a4ae");
  series("best_length_cells", "#1565c0");
  series("best_so_far_cells", "#2e7d32");
  g.font = "10px system-ui"; g.textAlign = "left";
  g.fillStyle = "#444"; g.fillText(lo.toFixed(0) + " km", 2, c.height - 20);
  g.textAlign = "right"; g.fillText(`iteration ${h[n - 1].iteration ?? n}`, c.width - 4, c.height - 4);
  g.textAlign = "left";
  // the header: the top of the scale, then the key, each placed after the one before it
  const header = [[hi.toFixed(0) + " km", "#444"], ["best", "#1565c0"], ["mean", "#90a4ae"], ["best so far", "#2e7d32"]];
  let x = 2;
  state.chartHeader = header.map(([text, colour]) => {
    g.fillStyle = colour; g.fillText(text, x, 12);
    const box = { text, x, width: g.measureText(text).width };
    x += box.width + 10;
    return box;
  });
}
