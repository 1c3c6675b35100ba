// antroute serve: terrain. For a scenario with [terrain], the server's hillshade (the CLI
// figure's, antroute.plot_terrain) under the map, and after a plan the route's vertical profile
// (terrain, the route's altitude, each radar's masking altitude) in a panel below the chart.
"use strict";

// the colours of the profile's terrain and route
const TERRAIN_FILL = "rgb(210, 180, 140)";
const PROFILE_ROUTE = "rgb(21, 101, 192)";

state.terrain = null; // {key, image, loaded, min_m, max_m} of the scenario on the map
state.profile = null; // the last result's profile, as POST /api/terrain gives it

// the hillshade depends on the map and the terrain only: dragging a radar does not refetch it
const terrainKey = (s) => JSON.stringify([s.map, s.terrain]);

hooks.changed.push(async (s) => {
  if (!s.terrain) { state.terrain = null; state.profile = null; showProfile(); return; }
  const key = terrainKey(s);
  if (state.terrain && state.terrain.key === key) return;
  state.terrain = { key, loaded: false };
  try {
    const t = await call("POST", "/api/terrain", { scenario: s });
    if (!state.terrain || state.terrain.key !== key) return; // edited again meanwhile
    const image = new Image();
    image.onload = () => { if (state.terrain && state.terrain.key === key) { state.terrain.loaded = true; draw(); } };
    Object.assign(state.terrain, { image, min_m: t.hillshade.min_m, max_m: t.hillshade.max_m });
    image.src = t.hillshade.png; // a data: URL, nothing fetched
  } catch (e) {
    // the colours of the profile's terrain and route
const TERRAIN_FILL = "rgb(210, 180, 140)";
const PROFILE_ROUTE = "rgb(21, 101, 192)";

state.terrain = null; // the scenario is invalid: its message shows beside its field
  }
});

hooks.under.push((ax, ay, bx, by) => {
  const t = state.terrain;
  if (!t || !t.loaded) return;
  ctx.imageSmoothingEnabled = true;
  ctx.drawImage(t.image, ax, ay, bx - ax, by - ay);
});

hooks.result.push(async (r) => {
  state.profile = null; showProfile();
  if (!r.scenario_definition || !r.scenario_definition.terrain || r.status !== "found") return;
  try {
    const t = await call("POST", "/api/terrain", { scenario: r.scenario_definition, hillshade: false, result: r });
    if (state.result !== r) return;
    state.profile = t.profile;
  } catch (e) { say(e.message); }
  showProfile();
});

function showProfile() {
  const c = $("profile");
  c.hidden = !state.profile;
  if (state.profile) drawProfile(c, state.profile);
}

const MASK_COLOURS = ["#d32f2f", "#7b1fa2", "#ef6c00", "#5d4037", "#c2185b"];

// the vertical profile: distance flown (km) across, altitude (m) up
function drawProfile(c, p) {
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const left = 44, right = 8, top = 16, bottom = 22;
  const values = [...p.terrain_m, ...(p.route_altitude_m || [])];
  p.masks_m.forEach((m) => m.altitude_m.forEach((v) => v != null && values.push(v)));
  // by loops, not Math.min(...values): a long profile would overflow the call stack
  let lo = Infinity, hi = -Infinity;
  for (const v of values) { if (v == null) continue; if (v < lo) lo = v; if (v > hi) hi = v; }
  lo -= 50; // the terrain's fill has a base under its lowest point
  const span = Math.max(1, hi - lo), end = p.distance_km[p.distance_km.length - 1] || 1;
  const X = (d) => left + (d / end) * (c.width - left - right);
  const Y = (v) => c.height - bottom - ((v - lo) / span) * (c.height - top - bottom);
  const series = (xs, ys, colour, width, dash) => {
    g.beginPath(); let on = false;
    xs.forEach((d, i) => { const v = ys[i]; if (v == null) { on = false; return; } on ? g.lineTo(X(d), Y(v)) : g.moveTo(X(d), Y(v)); on = true; });
    g.strokeStyle = colour; g.lineWidth = width; g.setLineDash(dash || []); g.stroke(); g.setLineDash([]);
  };
  // the terrain, filled
  g.beginPath(); g.moveTo(X(0), Y(lo));
  p.distance_km.forEach((d, i) => g.lineTo(X(d), Y(p.terrain_m[i])));
  g.lineTo(X(end), Y(lo)); g.closePath();
  g.fillStyle = TERRAIN_FILL; g.fill();
  p.masks_m.forEach((m) => series(p.distance_km, m.altitude_m, MASK_COLOURS[m.radar % MASK_COLOURS.length], 1, [4, 3]));
  if (p.route_distance_km) series(p.route_distance_km, p.route_altitude_m, PROFILE_ROUTE, 2);
  g.fillStyle = "#444"; g.font = "10px system-ui"; g.textAlign = "left";
  g.fillText(hi.toFixed(0) + " m", 2, top + 4); g.fillText(lo.toFixed(0) + " m", 2, c.height - bottom);
  g.textAlign = "right"; g.fillText(end.toFixed(1) + " km flown", c.width - right, c.height - 6);
  g.textAlign = "left";
  g.fillStyle = PROFILE_ROUTE; g.fillText("route", left + 4, 11);
  g.fillStyle = "#8d6e63"; g.fillText("terrain", left + 40, 11);
  g.fillStyle = MASK_COLOURS[0]; g.fillText("radar sees above (dashed)", left + 84, 11);
}
state.drawProfile = drawProfile;
