// antroute serve: Fly. The server flies the route in simulation (`antroute fly`, POST /api/fly)
// and the page animates the UAV along the flown path; in fly mode a click drops a pop-up radar
// where it lands, appearing at the distance the UAV has flown, and the flight is flown again
// with it: the replan (route before, dashed; after, orange) and its time are shown. A fleet
// (the scenario has [[member]]s) flies in time: every member along its flown path at its
// times, each in its colour; a click drops a pop-up at the moment shown (`at_s`), and the
// fleet is flown again with it, the members it touched replanned (fleet.js's colours).
"use strict";

// the flight animates in this many seconds, whatever its length
const FLIGHT_SECONDS = 12;
const FLOWN = "rgb(13, 71, 161)", REPLANNED = "rgb(255, 111, 0)";

// {out (the JSON of `antroute fly --json`), popUps, km (flown so far, shown), cum (km at each
// flown waypoint), waiting (a replan is asked for), last (animation clock)}
state.flight = null;

const isFleet = () => !!(state.scenario && state.scenario.member && state.scenario.member.length);

// the replanners offered: one UAV's (aco, optimal), or for a fleet the fleet planners of the
// server's catalogue (the plan before take-off; replans are prioritised)
function fillFlyPlanners() {
  const sel = $("fly-planner"), fleet = isFleet();
  const names = fleet ? (state.planners || []).filter((p) => p.fleet).map((p) => p.name) : ["aco", "optimal"];
  if ([...sel.options].map((o) => o.value).join() === names.join()) return;
  const keep = sel.value;
  sel.innerHTML = names.map((n) => `<option>${n}</option>`).join("");
  if (names.includes(keep)) sel.value = keep;
  $("fly-at").textContent = fleet ? "at s" : "at km";
}
hooks.changed.push(fillFlyPlanners);

async function flyRequest(popUps) {
  fillFlyPlanners();
  return call("POST", "/api/fly", {
    scenario: state.scenario, planner: $("fly-planner").value,
    seed: Number($("seed").value || 0), pop_ups: popUps,
  });
}

// ---- a fleet's flight: each member at its time ------------------------------------------------
// the time the last member arrives on its flown path, s
const fleetEnd = (out) => Math.max(...out.members.map((m) => (m.time_s.length ? m.time_s[m.time_s.length - 1] : 0)));

// where member m is at t s from the fleet's start: its start before it leaves, its target
// after it arrives, else on the flown leg it is on, linearly in time
function memberAt(m, t) {
  const w = m.flown_waypoints, ts = m.time_s;
  if (!w.length) return null;
  if (t <= ts[0]) return w[0];
  let k = 1;
  while (k < ts.length - 1 && ts[k] < t) k++;
  const u = ts[k] > ts[k - 1] ? Math.min(1, (t - ts[k - 1]) / (ts[k] - ts[k - 1])) : 1;
  return [w[k - 1][0] + u * (w[k][0] - w[k - 1][0]), w[k - 1][1] + u * (w[k][1] - w[k - 1][1])];
}
state.memberAt = (name) => {
  const f = state.flight;
  const m = f && f.fleet && f.out.members.find((x) => x.name === name);
  return m ? memberAt(m, f.t) : null;
};

function fleetStatus(f) {
  const r = f.out.fleet, sep = r.min_separation_km == null ? "" : `, least separation ${r.min_separation_km.toFixed(2)} km`;
  return `${f.t.toFixed(1)} of ${f.end.toFixed(1)} s flown` +
    (f.waiting ? ", replanning" : f.t >= f.end ? `, ${r.status}, ${r.feasible ? "feasible" : "NOT feasible"}${sep}` : "");
}

function showFleetFlight() {
  const out = state.flight.out, f = (x, d) => (x == null ? "-" : x.toFixed(d));
  $("fly-events").tBodies[0].innerHTML = out.fleet.events.map((e) => {
    // the replans this event made, one a member it touched
    const ms = out.members.flatMap((m) => m.events.filter((x) => x.index === e.index && x.replan_ms != null).map((x) => x.replan_ms));
    const status = e.known_at_s == null ? "not reached" : e.replanned.length ? `replanned ${e.replanned.join(", ")}` : "touched none";
    return `<tr><td>${e.index}</td><td>${f(e.event.at_s, 1)}</td><td>${status}${e.unseparated.length ? `; unseparated ${e.unseparated.join(", ")}` : ""}</td>` +
      `<td>${ms.length ? f(Math.max(...ms), 2) : "-"}</td><td>-</td><td>-</td></tr>`;
  }).join("");
}

hooks.over.push(() => {
  const f = state.flight;
  if (!f || !f.fleet || state.mode !== "fly") return;
  f.out.fleet.events.forEach((e) => {
    if (e.known_at_s == null || f.t < e.known_at_s || !e.event.radar) return;
    const r = e.event.radar, [cx, cy] = toCanvas(r.center[0], r.center[1]);
    ctx.beginPath(); ctx.arc(cx, cy, r.radius * frame().scale, 0, 2 * Math.PI);
    ctx.fillStyle = "rgba(211, 47, 47, 0.35)"; ctx.fill(); ctx.strokeStyle = "#b71c1c"; ctx.lineWidth = 1.5; ctx.stroke();
  });
  f.out.members.forEach((m, i) => {
    const colour = state.memberColour(i), w = m.flown_waypoints, here = memberAt(m, f.t);
    if (!here) return;
    // the route it flies (its flown path, thin), what it has flown so far (thick), and it
    line(w, colour, 1);
    const flown = [w[0]];
    for (let k = 1; k < w.length && m.time_s[k] <= f.t; k++) flown.push(w[k]);
    flown.push(here);
    line(flown, colour, 3);
    const [px, py] = toCanvas(here[0], here[1]);
    ctx.beginPath(); ctx.arc(px, py, 6, 0, 2 * Math.PI); ctx.fillStyle = colour; ctx.fill();
    ctx.strokeStyle = "#fff"; ctx.lineWidth = 2; ctx.stroke();
  });
});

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
    if (out.fleet) {
      state.flight = { fleet: true, out, popUps: [], t: 0, end: fleetEnd(out), waiting: false, last: null };
      showFleetFlight(); fillExports();
      showLegend([...out.members.map((m, i) => ({ name: m.name, colour: state.memberColour(i) })),
        { name: "pop-up radar", colour: "#d32f2f" }]);
      requestAnimationFrame(animateFleet);
      $("fly").disabled = false;
      return;
    }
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

function animateFleet(now) {
  const f = state.flight;
  if (!f || !f.fleet) return;
  if (f.last !== null && !f.waiting) f.t = Math.min(f.end, f.t + ((now - f.last) / 1000) * (f.end / FLIGHT_SECONDS));
  f.last = now;
  draw();
  $("fly-status").textContent = fleetStatus(f);
  if (f.t < f.end || f.waiting) requestAnimationFrame(animateFleet);
}

// where the UAV is after km flown along the flown path (cells)
function uavAt(f, km) {
  const w = f.out.flight.flown_waypoints, cum = f.cum;
  let k = 1;
  while (k < cum.length - 1 && cum[k] < km) k++;
  const t = cum[k] > cum[k - 1] ? Math.min(1, (km - cum[k - 1]) / (cum[k] - cum[k - 1])) : 1;
  return [w[k - 1][0] + t * (w[k][0] - w[k - 1][0]), w[k - 1][1] + t * (w[k][1] - w[k - 1][1])];
}
state.uavAt = () => state.flight && !state.flight.fleet && uavAt(state.flight, state.flight.km);

// a click in fly mode: a radar pops up there, now
hooks.modes.fly = async (x, y) => {
  const f = state.flight;
  if (!f) { say("press Fly first: a pop-up appears while the UAV flies"); return; }
  if (f.waiting) return;
  if (f.fleet) { fleetPopUp(f, x, y); return; }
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

// a click while the fleet flies: a radar pops up there at the moment shown, and the fleet is
// flown again with it from its start (the same flight up to then: the flight is deterministic)
async function fleetPopUp(f, x, y) {
  if (f.t >= f.end) { say("the fleet has landed: press Fly to fly again"); return; }
  const popUp = { at_s: Math.round(f.t * 1000) / 1000, center: [round(x), round(y)], radius: Number($("fly-radius").value) };
  f.waiting = true;
  $("fly-error").textContent = "";
  try {
    const out = await flyRequest([...f.popUps, popUp]);
    f.popUps.push(popUp);
    f.out = out; f.end = fleetEnd(out);
    showFleetFlight(); fillExports();
  } catch (e) {
    $("fly-error").textContent = e.message;
  }
  f.waiting = false; // the animation, kept running while it waited, goes on
}

// an edit of the scenario ends the flight shown (it flew the scenario before the edit)
hooks.changed.push(() => { if (state.flight) { state.flight = null; fillExports(); } });

hooks.over.push(() => {
  const f = state.flight;
  if (!f || f.fleet || state.mode !== "fly") return;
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
