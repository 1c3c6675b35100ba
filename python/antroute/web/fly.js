// antroute serve: Fly. The server flies the route in simulation (`antroute fly`, POST /api/fly)
// and the page animates the UAV along the flown path; in fly mode a click drops a pop-up radar
// where it lands, appearing at the distance the UAV has flown, and the flight is flown again
// with it: the replan (route before, dashed; after, orange) and its time are shown.
"use strict";

// the flight animates in this many seconds, whatever its length
const FLIGHT_SECONDS = 12;
const FLOWN = "rgb(13, 71, 161)", REPLANNED = "rgb(255, 111, 0)";

// {out (the JSON of `antroute fly --json`), popUps, km (flown so far, shown), cum (km at each
// flown waypoint), waiting (a replan is asked for), last (animation clock)}
state.flight = null;

async function flyRequest(popUps) {
  return call("POST", "/api/fly", {
    scenario: state.scenario, planner: $("fly-planner").value,
    seed: Number($("seed").value || 0), pop_ups: popUps,
  });
}

function flownKm(out) {
  const km = state.scenario.map.cell_km, w = out.flight.flown_waypoints, cum = [0];
  for (let i = 1; i < w.length; i++) cum.push(cum[i - 1] + Math.hypot(w[i][0] - w[i - 1][0], w[i][1] - w[i - 1][1]) * km);
  return cum;
}

async function startFlight() {
  resetDisplay();
  say("");
  $("fly-error").textContent = "";
  $("fly").disabled = true;
  state.flight = null; fillExports();
  setMode("fly");
  try {
    const out = await flyRequest([]);
    state.flight = { out, popUps: [], km: 0, cum: flownKm(out), waiting: false, last: null };
    showFlight(); fillExports();
    showLegend([
      { name: "flown", colour: FLOWN }, { name: "planned before take-off", colour: "#b0bec5" },
      { name: "pop-up radar", colour: "#d32f2f" }, { name: "route before a replan (dashed)", colour: "#37474f" },
      { name: "replanned", colour: REPLANNED },
    ]);
    requestAnimationFrame(animate);
  } catch (e) {
    $("fly-error").textContent = e.message;
  }
  $("fly").disabled = false;
}

function animate(now) {
  const f = state.flight;
  if (!f) return;
  const total = f.cum[f.cum.length - 1];
  if (f.last !== null && !f.waiting) f.km = Math.min(total, f.km + ((now - f.last) / 1000) * (f.out.flight.planned_length_km / FLIGHT_SECONDS));
  f.last = now;
  draw();
  $("fly-status").textContent = `${f.km.toFixed(1)} of ${total.toFixed(1)} km flown` +
    (f.waiting ? ", replanning" : f.km >= total ? `, ${f.out.flight.status}, ${f.out.flight.feasible ? "feasible" : "NOT feasible"}` : "");
  if (f.km < total || f.waiting) requestAnimationFrame(animate);
}

// where the UAV is after km flown along the flown path (cells)
function uavAt(f, km) {
  const w = f.out.flight.flown_waypoints, cum = f.cum;
  let k = 1;
  while (k < cum.length - 1 && cum[k] < km) k++;
  const t = cum[k] > cum[k - 1] ? Math.min(1, (km - cum[k - 1]) / (cum[k] - cum[k - 1])) : 1;
  return [w[k - 1][0] + t * (w[k][0] - w[k - 1][0]), w[k - 1][1] + t * (w[k][1] - w[k - 1][1])];
}
state.uavAt = () => state.flight && uavAt(state.flight, state.flight.km);

// a click in fly mode: a radar pops up there, now
hooks.modes.fly = async (x, y) => {
  const f = state.flight;
  if (!f) { say("press Fly first: a pop-up appears while the UAV flies"); return; }
  if (f.waiting) return;
  if (f.km >= f.cum[f.cum.length - 1]) { say("the UAV has landed: press Fly to fly again"); return; }
  const popUp = { at_km: Math.round(f.km * 1000) / 1000, center: [round(x), round(y)], radius: Number($("fly-radius").value) };
  f.waiting = true;
  $("fly-error").textContent = "";
  try {
    const out = await flyRequest([...f.popUps, popUp]);
    f.popUps.push(popUp);
    f.out = out; f.cum = flownKm(out);
    showFlight(); fillExports();
  } catch (e) {
    $("fly-error").textContent = e.message;
  }
  f.waiting = false;
};

// an edit of the scenario ends the flight shown (it flew the scenario before the edit)
hooks.changed.push(() => { if (state.flight) { state.flight = null; fillExports(); } });

hooks.over.push(() => {
  const f = state.flight;
  if (!f || state.mode !== "fly") return;
  line(f.out.planned_waypoints, "#b0bec5", 1.2);
  f.out.flight.events.forEach((e) => {
    if (e.kind !== "radar" || e.known_at_km == null || f.km < e.known_at_km) return;
    const r = e.event.radar, [cx, cy] = toCanvas(r.center[0], r.center[1]);
    ctx.beginPath(); ctx.arc(cx, cy, r.radius * frame().scale, 0, 2 * Math.PI);
    ctx.fillStyle = "rgba(211, 47, 47, 0.35)"; ctx.fill(); ctx.strokeStyle = "#b71c1c"; ctx.lineWidth = 1.5; ctx.stroke();
    ctx.setLineDash([5, 4]); line(e.route_before, "#37474f", 1.5); ctx.setLineDash([]);
    line(e.route_after, REPLANNED, 2.2);
  });
  // the flown path so far, and the UAV
  const w = f.out.flight.flown_waypoints, flown = [w[0]];
  for (let i = 1; i < w.length && f.cum[i] <= f.km; i++) flown.push(w[i]);
  const here = uavAt(f, f.km);
  flown.push(here);
  line(flown, FLOWN, 3);
  const [px, py] = toCanvas(here[0], here[1]);
  ctx.beginPath(); ctx.arc(px, py, 6, 0, 2 * Math.PI); ctx.fillStyle = FLOWN; ctx.fill();
  ctx.strokeStyle = "#fff"; ctx.lineWidth = 2; ctx.stroke();
});

function showFlight() {
  const r = state.flight.out.flight;
  const f = (x, d) => (x == null ? "-" : x.toFixed(d));
  $("fly-events").tBodies[0].innerHTML = r.events.map((e) =>
    `<tr><td>${e.index}</td><td>${f(e.at_km, 1)}</td><td>${e.status}</td><td>${f(e.replan_ms, 2)}</td>` +
    `<td>${f(e.before_km, 1)}</td><td>${f(e.after_km, 1)}</td></tr>`).join("");
}

function setMode(mode) {
  state.mode = mode; state.zone = null;
  document.querySelectorAll("#tools [data-mode]").forEach((o) => o.classList.toggle("on", o.dataset.mode === mode));
  draw();
}

$("fly").onclick = startFlight;
