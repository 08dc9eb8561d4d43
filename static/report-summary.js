// The summary at the top of a goal's printable report, before its details, for a reader who reads
// no further: the verdict in one line; what drives the chosen mix's area (the page's Pareto chart,
// drawDrivers); each characteristic's next better level with its extra cost, the area it saves and
// the cost of a m² saved; the confirming run's impacts with both contours and the share of its
// rockets inside each; and each characteristic's σ, Cp, Cpk and ppm out of specification at its
// chosen quality. Built from what report.js has read from the API; nothing more is asked of it.
"use strict";

/**
 * Φ, the standard normal distribution function, from erfc by the Chebyshev fit of Numerical
 * Recipes (6.2, erfcc): relative error below 1.2e-7 for every argument, so that a ppm of 0.04 (Cp
 * 1.835, centred) keeps six digits.
 */
function normalCdf(z) {
  const x = -z / Math.SQRT2, a = Math.abs(x), t = 1 / (1 + 0.5 * a);
  const erfc = t * Math.exp(-a * a - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (-0.18628806
    + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))));
  return 0.5 * (x >= 0 ? erfc : 2 - erfc);
}

/**
 * A characteristic `c` ({lsl, usl}) made at Cp `cp` (null: no error at all) and, when given, Cpk
 * `cpk`: its σ, mean, Cp, Cpk and expected parts per million out of specification.
 *
 * How: σ = (USL − LSL)/(6 Cp), the paper's eq. (3). A centred level has its mean μ at the middle of
 * the limits; a level with a Cpk (a cost-table entry's) has μ off the middle by (1 − Cpk/Cp)·(USL −
 * LSL)/2, taken towards USL as the service's model takes it (Cpk does not say which way; for a
 * normal either way gives the same ppm), so that Cpk = min(USL − μ, μ − LSL)/(3σ) is the one given.
 * The ppm is a normal process's two tails at that mean: 10⁶·[Φ((LSL − μ)/σ) + Φ((μ − USL)/σ)].
 * These are the figures the service reports for an evaluation's characteristics
 * (CharacteristicReport), worked out here from the limits and the solution's chosen levels.
 */
function qualityFigures(c, cp, cpk) {
  const middle = (c.lsl + c.usl) / 2, half = (c.usl - c.lsl) / 2;
  if (!(cp > 0)) return { sigma: 0, mean: middle, cp: null, cpk: null, ppm: 0 };
  const sigma = (c.usl - c.lsl) / (6 * cp);
  const mean = cpk === undefined || cpk === null ? middle : middle + (1 - cpk / cp) * half;
  return {
    sigma,
    mean,
    cp,
    cpk: Math.min(c.usl - mean, mean - c.lsl) / (3 * sigma),
    ppm: 1e6 * (normalCdf((c.lsl - mean) / sigma) + normalCdf((mean - c.usl) / sigma)),
  };
}

/** The cost table's entry for a characteristic's chosen level ("LQ", or "LQ (measured)": priced as LQ). */
function levelOf(table, name, level) {
  const levels = table?.table.steps.find((s) => s.step === name)?.levels ?? [];
  return levels.find((l) => l.level === level) ?? levels.find((l) => l.level === MEASURED_LEVEL.exec(level)?.[1]);
}

/** Where the confirming run stands, as the end of the verdict's sentence. */
function confirmedWords(conf, run, r) {
  // The rockets it flew: a run that stops at its precision flies fewer than it asked for.
  const n = run ? `a ${fmt(run.result?.samples ?? run.request.samples)}-rocket confirming run` : "the confirming run";
  if (conf.state !== "done") return `${n} is ${conf.state.replace(/_/g, " ")}`;
  const v = conf.verdict;
  if (!v) return `${n} measured ${fmt(conf.area_m2)} m²: it ${conf.confirmed ? "meets" : "misses"} the target`;
  const said = v.holds_at_95 ? "the target holds at 95 %" : v.missed_at_95 ? "the target is missed at 95 %"
    : `${v.area_m2 <= r.target_area_m2 ? "within" : "over"} the target, by less than the run's sampling error`;
  return `${n} measured ${fmt(v.area_m2)} m² (${said})`;
}

/** The verdict of an area goal in one sentence, from its solution and its confirming run. */
function areaVerdict(v, run) {
  const r = v.result, cur = r.currency, area = r.area_kind === "ellipse95" ? " (95 % ellipse)" : "";
  const met = r.feasible
    ? `The plan meets the ${fmt(r.target_area_m2)} m² target${area} at ${fmt(r.cost, 2)} ${cur} a rocket`
    : `No mix meets the ${fmt(r.target_area_m2)} m² target${area}: the smallest area reachable, ${fmt(r.smallest_area_m2)} m², costs ${fmt(r.cost, 2)} ${cur} a rocket`;
  const proof = r.proved_optimal ? `, proved cheapest (gap ${fmt(100 * r.gap, 1)} %)` : `, not proved cheapest (within ${fmt(100 * r.gap, 1)} % of the lower bound)`;
  return `${met}${r.feasible ? proof : ""}; ${confirmedWords(v.confirmation, run, r)}.`;
}

/** The verdict of a sheet (or budget) goal in one sentence. */
function sheetVerdict(goal, v, run) {
  const r = v.result, cur = r.currency, budget = r.plan === "budget", answer = r.sheet ?? r.budget;
  const binding = answer.cells.find((c) => c.binds);
  const rows = budget ? [goal.request.budget.minimize] : goal.request.requirements;
  const binds = binding ? `; it binds at ${binding.condition} (${REQ_KINDS[rows[binding.requirement].kind]} ${cellValue(binding.predicted, binding.unit)})` : "";
  const met = budget
    ? (r.feasible ? `The best mix within ${fmt(goal.request.budget.per_rocket, 2)} ${cur} costs ${fmt(r.cost, 2)} ${cur} a rocket` : `No mix fits the budget of ${fmt(goal.request.budget.per_rocket, 2)} ${cur}; the cheapest costs ${fmt(r.cost, 2)} ${cur} a rocket`)
    : (r.feasible ? `The plan meets every requirement in every condition at ${fmt(r.cost, 2)} ${cur} a rocket` : `No mix meets every requirement; the nearest miss costs ${fmt(r.cost, 2)} ${cur} a rocket`);
  const proof = r.feasible ? (r.proved_optimal ? (budget ? ", proved the best" : ", proved cheapest") : ", not proved optimal") : "";
  const conf = v.confirmation, sv = conf.sheet_verdict;
  const n = run ? `a ${fmt(run.result?.samples ?? run.request.samples)}-rocket confirming run at ${r.confirm_condition}` : "the confirming run";
  const flown = conf.state !== "done" ? `${n} is ${conf.state.replace(/_/g, " ")}`
    : !sv ? `${n} ${conf.confirmed ? "meets" : "misses"} the sheet`
    : budget ? `${n} read the measure off the rockets` : `${n}: ${sv.meets ? "every requirement holds on the rockets" : "a requirement is missed on the rockets"}`;
  return `${met}${proof}${binds}; ${flown}.`;
}

/** The Pareto of the chosen mix's area: the solution's contributions, drawn as the page draws them. */
function paretoSection(r, chars) {
  const terms = r.contributions ?? [];
  $("report-pareto-section").hidden = terms.length === 0;
  if (!terms.length) return;
  const labels = Object.fromEntries(chars.map((c) => [c.name, c.label]));
  drawDrivers($("report-pareto"), terms, labels);
  const top = terms[0];
  let sum = 0;
  const most = terms.findIndex((t) => (sum += t.area_share) >= 0.8) + 1;
  // The few that give 80 % of the area, when it takes more than the first.
  const few = most > 1 ? `; the first ${most} give ${pct(terms.slice(0, most).reduce((a, t) => a + t.area_share, 0))}` : "";
  $("report-pareto-says").textContent = `${top.name} gives ${pct(top.area_share)} of the chosen mix's predicted area${few}. `
    + "Each bar is a characteristic's share of the area, largest first; the line is the cumulative share. From the surface the goal was solved on.";
}

/**
 * The next better level of each characteristic: the solution's own marginals (each is the goal's
 * surface asked for the chosen mix with that one characteristic a level better, the others kept,
 * on the area and with the correction the goal was solved with), cheapest m² first.
 */
function marginalSection(r, chars) {
  const rows = (r.marginals ?? []).filter((m) => chars.some((c) => c.name === m.step));
  $("report-marginal-section").hidden = rows.length === 0;
  if (!rows.length) return;
  const label = (step) => chars.find((c) => c.name === step)?.label ?? step;
  const byValue = [...rows].sort((a, b) => (a.cost_per_m2 ?? Infinity) - (b.cost_per_m2 ?? Infinity));
  const cur = r.currency, none = (x) => x === null || x === undefined;
  $("report-marginals").querySelector("tbody").replaceChildren(...byValue.map((m) => el("tr", {
    dataTestid: "report-marginal-row", dataStep: m.step, dataExtraCost: m.extra_cost ?? "", dataAreaSaved: m.area_saved_m2 ?? "", dataCostPerM2: m.cost_per_m2 ?? "",
  },
  el("th", { scope: "row", text: label(m.step) }),
  el("td", { text: m.from_level ?? r.mix[m.step] }),
  el("td", { text: m.to_level ?? "— (at its best level)" }),
  el("td", { class: "num", text: none(m.extra_cost) ? "—" : `${fmt(m.extra_cost, 2)} ${cur}` }),
  el("td", { class: "num", text: none(m.area_saved_m2) ? "—" : fmt(m.area_saved_m2) }),
  el("td", { class: "num", text: none(m.cost_per_m2) ? "—" : `${fmt(m.cost_per_m2, 4)} ${cur}` }))));
  const best = byValue.find((m) => !none(m.cost_per_m2));
  $("report-marginal-says").textContent = (best ? `The cheapest area to buy next is ${best.step} at ${best.to_level}: ${fmt(best.area_saved_m2)} m² for ${fmt(best.extra_cost, 2)} ${cur} a rocket. ` : "")
    + "Each row moves one characteristic to its next better level and keeps the others; the area saved is the goal's surface's prediction for that mix (the solution's own marginals, on the area the target is on), not a new Monte Carlo run.";
}

/** The confirming run's impacts with both contours, and the share of its rockets inside each. */
function impactsSection(run) {
  const shares = run?.result?.dispersion ? contourShares(run) : null;
  $("report-impacts-section").hidden = !run?.result?.dispersion;
  if (!run?.result?.dispersion) return;
  if (!shares) {
    $("report-impacts-figure").hidden = true;
    $("report-impacts-says").textContent = `The run's impacts were pruned (evaluation ${run.id}): the areas and σ above remain; posting the same run again flies them again, identically.`;
    return;
  }
  const d = run.result.dispersion;
  drawScatter($("report-impacts"), [{ id: run.id, color: "#0b5cad", label: `confirming run (evaluation ${run.id})`, evaluation: run }], { shares: true });
  $("report-impacts-says").replaceChildren(`Of the run's ${fmt(shares.n)} rockets, `,
    el("span", { dataTestid: "report-share-paper", dataShare: shares.paper, dataCount: shares.paperCount, text: `${fmt(shares.paperCount)} (${pct(shares.paper)})` }),
    ` fall inside the paper's ellipse (${fmt(d.area_m2)} m², solid: its semi-axes are the half-widths of the 95 % intervals of range and drift) and `,
    el("span", { dataTestid: "report-share-ellipse95", dataShare: shares.ellipse95, dataCount: shares.ellipse95Count, text: `${fmt(shares.ellipse95Count)} (${pct(shares.ellipse95)})` }),
    ` inside the 95 % ellipse (${fmt(d.ellipse95_area_m2)} m², dashed), counted from the impacts as drawn.`);
}

/** Each characteristic at its chosen quality: σ, Cp, Cpk and ppm out of specification (qualityFigures). */
function qualitySection(r, chars, table) {
  const rows = chars.filter((c) => r.mix[c.name] !== undefined);
  $("report-quality-section").hidden = rows.length === 0;
  const unit = (c) => (c.unit === "percent" ? "%" : c.unit);
  $("report-quality").querySelector("tbody").replaceChildren(...rows.map((c) => {
    const level = r.mix[c.name], cpk = levelOf(table, c.name, level)?.cpk;
    const f = qualityFigures(c, r.mix_cp[c.name], MEASURED_LEVEL.test(level) ? null : cpk);
    return el("tr", { dataTestid: "report-quality-row", dataStep: c.name, dataSigma: f.sigma, dataCp: f.cp ?? "", dataCpk: f.cpk ?? "", dataPpm: f.ppm },
      el("th", { scope: "row", text: c.label }),
      el("td", { text: `${limitsText(c)}, ${level}` }),
      el("td", { class: "num", text: `${fmt(f.sigma, 4)} ${unit(c)}` }),
      el("td", { class: "num", text: f.cp === null ? "—" : fmt(f.cp, 4) }),
      el("td", { class: "num", text: f.cpk === null ? "—" : fmt(f.cpk, 4) }),
      el("td", { class: "num", text: ppmText(f.ppm) }));
  }));
}

/** Every section of the summary, for a goal's solution `v` (an area goal, a sheet or a budget). */
function reportSummary(goal, v, chars, table, run) {
  const r = v.result;
  $("report-verdict").textContent = r.plan ? sheetVerdict(goal, v, run) : areaVerdict(v, run);
  paretoSection(r, chars);
  marginalSection(r, chars);
  impactsSection(run);
  qualitySection(r, chars, table);
}
