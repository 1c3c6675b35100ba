// antroute serve: a fleet. The scenario's [[member]]s on the map (each its start and target in
// its colour, with its name) and the fleet's panel (add a member by clicking its start then its
// target, rename, retype, remove it; [fleet]'s separation and arrival window): every edit goes
// through app.js's edit(), its history and the server's validation, as a radar's does. After a
// fleet's run, each member's route in its colour, the place of the least separation, and the
// fleet's figures under the map (over terrain, each member's vertical profile). Loaded after app.js and run.js, whose helpers it uses.
"use strict";

const MEMBER_COLOURS = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f", "#4e342e", "#ad1457"];
const memberColour = (i) => MEMBER_COLOURS[i % MEMBER_COLOURS.length];
state.memberColour = memberColour;
// the member's keys its row edits besides its name: its departure and two of its [uav] keys
// (its type); a blank field is the scenario's value
const MEMBER_FIELDS = [
  ["departure_s", "departure s", "s after the fleet's start (blank: 0)"],
  ["speed_kmh", "speed km/h", "its uav.speed_kmh (blank: the scenario's)"],
  ["max_load_factor", "load factor", "its uav.max_load_factor (blank: the scenario's)"],
];
// the name of the member a scenario without [[member]] is (the scenario's own UAV)
const FIRST_MEMBER = "uav";

state.fleetProfiles = {}; // each member's vertical profile shown, by its name (over terrain)
state.memberDraft = null; // the start clicked of a member being added, until its target is

const membersOf = (s) => s.member || [];
const startOf = (s, m) => m.start || s.start;
const targetOf = (s, m) => m.target || s.target;

function newMemberName(s) {
  const names = new Set(membersOf(s).map((m) => m.name));
  let k = names.size + 1;
  while (names.has(`uav-${k}`)) k++;
  return `uav-${k}`;
}

// ---- adding, moving, removing members on the map --------------------------------------------
hooks.modes.member = (x, y) => {
  const p = [Math.round(x), Math.round(y)];
  if (!state.memberDraft) {
    state.memberDraft = p;
    say("now click the new member's target");
    draw();
    return;
  }
  const start = state.memberDraft;
  state.memberDraft = null;
  say("");
  edit((s) => {
    // the first member added to one UAV's scenario: that UAV becomes the fleet's first member
    // (its start, target and [uav] the scenario's), the new one its second
    if (!membersOf(s).length) s.member = [{ name: FIRST_MEMBER }];
    s.member.push({ name: newMemberName(s), start, target: p });
  });
  state.selected = { kind: "member", index: state.scenario.member.length - 1 };
  draw(); showMembers();
};

// a member's own start or target is pressed (and dragged) before the scenario's; one that has
// none is the scenario's, moved with it
hooks.hits.push((s, near) => {
  const ms = membersOf(s);
  for (let i = ms.length - 1; i >= 0; i--) {
    for (const end of ["start", "target"]) {
      if (ms[i][end] && near(ms[i][end])) return { kind: `member-${end}`, index: i, select: { kind: "member", index: i } };
    }
  }
  return null;
});
hooks.drags["member-start"] = (s, d, x, y) => { s.member[d.index].start = [Math.round(x), Math.round(y)]; };
hooks.drags["member-target"] = (s, d, x, y) => { s.member[d.index].target = [Math.round(x), Math.round(y)]; };
hooks.remove.member = removeMember;

function removeMember(s, i) {
  if (i >= membersOf(s).length) return; // a selection an undo took away
  s.member.splice(i, 1);
  if (!s.member.length) delete s.member; // no member left: one UAV, the scenario's
}

// ---- drawing the members and a fleet's result ---------------------------------------------------
hooks.over.push(() => {
  const s = state.scenario, r = state.result;
  if (r && r.fleet) drawFleetResult(r);
  membersOf(s).forEach((m, i) => {
    const chosen = state.selected && state.selected.kind === "member" && state.selected.index === i;
    for (const [end, letter] of [["start", "S"], ["target", "T"]]) {
      const p = end === "start" ? startOf(s, m) : targetOf(s, m), [px, py] = toCanvas(p[0], p[1]);
      if (m[end]) marker(p, memberColour(i), letter);
      // a ring: the member's start or target is the scenario's (drawn over it), or it is chosen
      if (!m[end] || chosen) {
        ctx.beginPath(); ctx.arc(px, py, m[end] ? 9 : 10 + 2 * (i % 4), 0, 2 * Math.PI);
        ctx.strokeStyle = chosen ? "#000" : memberColour(i); ctx.lineWidth = 2; ctx.stroke();
      }
      if (end === "start" || m.target) {
        ctx.fillStyle = memberColour(i); ctx.font = "bold 11px system-ui"; ctx.textAlign = "left";
        ctx.fillText(m.name, px + 10, py - 8 - (m[end] ? 0 : 11 * i));
      }
    }
  });
  if (state.memberDraft) marker(state.memberDraft, "#78909c", "S");
});

function drawFleetResult(r) {
  r.members.forEach((m, i) => m.waypoints && m.waypoints.length && line(m.waypoints, memberColour(i), 3));
  const c = r.fleet.closest;
  if (!c) return;
  // the least separation: both members' places at that moment, joined, with the distance and time
  const [a, b] = c.points;
  ctx.setLineDash([3, 3]); line([a, b], "#000", 1.5); ctx.setLineDash([]);
  [a, b].forEach((p) => { const [px, py] = toCanvas(p[0], p[1]); ctx.beginPath(); ctx.arc(px, py, 5, 0, 2 * Math.PI); ctx.strokeStyle = "#000"; ctx.lineWidth = 2; ctx.stroke(); });
  const [px, py] = toCanvas((a[0] + b[0]) / 2, (a[1] + b[1]) / 2);
  ctx.fillStyle = "#000"; ctx.font = "bold 11px system-ui"; ctx.textAlign = "left";
  ctx.fillText(`${c.distance_km.toFixed(2)} km at ${c.time_s.toFixed(1)} s`, px + 8, py + 14);
}

// ---- the fleet's panel ------------------------------------------------------------------------
const esc = (text) => String(text).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);

// the members' rows, made again when the members change in number (else only their values are
// filled, by fillFields, so that a field being typed in keeps its focus)
let shownRows = -1;
function showMembers() {
  const s = state.scenario, ms = membersOf(s), uav = s.uav || {};
  const body = $("members").tBodies[0];
  if (ms.length !== shownRows) {
    shownRows = ms.length;
    body.innerHTML = ms.map((m, i) => `<tr data-member="${i}">` +
      `<td><span class="k" style="background:${memberColour(i)}"></span></td>` +
      `<td><input data-key="member.${i}.name" type="text" title="its name, unique in the fleet"></td>` +
      MEMBER_FIELDS.map(([key, , title]) => `<td><input data-key="member.${i}.${key}" type="number" step="any" title="${esc(title)}"></td>`).join("") +
      `<td><button data-remove="${i}" title="remove this member">remove</button></td></tr>`).join("");
    body.querySelectorAll("[data-key]").forEach((input) => { input.onchange = () => fieldChanged(input); });
    body.querySelectorAll("[data-remove]").forEach((b) => {
      b.onclick = () => { const i = Number(b.dataset.remove); edit((sc) => removeMember(sc, i)); state.selected = null; draw(); };
    });
  }
  // a blank field shows what the member flies with: the scenario's value
  body.querySelectorAll("tr").forEach((row) => {
    const i = Number(row.dataset.member);
    row.classList.toggle("chosen", !!(state.selected && state.selected.kind === "member" && state.selected.index === i));
    row.querySelector(`[data-key="member.${i}.departure_s"]`).placeholder = "0";
    row.querySelector(`[data-key="member.${i}.speed_kmh"]`).placeholder = uav.speed_kmh == null ? "" : uav.speed_kmh;
    row.querySelector(`[data-key="member.${i}.max_load_factor"]`).placeholder = uav.max_load_factor == null ? "" : uav.max_load_factor;
  });
  $("members").hidden = !ms.length;
  $("fleet-one").hidden = !!ms.length;
  fillFields();
}
state.showMembers = showMembers;

hooks.changed.push(() => { showMembers(); showFleetResult(); });
hooks.error.push((field) => {
  $("members").querySelectorAll("tr[data-member]").forEach((row) => {
    const key = `member.${row.dataset.member}`;
    row.classList.toggle("bad", !!field && (field === key || field.startsWith(key + ".")));
  });
});
// a click on the map selects or drops a member: its row shows it
document.getElementById("map").addEventListener("mousedown", () => setTimeout(showMembers));
document.querySelectorAll("#fleet-fields > label [data-key]").forEach((input) => { input.onchange = () => fieldChanged(input); });

// ---- a fleet's result -------------------------------------------------------------------------
const km = (v, d = 2) => (v == null ? "-" : `${v.toFixed(d)} km`);
const sec = (v, d = 1) => (v == null ? "-" : `${v.toFixed(d)} s`);

hooks.reset.push(() => showFleetResult());
hooks.result.push((r) => {
  if (!r.fleet) return;
  const f = r.fleet;
  setStats({
    iteration: f.nodes == null ? "-" : `${f.nodes} nodes`,
    length: f.cost_km == null ? "no route" : `${f.cost_km.toFixed(2)} km (${f.objective})`,
    turn: "-", steps: f.labels == null ? "-" : `${f.labels.toLocaleString()} labels`,
    time: f.elapsed_ms.toFixed(1) + " ms",
    status: (f.feasible ? "feasible" : "NOT feasible") + (f.termination ? ", " + f.termination : ""),
    trajectory: "-",
  });
  const warnings = [...f.warnings, ...r.members.flatMap((m) => (m.warnings || []).map((w) => `${m.name}: ${w}`))];
  if (warnings.length) say("warning: " + warnings.join("; "));
  showLegend([...r.members.map((m, i) => ({ name: m.name, colour: memberColour(i) })),
    { name: "least separation (dashed)", colour: "#000" }]);
  showFleetResult();
  showFleetProfiles(r);
});

// over terrain, each member's vertical profile (terrain.js's, for the member's own scenario
// and route), one panel a member under the fleet's figures
async function showFleetProfiles(r) {
  const box = $("fleet-profiles");
  box.innerHTML = ""; state.fleetProfiles = {};
  const flown = r.members.map((m, i) => [m, i]).filter(([m]) => m.status === "found" && m.scenario_definition && m.scenario_definition.terrain);
  for (const [m, i] of flown) {
    let t;
    try {
      t = await call("POST", "/api/terrain", { scenario: m.scenario_definition, hillshade: false, result: m });
    } catch (e) { say(`${m.name}: ${e.message}`); continue; }
    if (state.result !== r) return; // another result meanwhile
    const panel = document.createElement("div");
    panel.className = "member-profile";
    panel.dataset.member = m.name;
    panel.innerHTML = `<div style="color:${memberColour(i)}"><b>${esc(m.name)}</b>: its vertical profile</div><canvas width="640" height="150"></canvas>`;
    box.append(panel);
    state.fleetProfiles[m.name] = t.profile;
    state.drawProfile(panel.querySelector("canvas"), t.profile);
  }
}

// the fleet's figures under the map: a row per member, then the fleet's
function showFleetResult() {
  const r = state.result, box = $("fleet-result");
  box.hidden = !(r && r.fleet);
  if (box.hidden) { $("fleet-profiles").innerHTML = ""; state.fleetProfiles = {}; return; }
  const f = r.fleet, c = f.closest;
  const rows = r.members.map((m, i) => {
    const t = m.time_s || [];
    return `<tr><td><span class="k" style="background:${memberColour(i)}"></span>${esc(m.name)}</td>` +
      `<td>${km(m.length_km)}</td><td>${sec(m.departure_s)}</td><td>${sec(t.length ? t[t.length - 1] : null)}</td>` +
      `<td>${m.speed_kmh.toFixed(0)}</td><td>${m.status === "found" ? (m.feasible ? "feasible" : "NOT feasible") : m.status}</td></tr>`;
  }).join("");
  const window = f.arrival_window_s == null ? "no window" : `window ${sec(f.arrival_window_s)}, ${f.arrival_violations} late`;
  box.innerHTML = `<table id="fleet-members"><thead><tr><th>member</th><th>length</th><th>leaves</th><th>arrives</th><th>km/h</th><th>route</th></tr></thead><tbody>${rows}</tbody></table>` +
    `<div id="fleet-figures">` +
    `<div>cost <b id="f-cost">${km(f.cost_km)}</b> (${f.objective} of the lengths)${f.optimal_cost_km == null ? "" : `, optimum ${km(f.optimal_cost_km)}`}</div>` +
    `<div>least separation <b id="f-separation">${km(f.min_separation_km)}</b>` +
    (c ? ` between ${esc(c.members[0])} and ${esc(c.members[1])} at ${sec(c.time_s)}` : "") +
    ` (asked ${km(f.separation_km)}, ${f.separation_violations} pair${f.separation_violations === 1 ? "" : "s"} closer)</div>` +
    `<div>arrival spread <b id="f-spread">${sec(f.arrival_spread_s)}</b> (${window})</div></div>`;
}
