// The printable plan report of one solution of a goal (report.html?goal=ID[&version=V]): everything
// needed to reproduce and judge it — the inputs, the design, the cost-table version, the model
// version and seeds, the mix and its cost, both areas with their intervals, the confirming run, the
// runner-up and the trade-off chart, under a summary for a reader who reads no further
// (report-summary.js: the verdict, the Pareto, the next levels, the run's impacts, each
// characteristic's figures) and above the lines to sign it. Or of one plan of the planning page
// (report.html?evaluation=ID[&measured=step:set:version,...]): its mix, its areas, its inputs. When
// the mix takes qualities from measurement sets, a short section gives each one's set, parts, Cp and
// Cpk with their intervals and the verdicts. Read from the API only; prints cleanly (report.css).
"use strict";

const dl = (id, rows) =>
  $(id).replaceChildren(...rows.flatMap(([k, v]) => [el("dt", { text: k }), el("dd", { dataTestid: `${id}-${k.toLowerCase().replace(/[^a-z0-9]+/g, "-")}`, text: v })]));
const interval = (ci) => (ci ? `[95 % CI ${fmt(ci[0])}, ${fmt(ci[1])}]` : "");
const limitsText = (c) => (c.lsl === -c.usl ? `±${c.usl} ${c.unit}` : `${c.lsl} … ${c.usl} ${c.unit}`);


/** The table of requirements (rows) by conditions (columns), the binding cell marked. */
function sheetTable(goal, r) {
  const budget = r.plan === "budget", req = goal.request;
  const cells = (budget ? r.budget : r.sheet).cells, rows = budget ? [req.budget.minimize] : req.requirements;
  const t = $("report-sheet");
  t.querySelector("thead").replaceChildren(el("tr", {}, el("th", { scope: "col", text: "Requirement" }),
    ...req.conditions.map((c) => el("th", { scope: "col", text: `${c.name} (${fmt(c.range_m)} m, altitude ${fmt(c.site_altitude_m ?? 0)} m)` }))));
  t.querySelector("tbody").replaceChildren(...rows.map((q, k) => el("tr", {}, el("th", { scope: "row", text: requirementText(q, budget && req.budget) }),
    ...req.conditions.map((cond) => {
      const c = cells.find((x) => x.requirement === k && x.condition === cond.name);
      if (!c) return el("td", { text: "does not apply" });
      const limit = c.limit === null ? "no limit (the budget's measure)" : `limit ${cellValue(c.limit, c.unit)}, margin ${cellMargin(c.margin, c.unit)}${c.margin < 0 ? " (not met)" : ""}`;
      return el("td", { class: c.binds ? "sheet-cell binding" : "sheet-cell", dataTestid: "report-sheet-cell", dataRequirement: c.requirement, dataCondition: c.condition, dataBinds: String(c.binds) },
        el("div", { text: cellValue(c.predicted, c.unit) + (c.predicted_ci95[0] === c.predicted_ci95[1] ? "" : ` [95 % CI ${cellValue(c.predicted_ci95[0], c.unit)}, ${cellValue(c.predicted_ci95[1], c.unit)}]`) }),
        el("div", { class: "limit", text: limit }),
        c.binds ? el("div", { class: "binds-mark", text: "binds" }) : "");
    }))));
  t.hidden = false;
  return { budget, rows, binding: cells.find((c) => c.binds) };
}

/** The measured characteristics of a plan ([{step, set, version}]): each one's set, parts, Cp and
 * Cpk with their intervals and the three verdicts, in a short table. */
async function capabilitySection(entries, chars, says = "") {
  if (!entries.length) return {};
  const order = (e) => chars.findIndex((c) => c.name === e.step);
  entries = [...entries].sort((a, b) => order(a) - order(b));
  const sets = new Map();
  for (const e of entries) {
    const key = `${e.set}:${e.version ?? ""}`;
    if (!sets.has(key)) sets.set(key, (await api("GET", `/api/measurement-sets/${e.set}${e.version ? `?version=${e.version}` : ""}`)).data);
  }
  const ci = (x) => (x ? `${fmt(x.value, 2)} [${fmt(x.interval.low, 2)}, ${fmt(x.interval.high, 2)}]` : "—");
  const found = {};
  // A body per characteristic: its figures in a row, its verdicts across the table under them.
  const bodies = entries.map((e) => {
    const set = sets.get(`${e.set}:${e.version ?? ""}`);
    const ch = set.capability.characteristics.find((c) => c.characteristic === e.step);
    const label = chars.find((c) => c.name === e.step)?.label ?? e.step;
    if (!ch) return el("tbody", {}, el("tr", {}, el("th", { scope: "row", text: label }), el("td", { colspan: 4, text: `set ${set.id} has no figures for ${e.step}` })));
    found[e.step] = { set, ch };
    const f = ch.figures, oneSided = ch.lsl === null;
    return el("tbody", { dataTestid: "report-capability-row", dataStep: e.step },
      el("tr", {},
        el("th", { scope: "row", text: label }),
        el("td", { text: `“${set.name}” (set ${set.id}, version ${set.version})` }),
        el("td", { class: "num", text: String(f.n) }),
        el("td", { class: "num", dataTestid: "report-cp", text: f.cp ? ci(f.cp) : "— (one-sided)" }),
        el("td", { class: "num", dataTestid: "report-cpk", text: oneSided && !f.cpk ? `Cpu ${ci(f.cpu)}` : ci(f.cpk) })),
      el("tr", { class: "verdicts-row" }, el("td", { colspan: 5 },
        el("ul", { class: "verdicts" }, ...ch.checks.map((k) => el("li", { class: "verdict", dataKind: k.kind, dataVerdict: k.verdict },
          el("b", { text: `${CHECK_KIND[k.kind] ?? k.kind} ` }), el("span", { class: `badge ${k.verdict}`, text: k.verdict }), " ", k.sentence))),
        el("p", { class: "trusted-for" }, el("b", { text: "Trusted for: " }), ch.trusted_for))));
  });
  for (const b of $("report-capability-table").querySelectorAll("tbody")) b.remove();
  $("report-capability-table").append(...bodies);
  $("report-capability-says").textContent = (says || "The plan flies each measured characteristic at its set's σ overall and mean.")
    + ` Cp below is the potential, from σ within; intervals at ${pct(Object.values(found)[0]?.set.capability.confidence ?? 0.95, 0)}.`;
  $("report-capability").hidden = false;
  return found;
}

/** The measured entries named by ?measured=step:set:version,... */
const measuredParam = (q) => (q.get("measured") ?? "").split(",").filter(Boolean).map((x) => {
  const [step, set, version] = x.split(":");
  return { step, set: Number(set), version: version ? Number(version) : undefined };
});

/** The report of one plan (an evaluation) of the planning page. */
async function planReport(q) {
  const id = Number(q.get("evaluation"));
  if (!Number.isInteger(id) || id < 1) throw new Error("this page needs ?evaluation=ID, the plan to report on (open it from the plans table's Report button)");
  document.body.classList.add("plan-report");
  const e = (await api("GET", `/api/evaluations/${id}`)).data;
  if (e.state !== "done") throw new Error(`plan ${id} is not flown yet (${e.state}); open the report once it is`);
  const req = e.request, d = e.result.dispersion, sc = req.scenario;
  const rocket = (await api("GET", req.rocket_id ? `/api/rockets/${req.rocket_id}` : "/api/rockets/reference")).data;
  const chars = rocket.design.characteristics;
  const measured = await capabilitySection(measuredParam(q).filter((m) => chars.some((c) => c.name === m.step)), chars);
  document.title = `tolplan · plan ${id}`;
  $("report-title").textContent = `Plan report: evaluation ${id}`;
  $("report-lead").textContent = `${fmt(e.result.samples)} rockets aimed at ${fmt(sc.aim.range_m)} m: the paper's area is ${fmt(d.area_m2)} m² ${interval(d.area_ci95_m2)}, the 95 % ellipse ${fmt(d.ellipse95_area_m2)} m²; σ range ${fmt(d.range.sd_m, 1)} m, σ drift ${fmt(d.drift.sd_m, 1)} m. Flown ${when(e.created_at)}.`;
  $("report-mix-title").textContent = "The mix";
  $("report-optimal").textContent = Object.keys(measured).length
    ? `Measured: ${Object.entries(measured).map(([step, m]) => `${step} from set ${m.set.id}`).join(", ")} (below); the other characteristics at the qualities chosen.`
    : "Each characteristic at the quality chosen on the planning page.";
  $("report-mix").querySelector("thead").replaceChildren(el("tr", {}, ...["Characteristic", "Specification limits", "Quality", "Cp", "σ"].map((t) => el("th", { scope: "col", text: t }))));
  $("report-mix").querySelector("tbody").replaceChildren(...e.result.characteristics.map((c) => {
    const m = measured[c.name];
    return el("tr", { dataTestid: "report-mix-row", dataStep: c.name },
      el("th", { scope: "row", text: c.label }),
      el("td", { text: limitsText(c) }),
      el("td", { dataTestid: "report-level", text: m ? `measured: “${m.set.name}” (set ${m.set.id}, version ${m.set.version})` : qualityText(req.mix[c.name] ?? c.quality) }),
      el("td", { class: "num", text: fmt(c.cp, 4) }),
      el("td", { class: "num", text: `${fmt(c.sigma, 4)} ${c.unit}` }));
  }));
  dl("report-areas", [
    ["Paper's area", `${fmt(d.area_m2)} m² ${interval(d.area_ci95_m2)}: the ellipse on the 95 % intervals of range and drift (π·a·b)${d.area_share_ci95 ? `, holding ${pct(d.area_share)} of the rockets` : ""}`],
    ["95 % ellipse", `${fmt(d.ellipse95_area_m2)} m²: the ellipse that holds 95 % of the rockets`],
    ["σ range, σ drift", `${fmt(d.range.sd_m, 1)} m [95 % CI ${fmt(d.range.sd_ci95_m[0], 1)}, ${fmt(d.range.sd_ci95_m[1], 1)}], ${fmt(d.drift.sd_m, 1)} m [95 % CI ${fmt(d.drift.sd_ci95_m[0], 1)}, ${fmt(d.drift.sd_ci95_m[1], 1)}]`],
  ]);
  dl("report-inputs", [
    ["Rockets, seed", `${fmt(e.result.samples)} rockets, seed ${req.seed}`],
    ["Aim", `range ${fmt(sc.aim.range_m)} m, azimuth ${sc.azimuth_deg}°`],
    ["Wind", `${sc.wind.speed_m_s} m/s from ${sc.wind.from_deg}°`],
    ["Site", `latitude ${sc.latitude_deg}°, longitude ${sc.longitude_deg}°, altitude ${fmt(sc.site_altitude_m)} m; earth ${sc.earth.replace(/_/g, " ")}`],
    ["Model version", req.model_version ?? "—"],
  ]);
  $("report-design").textContent = `${rocket.design.name}${req.rocket_id ? ` (stored rocket ${req.rocket_id})` : " (the built-in reference rocket)"}: ${chars.length} characteristics.`;
  $("report-characteristics").querySelector("tbody").replaceChildren(...chars.map((c) =>
    el("tr", {}, el("td", { text: c.name }), el("td", { text: c.label }), el("td", { text: c.kind }), el("td", { text: limitsText(c) }))));
  $("report-footer").textContent = `Evaluation ${e.id}; report made ${when()} from ${location.origin}.`;
}

async function report() {
  const q = new URLSearchParams(location.search);
  if (q.has("evaluation")) return planReport(q);
  const goalId = Number(q.get("goal"));
  if (!Number.isInteger(goalId) || goalId < 1) throw new Error("this page needs ?goal=ID, the goal to report on (open it from the planning page's Printable report button)");
  const goal = (await api("GET", `/api/optimisations/${goalId}`)).data;
  if (goal.state !== "solved") throw new Error(`goal ${goalId} is not solved yet (${goal.state}); open the report once it is`);
  const history = (await api("GET", `/api/optimisations/${goalId}/history`)).data.versions;
  const wanted = q.get("version") ? Number(q.get("version")) : goal.solution.version;
  const v = history.find((h) => h.version === wanted);
  if (!v) throw new Error(`goal ${goalId} has no version ${wanted} (it has 1 to ${history.length})`);
  const r = v.result, cur = r.currency, req = goal.request;
  const rocket = (await api("GET", req.rocket_id ? `/api/rockets/${req.rocket_id}` : "/api/rockets/reference")).data;
  const chars = rocket.design.characteristics;
  const table = (await api("GET", `/api/cost-tables/${goal.cost_table_id}/versions`)).data.versions.find((t) => t.version === v.cost_table_version);
  const conf = v.confirmation;
  const run = conf.evaluation_id ? (await api("GET", `/api/evaluations/${conf.evaluation_id}`)).data : null;
  const short = (mix) => chars.filter((c) => mix[c.name] !== undefined).map((c) => `${c.name}=${mix[c.name]}`).join(", ");

  document.title = `tolplan · ${goal.name} · version ${v.version}`;
  $("report-title").textContent = `Plan report: ${goal.name}`;
  // A goal's measured processes ({step: {measured, version, level}}), when it has any: which the
  // chosen mix keeps as measured (its level "LQ (measured)"), and which it moves to a level.
  const started = Object.entries(req.measured ?? {});
  const kept = started.filter(([step]) => MEASURED_LEVEL.test(r.mix[step] ?? "")).map(([step]) => step);
  const moved = started.filter(([step]) => !kept.includes(step)).map(([step]) => `${step} to ${r.mix[step]}`);
  await capabilitySection(started.map(([step, m]) => ({ step, set: m.measured, version: m.version })), chars,
    `The goal starts from these measured processes, each at the Cp of its rms error's upper confidence bound; the chosen mix keeps ${kept.length ? kept.join(", ") : "none of them"} as measured${moved.length ? ` and moves ${moved.join(", ")}` : ""}.`);
  reportSummary(goal, v, chars, table, run);
  if (r.plan) return sheetReport(goal, v, history, rocket, table, run);
  $("report-lead").textContent = r.feasible
    ? `The cheapest mix costs ${fmt(r.cost, 2)} ${cur} per rocket and keeps the predicted ${r.area_kind === "ellipse95" ? "95 % ellipse" : "paper's area"} at ${fmt(r.area_m2)} m², within the target of ${fmt(r.target_area_m2)} m². Solution version ${v.version} (${v.reason.replace(/_/g, " ")}), ${when(v.created_at)}.`
    : `No mix meets the target of ${fmt(r.target_area_m2)} m²: the smallest area any mix reaches is ${fmt(r.smallest_area_m2)} m², at ${fmt(r.cost, 2)} ${cur} per rocket. Solution version ${v.version}, ${when(v.created_at)}.`;
  $("report-optimal").textContent = r.proved_optimal
    ? `Proved optimal: no other mix of the levels in cost table “${table?.name ?? goal.cost_table_id}” version ${v.cost_table_version} costs less and keeps the predicted area within the target, on this dispersion surface (lower bound ${fmt(r.lower_bound, 2)} ${cur}, gap ${fmt(100 * r.gap, 4)} %).`
    : `Not proved optimal: within ${fmt(100 * r.gap, 2)} % of the lower bound ${fmt(r.lower_bound, 2)} ${cur}.`;
  mixTable(r, chars, table);
  dl("report-areas", [
    ["Cost per rocket", `${fmt(r.cost, 2)} ${cur}`],
    ["Predicted paper's area", `${fmt(r.predicted.paper_area_m2)} m² ${interval(r.predicted.paper_area_ci95_m2)}: the ellipse on the 95 % intervals of range and drift (π·a·b)${r.predicted.paper_area_share ? `, holding ${pct(r.predicted.paper_area_share)} of the rockets` : ""}`],
    ["Predicted 95 % ellipse", `${fmt(r.predicted.ellipse95_area_m2)} m² ${interval(r.predicted.ellipse95_area_ci95_m2)}: the ellipse that holds 95 % of the rockets`],
    ["Predicted σ range, σ drift", `${fmt(r.predicted.range_sd_m, 1)} m, ${fmt(r.predicted.drift_sd_m, 1)} m`],
    ["Target", `${fmt(r.target_area_m2)} m² on the ${r.area_kind === "ellipse95" ? "95 % ellipse" : "paper's area"}${r.confidence ? `, its ${fmt(100 * r.confidence)} % upper confidence bound` : ""}`],
  ]);
  const d = run?.result?.dispersion;
  const verdict = conf.verdict;
  dl("report-confirmation", run && d ? [
    ["Rockets, seed", `${fmt(run.result.samples)} rockets${run.result.samples < run.request.samples ? ` (of at most ${fmt(run.request.samples)}: it stopped at its precision)` : ""}, seed ${run.request.seed} (evaluation ${run.id})`],
    ["Paper's area", `${fmt(d.area_m2)} m² ${interval(d.area_ci95_m2)}${d.area_share_ci95 ? `, holding ${pct(d.area_share)} of the run's rockets [95 % CI ${pct(d.area_share_ci95[0])}, ${pct(d.area_share_ci95[1])}]` : ""}`],
    ["95 % ellipse", `${fmt(d.ellipse95_area_m2)} m²${d.ellipse95_area_ci95_m2 ? ` ${interval(d.ellipse95_area_ci95_m2)}, holding 95 % of the rockets` : ""}`],
    ["σ range, σ drift", `${fmt(d.range.sd_m, 1)} m, ${fmt(d.drift.sd_m, 1)} m`],
    ["Verdict", verdict ? `${fmt(verdict.area_m2)} m² (one-sided 95 %: ${fmt(verdict.lower95_m2)} … ${fmt(verdict.upper95_m2)} m²): ${verdict.holds_at_95 ? "the target holds at 95 %" : verdict.missed_at_95 ? "the target is missed at 95 %" : "the target holds within the run's sampling error"}` : conf.confirmed ? "meets the target" : "misses the target"],
  ] : [["State", conf.state.replace(/_/g, " ")]]);
  $("report-runner-up").textContent = r.runner_up
    ? `${short(r.runner_up.mix)}: ${fmt(r.runner_up.cost, 2)} ${cur} per rocket (${fmt(r.runner_up.margin, 2)} ${cur} more), predicted area ${fmt(r.runner_up.area_m2)} m².`
    : "None: no other mix meets the target.";
  drawTradeoff($("tradeoff"), r, short);
  const sc = req.scenario;
  dl("report-inputs", [
    ["Target area", `${fmt(req.target_area_m2)} m² (${req.area_kind === "ellipse95" ? "95 % ellipse" : "paper's area"})`],
    ["Confidence", req.confidence === null || req.confidence === undefined ? "none (the predicted area itself must meet the target)" : String(req.confidence)],
    ["Dispersion surface", `${req.method === "linear" ? "linear (impact derivatives)" : "Monte Carlo, one run per characteristic"}, ${fmt(req.samples)} rockets per run`],
    ["Seed", `${req.seed} (surface); confirming run ${req.confirm_seed ?? "the surface's"}`],
    ["Aim", `range ${fmt(sc.aim.range_m)} m, azimuth ${sc.azimuth_deg}°`],
    ["Wind", `${sc.wind.speed_m_s} m/s from ${sc.wind.from_deg}°`],
    ["Site", `latitude ${sc.latitude_deg}°, longitude ${sc.longitude_deg}°, altitude ${fmt(sc.site_altitude_m)} m; earth ${sc.earth.replace(/_/g, " ")}`],
    ["Model version", run?.request?.model_version ?? "— (no confirming run)"],
  ]);
  reportTail(goal, v, history, rocket, table);
  const c = r.certificate;
  dl("report-proof", [
    ["Proved optimal", r.proved_optimal ? "yes" : "no"],
    ["Lower bound, gap", `${fmt(r.lower_bound, 2)} ${cur}, ${fmt(100 * r.gap, 4)} %`],
    ["Search", `${c.nodes_explored} nodes, ${c.relaxations_solved} relaxations, root bound ${fmt(c.root_bound, 2)} ${cur}`],
    ["Method", c.method],
  ]);
}

/** A goal's level for a measured process: "LQ (measured)", priced as the level it names. */
const MEASURED_LEVEL = /^(.*) \(measured\)$|^measured$/;

/** The mix's table, level by level, with each level's cost. */
function mixTable(r, chars, table) {
  $("report-mix").querySelector("tbody").replaceChildren(...chars.filter((c) => r.mix[c.name] !== undefined).map((c) =>
    el("tr", { dataTestid: "report-mix-row", dataStep: c.name },
      el("th", { scope: "row", text: c.label }),
      el("td", { text: limitsText(c) }),
      el("td", { dataTestid: "report-level", text: r.mix[c.name] }),
      el("td", { class: "num", text: fmt(r.mix_cp[c.name], 4) }),
      el("td", { class: "num", text: levelOf(table, c.name, r.mix[c.name]) ? `${fmt(levelOf(table, c.name, r.mix[c.name]).cost, 2)} ${r.currency}` : "—" }))));
}

/** The design, the cost table and the footer: the same for every goal. */
function reportTail(goal, v, history, rocket, table) {
  const req = goal.request, chars = rocket.design.characteristics;
  $("report-design").textContent = `${rocket.design.name}${req.rocket_id ? ` (stored rocket ${req.rocket_id})` : " (the built-in reference rocket)"}: ${chars.length} characteristics.`;
  $("report-characteristics").querySelector("tbody").replaceChildren(...chars.map((c) =>
    el("tr", {}, el("td", { text: c.name }), el("td", { text: c.label }), el("td", { text: c.kind }), el("td", { text: limitsText(c) }))));
  $("report-table").textContent = table ? `“${table.name}”, version ${table.version} of ${when(table.created_at)} (cost table ${goal.cost_table_id}), in ${table.table.currency}.` : `cost table ${goal.cost_table_id}, version ${v.cost_table_version}`;
  $("report-levels").querySelector("tbody").replaceChildren(...(table?.table.steps ?? []).map((s) =>
    el("tr", {}, el("th", { scope: "row", text: s.step }), el("td", { text: s.levels.map((l) => `${l.level}: Cp ${l.cp}${l.cpk === undefined || l.cpk === null ? "" : ` (Cpk ${l.cpk})`} ${fmt(l.cost, 2)}`).join("; ") }))));
  $("report-footer").textContent = `Goal ${goal.id}, solution version ${v.version} of ${history.length}; report made ${when()} from ${location.origin}.`;
}

/** The report of a sheet goal (requirements across conditions, or the best for a budget). */
function sheetReport(goal, v, history, rocket, table, run) {
  const r = v.result, cur = r.currency, req = goal.request, conf = v.confirmation;
  const answer = r.sheet ?? r.budget;
  const per = req.budget ? `${fmt(req.budget.per_rocket, 2)} ${cur} per rocket` : "";
  const levels = `the levels in cost table “${table?.name ?? goal.cost_table_id}” version ${v.cost_table_version}`;
  const { budget, rows, binding } = sheetTable(goal, r);
  const binds = binding ? ` It binds at ${binding.condition}: ${REQ_KINDS[rows[binding.requirement].kind]} ${cellValue(binding.predicted, binding.unit)}${binding.limit === null ? "" : ` against ${cellValue(binding.limit, binding.unit)}`}.` : "";
  const solved = ` Solution version ${v.version} (${v.reason.replace(/_/g, " ")}), ${when(v.created_at)}.`;
  $("report-lead").textContent = (budget
    ? (r.feasible ? `The best mix within ${per} costs ${fmt(r.cost, 2)} ${cur} per rocket.` : `No mix costs ${per} or less; the cheapest costs ${fmt(r.cost, 2)} ${cur}.`)
    : (r.feasible ? `The cheapest mix that meets every requirement in every condition costs ${fmt(r.cost, 2)} ${cur} per rocket.` : `No mix meets every requirement; the nearest miss costs ${fmt(r.cost, 2)} ${cur} per rocket.`)) + binds + solved;
  $("report-optimal").textContent = !r.feasible ? `No mix of ${levels} ${budget ? `costs ${per} or less` : "meets the sheet"}.`
    : r.proved_optimal ? (budget ? `Proved the best: no other mix of ${levels} within ${per} does better in its worst condition, on these dispersion surfaces.` : `Proved optimal: no other mix of ${levels} costs less and meets every requirement in every condition it holds in, on these dispersion surfaces.`)
    : "Not proved optimal.";
  mixTable(r, rocket.design.characteristics, table);
  dl("report-areas", [
    ["Cost per rocket", `${fmt(r.cost, 2)} ${cur}`],
    ...(answer.conditions ?? []).map((k) => [`Predicted at ${k.name}`, `σ range ${fmt(k.range_sd_m, 1)} m, σ deflection ${fmt(k.deflection_sd_m, 1)} m, paper's area ${fmt(k.paper_area_m2)} m², 95 % ellipse ${fmt(k.ellipse95_area_m2)} m²`]),
  ]);
  const d = run?.result?.dispersion, sv = conf.sheet_verdict;
  dl("report-confirmation", run && d ? [
    ["Rockets, seed", `${fmt(run.result.samples)} rockets, seed ${run.request.seed} (evaluation ${run.id}), at ${r.confirm_condition}, the binding condition`],
    ["σ range, σ drift", `${fmt(d.range.sd_m, 1)} m, ${fmt(d.drift.sd_m, 1)} m`],
    ["Verdict", sv ? `${budget ? "the budget's measure read off the flown rockets" : sv.meets ? "every requirement holds on the flown rockets" : "a requirement is missed on the flown rockets"}${sv.model_differs ? "; the model differs from the rockets where marked (outside the flown interval)" : "; the model's values lie within the flown intervals"}` : conf.confirmed ? "meets the sheet" : "misses the sheet"],
  ] : [["State", conf.state.replace(/_/g, " ")]]);
  if (sv) {
    $("report-flown-caption").textContent = `At ${sv.condition}: the flown rockets against the model`;
    $("report-flown").querySelector("tbody").replaceChildren(...sv.cells.map((c) => el("tr", { dataTestid: "report-flown-row" },
      el("th", { scope: "row", text: requirementText(rows[c.requirement], budget && req.budget) }),
      el("td", { class: "num", text: c.limit === null ? "—" : cellValue(c.limit, c.unit) }),
      el("td", { class: "num", text: flownText(c) }),
      el("td", { class: "num", text: cellValue(c.model, c.unit) + (c.model_differs ? " (model differs: outside the flown interval)" : "") }),
      el("td", { text: c.meets === null ? "—" : c.meets ? "yes" : "no" }))));
    $("report-flown").hidden = false;
  }
  const ru = answer.runner_up;
  const short = (mix) => rocket.design.characteristics.filter((c) => mix[c.name] !== undefined).map((c) => `${c.name}=${mix[c.name]}`).join(", ");
  $("report-runner-up").textContent = ru ? `${short(ru.mix)}: ${fmt(ru.cost, 2)} ${cur} per rocket.` : "None.";
  $("report-tradeoff").hidden = true;
  const sc = req.scenario;
  dl("report-inputs", [
    [budget ? "Budget" : "Requirements", budget ? `${per}, for ${requirementText(req.budget.minimize, req.budget)}` : rows.map((q) => requirementText(q)).join("; ")],
    ["Conditions", req.conditions.map((c) => `${c.name}: range ${fmt(c.range_m)} m, site altitude ${fmt(c.site_altitude_m ?? 0)} m, latitude ${c.latitude_deg ?? sc.latitude_deg}°`).join("; ")],
    ["Dispersion surface", `${req.method === "linear" ? "linear (impact derivatives)" : "Monte Carlo, one run per characteristic"}, one per condition, ${fmt(req.samples)} rockets per run`],
    ["Seed", `${req.seed} (surfaces); confirming run ${req.confirm_seed ?? "the surfaces'"}`],
    ["Scenario", `azimuth ${sc.azimuth_deg}°, wind ${sc.wind.speed_m_s} m/s from ${sc.wind.from_deg}°, longitude ${sc.longitude_deg}°; earth ${sc.earth.replace(/_/g, " ")}`],
    ["Model version", run?.request?.model_version ?? "— (no confirming run)"],
  ]);
  reportTail(goal, v, history, rocket, table);
  const c = answer.certificate;
  dl("report-proof", [
    ["Proved optimal", r.proved_optimal ? "yes" : "no"],
    ...(c ? [["Lower bound, gap", c.lower_bound === null ? "—" : `${fmt(c.lower_bound, 2)} ${cur}, ${fmt(100 * c.gap, 4)} %`], ["Search", `${c.nodes_explored} nodes, ${c.relaxations_solved} relaxations`], ["Method", c.method]] : []),
    ["Proof", answer.proof],
  ]);
}

$("print").onclick = () => window.print();
report()
  .then(() => {
    $("report").hidden = false;
    $("report-status").textContent = "";
  })
  .catch((err) => {
    $("report-status").textContent = `The report cannot be made: ${err.message}.`;
    $("report-status").className = "bad";
  })
  .finally(() => (document.body.dataset.ready = "true"));
