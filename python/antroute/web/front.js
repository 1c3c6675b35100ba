// antroute serve: the exact front of route length against detection (POST /api/pareto, as
// `antroute pareto`). The server computes every route of the front; this page only draws it
// (length x detection, the knee and the paper's forbid-mode route marked) and lets a budget
// slider pick the front's route that budget selects (antroute.budget_point's rule), drawn on
// the map with its figures. In risk mode (threat.mode = "risk") the front is the scenario's own
// problem and follows every edit; on any flat scenario the Front button asks for it.
"use strict";

const FRONT_ROUTE = "#6a1b9a", FRONT_LINE = "#546e7a", KNEE = "#ef6c00", FORBID = "#c62828";

// {report (the server's JSON), budget (the slider's), by ("length" or "detection"), index (the
// route the budget selects, or null)}; null when no front is shown
state.front = null;

const isRisk = () => !!(state.scenario && state.scenario.threat && state.scenario.threat.mode === "risk");

let frontAsked = 0, frontTimer = null;
async function computeFront() {
  const mine = ++frontAsked;
  $("front-error").textContent = "";
  $("front-status").textContent = "computing the front";
  $("front").disabled = true;
  try {
    const report = await call("POST", "/api/pareto", {
      scenario: state.scenario, planner: $("front-planner").value, seed: 0,
    });
    if (mine !== frontAsked) return;
    showFront(report);
  } catch (e) {
    if (mine !== frontAsked) return;
    clearFront();
    $("front-error").textContent = e.message;
  } finally {
    if (mine === frontAsked) $("front").disabled = false;
  }
}

// a front again after an edit keeps the budget chosen (the knee's, on a first front)
function showFront(report) {
  const front = report.front, n = front.length, kept = state.front;
  state.front = { report, index: null };
  $("front-status").textContent = report.planner === "aco"
    ? `${n} route${n === 1 ? "" : "s"} on the colonies' front (${report.colonies} colonies), hypervolume ${(100 * report.hypervolume_ratio).toFixed(2)} % of the exact front's, ${report.elapsed_ms.toFixed(0)} ms`
    : `${n} route${n === 1 ? "" : "s"} on the exact front, ${report.labels} labels, ${report.elapsed_ms.toFixed(0)} ms`;
  const f = report.forbid_route;
  $("front-forbid").textContent = f ? `the paper's route (radar areas forbidden): ${f.length_km.toFixed(2)} km, detection ${f.detection.toFixed(4)}`
    : "no route keeps out of every radar area";
  $("front-chart").hidden = n === 0;
  $("front-budget").disabled = n === 0;
  $("front-use").disabled = n === 0;
  if (n === 0) { $("front-point").textContent = "no route"; draw(); return; }
  if (kept && kept.budget != null && kept.by === $("front-by").value) placeAt(kept.budget);
  else setSlider(report.knee != null ? report.knee : 0);
}

function clearFront() {
  state.front = null;
  $("front-status").textContent = "";
  $("front-forbid").textContent = "";
  $("front-point").textContent = "";
  $("front-budget-shown").textContent = "-";
  $("front-chart").hidden = true;
  $("front-budget").disabled = true;
  $("front-use").disabled = true;
  draw();
}

// the slider's range is the front's: lengths from its shortest to its longest route, or
// detection probabilities from its least to its most detected, in SLIDER_STEPS steps (a range
// input's value is a number only to 15 digits: the budget is kept here, exact at both ends)
const SLIDER_STEPS = 10000;

function sliderRange() {
  const front = state.front.report.front, n = front.length, byLength = $("front-by").value === "length";
  return byLength ? [front[0].length_km, front[n - 1].length_km] : [front[n - 1].detection, front[0].detection];
}

// the slider placed at route k's figure, the budget that figure
function setSlider(k) {
  const p = state.front.report.front[k];
  placeAt($("front-by").value === "length" ? p.length_km : p.detection);
}

function placeAt(budget) {
  const [lo, hi] = sliderRange();
  const at = hi > lo ? Math.round(((budget - lo) / (hi - lo)) * SLIDER_STEPS) : 0;
  $("front-budget").value = String(Math.min(SLIDER_STEPS, Math.max(0, at)));
  select(budget);
}

function sliderMoved() {
  const [lo, hi] = sliderRange(), at = Number($("front-budget").value);
  select(at <= 0 ? lo : at >= SLIDER_STEPS ? hi : lo + ((hi - lo) * at) / SLIDER_STEPS);
}

// the route a budget selects: the least detected within the length budget, or the shortest
// within the detection budget (the front is ordered shortest first, most detected first)
function budgetPoint(front, byLength, budget) {
  if (byLength) {
    let k = -1;
    front.forEach((p, i) => { if (p.length_km <= budget) k = i; });
    return k < 0 ? null : k;
  }
  const k = front.findIndex((p) => p.detection <= budget);
  return k < 0 ? null : k;
}

function select(budget) {
  const front = state.front.report.front, byLength = $("front-by").value === "length";
  const k = budgetPoint(front, byLength, budget);
  Object.assign(state.front, { index: k, budget, by: byLength ? "length" : "detection" });
  $("front-budget-shown").textContent = byLength ? `at most ${budget.toFixed(2)} km` : `at most ${budget.toFixed(4)}`;
  if (k === null) {
    $("front-point").textContent = "no route of the front keeps this budget";
  } else {
    const p = front[k], knee = state.front.report.knee === k ? " (the knee)" : "";
    $("front-point").textContent = `route ${k + 1} of ${front.length}${knee}: ${p.length_km.toFixed(2)} km, detection ${p.detection.toFixed(4)}, exposure ${p.exposure.toFixed(3)}`;
  }
  chartFront(); draw();
}

// ---- the chart: length x detection -------------------------------------------------------------
function chartFront() {
  const c = $("front-chart"), g = c.getContext("2d"), report = state.front && state.front.report;
  g.clearRect(0, 0, c.width, c.height);
  if (!report || !report.front.length) return;
  const front = report.front, forbid = report.forbid_route;
  const L = 46, R = 10, T = 10, B = 30, w = c.width - L - R, h = c.height - T - B;
  // loops, not Math.min(...xs): a front of many routes would overflow the call's arguments
  let x0 = forbid ? forbid.length_km : Infinity, x1 = forbid ? forbid.length_km : -Infinity;
  let top = forbid ? forbid.detection : 0;
  front.forEach((p) => { x0 = Math.min(x0, p.length_km); x1 = Math.max(x1, p.length_km); top = Math.max(top, p.detection); });
  top = top * 1.05 || 1;
  const span = x1 - x0 || 1;
  const X = (km) => L + ((km - x0) / span) * w, Y = (d) => T + h - (d / top) * h;
  g.strokeStyle = "#999"; g.lineWidth = 1; g.strokeRect(L, T, w, h);
  g.fillStyle = "#555"; g.font = "10px system-ui"; g.textAlign = "center";
  for (let i = 0; i <= 4; i++) {
    const km = x0 + (span * i) / 4;
    g.fillText(km.toFixed(0), X(km), T + h + 12);
  }
  g.fillText("route length km", L + w / 2, T + h + 25);
  g.textAlign = "right";
  for (let i = 0; i <= 4; i++) {
    const d = (top * i) / 4;
    g.fillText(d.toFixed(2), L - 4, Y(d) + 3);
  }
  g.save(); g.translate(10, T + h / 2); g.rotate(-Math.PI / 2); g.textAlign = "center";
  g.fillText("detection probability", 0, 0); g.restore();
  // the front as steps: each route's detection holds until the next, longer one
  g.beginPath();
  front.forEach((p, i) => {
    if (i === 0) g.moveTo(X(p.length_km), Y(p.detection));
    else { g.lineTo(X(p.length_km), Y(front[i - 1].detection)); g.lineTo(X(p.length_km), Y(p.detection)); }
  });
  g.strokeStyle = FRONT_LINE; g.lineWidth = 1.2; g.stroke();
  g.fillStyle = FRONT_LINE;
  front.forEach((p) => g.fillRect(X(p.length_km) - 1, Y(p.detection) - 1, 2, 2));
  const ring = (p, colour, r) => {
    g.beginPath(); g.arc(X(p.length_km), Y(p.detection), r, 0, 2 * Math.PI);
    g.strokeStyle = colour; g.lineWidth = 2; g.stroke();
  };
  if (report.knee != null) ring(front[report.knee], KNEE, 5);
  if (forbid) { g.fillStyle = FORBID; g.fillRect(X(forbid.length_km) - 4, Y(forbid.detection) - 4, 8, 8); }
  const k = state.front.index;
  if (k !== null) {
    const p = front[k];
    g.beginPath(); g.arc(X(p.length_km), Y(p.detection), 5, 0, 2 * Math.PI);
    g.fillStyle = FRONT_ROUTE; g.fill();
  }
}

// the budget as the scenario's (risk mode, threat.max_length_km or threat.max_detection), with
// `optimal` chosen to plan it: Run then plans the route the slider shows (the core's own rule)
function useBudget() {
  const f = state.front;
  if (!f || f.budget == null) return;
  edit((s) => {
    s.threat = s.threat || {};
    ["max_length_km", "max_length_factor", "max_detection"].forEach((k) => delete s.threat[k]);
    s.threat.mode = "risk";
    s.threat[f.by === "length" ? "max_length_km" : "max_detection"] = f.budget;
  });
  $("planner").value = "optimal";
  fillParameters();
}

// ---- the page's hooks --------------------------------------------------------------------------
// the route selected, drawn over the map's routes
hooks.over.push(() => {
  const f = state.front;
  if (f && f.index !== null) line(f.report.front[f.index].waypoints, FRONT_ROUTE, 3);
});

// an edit changes the problem: in risk mode, or with a front shown, the front is asked again
hooks.changed.push((s) => {
  $("threat-mode").value = s.threat && s.threat.mode === "risk" ? "risk" : "forbid";
  if (!isRisk() && !state.front) return;
  clearTimeout(frontTimer);
  frontTimer = setTimeout(computeFront, 250);
});
// a new scenario, run, comparison or flight replaces what was shown
hooks.reset.push(() => { frontAsked++; clearTimeout(frontTimer); clearFront(); });

$("front").onclick = computeFront;
$("front-planner").onchange = () => state.front && computeFront();
$("front-use").onclick = useBudget;
$("front-budget").oninput = sliderMoved;
$("front-by").onchange = () => state.front && state.front.report.front.length && setSlider(state.front.index || 0);
