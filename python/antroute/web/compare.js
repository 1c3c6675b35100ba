// antroute serve: Compare. The server plans every chosen planner on the scenario at once (as
// many at a time as its --max-runs allows) and answers `antroute compare`'s table and routes.
"use strict";

// the columns of `antroute compare`'s table the page shows (the server sends them all)
const COMPARE_COLUMNS = ["planner", "found", "length km", "gap %", "max turn deg", "turn viol.", "threat viol.", "time ms"];

async function compare() {
  resetDisplay();
  state.comparison = null;
  const names = [...document.querySelectorAll("#compare-planners input:checked")].map((i) => i.value);
  $("compare-table").tBodies[0].innerHTML = "";
  $("compare-error").textContent = "";
  $("compare").disabled = true;
  $("compare-heading").textContent = `running ${names.length} planners at once`;
  draw();
  try {
    // the server runs them all at once, as many at a time as its --max-runs allows
    const c = await call("POST", "/api/compare", { scenario: state.scenario, planners: names, seeds: Number($("compare-seeds").value || 1) });
    state.comparison = c;
    state.compared = c.routes.map((r) => ({ planner: r.planner, colour: colourOf(names.indexOf(r.planner)), result: r }));
    // the key under the map: each planner in its row's colour (the plan's key does not apply)
    showLegend(c.planners.map((p, i) => ({ name: p.planner + (p.found ? "" : " (no route)"), colour: colourOf(i) })));
    $("compare-heading").textContent = c.heading;
    table(c);
  } catch (e) {
    $("compare-heading").textContent = "";
    $("compare-error").textContent = e.message;
  }
  $("compare").disabled = false;
  draw(); fillExports();
}

const colourOf = (i) => COLOURS[i % COLOURS.length];

function table(c) {
  const keep = COMPARE_COLUMNS.map((name) => c.table.columns.indexOf(name));
  $("compare-table").tHead.innerHTML = "<tr>" + COMPARE_COLUMNS.map((n) => `<th>${n}</th>`).join("") + "</tr>";
  $("compare-table").tBodies[0].innerHTML = c.table.rows.map((row, i) =>
    `<tr style="color:${colourOf(i)}">` + keep.map((k) => `<td>${row[k]}</td>`).join("") + "</tr>").join("");
}

$("compare").onclick = compare;
