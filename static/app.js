// tolplan's planning page: plain JavaScript and SVG (common.js, charts.js), nothing from the network
// but this server. Two views as ARIA tabs: plan a mix (evaluate, compare up to three, kept over a
// reload), costs and the optimum (edit a cost table, solve a goal, follow its re-optimisations,
// print its report), and capability (measured parts analysed by the server: histograms, control
// charts, indices with intervals, verdicts; a characteristic's measured quality used in a plan).
// News of an action appears under the button that started it, and is announced.
"use strict";

// The characteristics of the design being planned, as its document lists them (name, label, kind,
// unit, lsl, usl): every form is built from them.
let CHARS = [];
let STEPS = [];
// The design's name, for the title lines and file names of exported charts.
let DESIGN_NAME = "";
const STEP_LABEL = {};
const EXAMPLE_DESIGN = "examples/eight-characteristics.json";
const UNIT = { deg: "°", mm: "mm", kg: "kg", percent: "%" };
const LEVEL_CP = { LQ: 0.8335, SQ: 1.165, HQ: 1.835 };
const COLORS = ["#0b5cad", "#c2410c", "#15803d"];
const MAX_PLANS = 3;
const PLANS_KEY = "tolplan-plans";
const ROCKET_KEY = "tolplan-rocket";

// ---------------------------------------------------------------- messages and field errors
/** Only for what belongs to no form (the lists failing to load); a form's news goes under its button. */
function showMessage(text) {
  $("message").textContent = text;
  $("message").hidden = false;
}

function clearErrors(scope) {
  $("message").hidden = true;
  for (const e of scope.querySelectorAll(".field-error[data-for]")) e.remove();
  for (const e of scope.querySelectorAll('[aria-invalid="true"]')) {
    e.removeAttribute("aria-invalid");
    e.removeAttribute("aria-describedby");
  }
}

/** Puts `text` beside `input` (under it, in its field) and marks the input; focus goes to the first. */
function fieldError(input, text, focus = true) {
  const host = input.closest(".field, .level-row, .quality") ?? input.parentElement;
  const id = `${input.id}-error`;
  $(id)?.remove();
  const note = el("p", { id, class: "field-error", dataFor: input.id, dataTestid: "field-error", text });
  if (host.classList.contains("level-row")) host.after(note);
  else if (host.classList.contains("sheet-row")) input.closest(".row").after(note);
  else host.append(note);
  input.setAttribute("aria-invalid", "true");
  input.setAttribute("aria-describedby", id);
  if (focus) input.focus();
}

const sentence = (s) => (s ? s[0].toUpperCase() + s.slice(1) + (/[.!?]$/.test(s) ? "" : ".") : s);

/**
 * The server's detail in the user's words: its rules ("must be between 4 and 100000") read as they
 * are; a parser's text (a value of the wrong type) becomes what to type.
 */
function plainWords(detail, input, field) {
  // "target_area_m2: must be …" beside the Target area field reads as "Must be …".
  const name = field?.split(".").pop();
  for (const prefix of [field, name]) if (prefix && detail.startsWith(prefix + ": ")) detail = detail.slice(prefix.length + 2);
  if (/invalid type|expected (f64|u64|i64|u32|a number|an integer)|at line \d+ column \d+|invalid value/.test(detail)) {
    return input?.dataset.words ? `Enter ${input.dataset.words}.` : "Enter a number here.";
  }
  return sentence(detail.replace(/\b(\d{5,})\b/g, (n) => fmt(Number(n))));
}

/** Checks a form's fields by their data-rule before anything is sent: a blank or a word where a number goes. */
function checkFields(form) {
  let first = null;
  for (const input of form.querySelectorAll("[data-rule]")) {
    if (input.hidden || input.closest("[hidden]")) continue;
    const v = input.value.trim(), rule = input.dataset.rule;
    if (rule.endsWith("-or-blank") && v === "") continue;
    const n = Number(v);
    const bad = v === "" || !Number.isFinite(n) || (rule.startsWith("integer") && !Number.isInteger(n));
    if (bad) {
      fieldError(input, `Enter ${input.dataset.words ?? "a number"}.`, false);
      first ??= input;
    }
  }
  return first === null;
}

/** Whether the form has fields to correct before it is sent: they are marked, the first focused. */
function refused(form, news) {
  if (checkFields(form)) return false;
  warn(news, "Some values need correcting; they are marked.");
  form.querySelector('[aria-invalid="true"]').focus();
  return true;
}

/** Shows an API error beside the input it names, or under the form's button; nothing typed is cleared. */
function showError(err, form, news) {
  if (!(err instanceof ApiError)) {
    warn(news, `Could not reach the server (${err.message}). Check that tolplan serve is running, then try again.`);
    return;
  }
  // The input the field names: itself, its last part ("…samples"), or the list it is an item of
  // ("requirements[0].conditions[1]" is in the requirement's conditions field).
  const names = (f) => err.field === f || err.field.endsWith("." + f) || err.field.startsWith(f + "[");
  const input = err.field ? [...form.querySelectorAll("[data-field]")].find((i) => !form.contains(i.closest("[hidden]")) && names(i.dataset.field)) : null;
  if (input) {
    warn(news, "One value needs correcting; it is marked.");
    fieldError(input, plainWords(err.message, input, err.field));
    return;
  }
  const advice = {
    401: "Give the server's API token.",
    404: "It may have been removed; reload the page.",
    409: "Wait until it is ready, then try again.",
    413: "The request is too large.",
    429: "The server is busy; try again in a few seconds.",
  }[err.status] ?? (err.status >= 500 ? "Try again; if it persists, see the server's log." : "");
  warn(news, `${sentence(plainWords(err.message))} ${advice}`.trim());
}

function warn(news, text) {
  say(news, text);
  news.className = "bad";
}

function say(news, text) {
  news.textContent = text;
  news.className = "";
  // The news of an action is shown where the user acted: brought into view if it is below the fold.
  news.closest(".status")?.scrollIntoView({ block: "nearest" });
}

// ---------------------------------------------------------------- views, as ARIA tabs
const TABS = ["tab-plan", "tab-cost", "tab-capability", "tab-design"];
function showView(which, focus = false) {
  for (const tab of TABS) {
    const on = tab === which;
    $(tab).setAttribute("aria-selected", String(on));
    $(tab).tabIndex = on ? 0 : -1;
    $($(tab).getAttribute("aria-controls")).hidden = !on;
  }
  if (focus) $(which).focus();
}
for (const tab of TABS) $(tab).onclick = () => showView(tab);
$("tabs").onkeydown = (ev) => {
  const k = TABS.indexOf(document.activeElement?.id);
  if (k < 0) return;
  const next = { ArrowRight: (k + 1) % TABS.length, ArrowLeft: (k + TABS.length - 1) % TABS.length, Home: 0, End: TABS.length - 1 }[ev.key];
  if (next === undefined) return;
  ev.preventDefault();
  showView(TABS[next], true);
};

// ---------------------------------------------------------------- plan a mix
/** "±0.1146 °" or "−0.25 … 0.5 kg": a characteristic's specification limits in its unit. */
function limits(c) {
  const u = UNIT[c.unit] ?? c.unit;
  return c.lsl === -c.usl ? `±${c.usl} ${u}` : `${fmt(c.lsl, 4)} … ${fmt(c.usl, 4)} ${u}`;
}

/** Sets the design being planned: its characteristics become the rows of every form. */
function useCharacteristics(list) {
  CHARS = list;
  STEPS = list.map((c) => c.name);
  for (const c of list) STEP_LABEL[c.name] = c.label;
}

function buildQualityGrid() {
  const grid = $("quality-grid");
  grid.replaceChildren();
  for (const c of CHARS) {
    const step = c.name;
    const sel = el("select", { id: `q-${step}`, dataField: `mix.${step}` });
    for (const [v, t] of [["LQ", "LQ (Cp 0.8335)"], ["SQ", "SQ (Cp 1.165)"], ["HQ", "HQ (Cp 1.835)"], ["none", "no error"], ["custom", "custom Cp"]]) sel.append(el("option", { value: v, text: t }));
    const cp = el("input", { id: `cp-${step}`, type: "number", step: "any", value: "1.0", class: "cp", "aria-label": `${c.label}: custom Cp`, dataField: `mix.${step}`, dataRule: "number", dataWords: "a Cp greater than 0, such as 1.33", hidden: "" });
    const cpk = el("input", { id: `cpk-${step}`, type: "number", step: "any", placeholder: "Cpk", class: "cpk", "aria-label": `${c.label}: Cpk (blank: centred)`, dataField: `mix.${step}` });
    // A measured entry takes its mean from the data: no Cpk of its own.
    sel.onchange = () => {
      cp.hidden = sel.value !== "custom";
      cpk.hidden = sel.value === "measured";
      sel.classList.toggle("measured", sel.value === "measured");
    };
    const spec = el("span", { class: "hint spec", dataTestid: "spec-limits", text: limits(c) });
    grid.append(el("div", { class: "field quality" }, el("label", { for: `q-${step}`, text: c.label }), el("div", { class: "row tight" }, sel, cp, cpk, spec)));
  }
}

/** "measured (set 3, Cp 1.10)": a measured entry as the mix editor and the plans show it. */
const measuredText = (m) => `measured (set ${m.set}, Cp ${fmt(m.cp, 2)})`;

/** Makes characteristic `step`'s quality the one measured in set `m` ({set, version, cp, name}). */
function setMeasured(step, m) {
  const sel = $(`q-${step}`);
  let opt = sel.querySelector('option[value="measured"]');
  if (!opt) {
    opt = el("option", { value: "measured" });
    sel.append(opt);
  }
  opt.textContent = measuredText(m);
  Object.assign(sel.dataset, { set: m.set, version: m.version, cp: m.cp, setName: m.name });
  sel.value = "measured";
  sel.onchange();
}

/** The measured entries chosen in the editor: {step: {set, version, cp, name}}. */
function measuredOfForm() {
  const out = {};
  for (const step of STEPS) {
    const sel = $(`q-${step}`);
    if (sel.value === "measured") out[step] = { set: Number(sel.dataset.set), version: Number(sel.dataset.version), cp: Number(sel.dataset.cp), name: sel.dataset.setName };
  }
  return out;
}

/** The mix as typed: a level or a Cp per characteristic, with its Cpk when one is given, or a
 * measured entry ({"measured": set}: the server reads the set's σ and mean). */
function mixFromForm() {
  const mix = {};
  for (const step of STEPS) {
    const v = $(`q-${step}`).value;
    if (v === "measured") {
      mix[step] = { measured: Number($(`q-${step}`).dataset.set) };
      continue;
    }
    const q = v === "custom" ? Number($(`cp-${step}`).value) : v;
    const cpk = $(`cpk-${step}`).value.trim();
    mix[step] = cpk === "" || v === "none" ? q : { [typeof q === "number" ? "cp" : "level"]: q, cpk: Number(cpk) };
  }
  return mix;
}
const num = (id) => ($(id).value.trim() === "" ? NaN : Number($(id).value));

/** The plans on screen: [{id, color, evaluation}], kept (ids and colours) in localStorage. */
const plans = [];
function keepPlans() {
  localStorage.setItem(PLANS_KEY, JSON.stringify({ rocket: rocketId(), plans: plans.map((p) => ({ id: p.id, color: p.color, measured: p.measured ?? {} })) }));
}

/** The plans kept from an earlier visit, read again from the server (a removed one is skipped). */
async function restorePlans() {
  let kept;
  try { kept = JSON.parse(localStorage.getItem(PLANS_KEY) ?? "null"); } catch { kept = null; }
  if (!kept || kept.rocket !== rocketId()) return 0;
  for (const k of kept.plans.slice(0, MAX_PLANS)) {
    try {
      plans.push({ id: k.id, color: k.color, measured: k.measured ?? {}, evaluation: (await api("GET", `/api/evaluations/${k.id}`)).data });
    } catch (err) {
      if (!(err instanceof ApiError) || err.status !== 404) throw err;
    }
  }
  return plans.length;
}

async function evaluate(ev) {
  ev.preventDefault();
  const form = $("plan-form"), news = $("plan-news");
  clearErrors(form);
  if (plans.length >= MAX_PLANS) {
    warn(news, `Up to ${MAX_PLANS} plans are compared at once: remove one from the table (its ✕ button) to add another.`);
    return;
  }
  if (refused(form, news)) return;
  const body = {
    scenario: { aim: { range_m: num("range-m") }, wind: { speed_m_s: num("wind-speed"), from_deg: num("wind-from") } },
    mix: mixFromForm(),
    samples: num("samples"),
    seed: num("seed"),
  };
  if (rocketId()) body.rocket_id = rocketId();
  const measured = measuredOfForm();
  const button = $("evaluate");
  button.disabled = true;
  say(news, `Submitting a plan of ${fmt(body.samples)} rockets…`);
  try {
    const { status, data } = await api("POST", "/api/evaluations", body);
    const id = status === 200 ? data.id : data.evaluation_id;
    if (status === 202) await followJob(data.job.id);
    const e = (await api("GET", `/api/evaluations/${id}`)).data;
    plans.push({ id, evaluation: e, measured, color: COLORS.find((c) => !plans.some((p) => p.color === c)) });
    keepPlans();
    renderPlans();
    const d = e.result.dispersion;
    say(news, `Plan ${plans.length} is in the chart and the table: paper's area ${fmt(d.area_m2)} m², 95 % ellipse ${fmt(d.ellipse95_area_m2)} m².`);
    await showDrivers(body);
  } catch (err) {
    showError(err, form, news);
  } finally {
    button.disabled = false;
    $("plan-progress").hidden = true;
  }
}

async function followJob(jobId) {
  $("plan-progress").hidden = false;
  for (;;) {
    const j = (await api("GET", `/api/jobs/${jobId}`)).data;
    $("plan-progress-bar").value = j.progress;
    const left = j.seconds_left === null || j.seconds_left === undefined ? "" : `, about ${Math.ceil(j.seconds_left)} s left`;
    $("plan-progress-text").textContent = `${fmt(j.samples_done)} of ${fmt(j.samples_total)} rockets${left}`;
    if (j.state === "done") return;
    if (j.state === "failed") throw new ApiError(422, { detail: `the Monte Carlo run failed: ${j.error}` });
    if (j.state === "cancelled") throw new ApiError(409, { detail: "the run was cancelled" });
    await sleep(250);
  }
}

/** One entry of a mix: its quality, or where it was measured (an evaluation keeps only the σ and mean it flew). */
const entryText = (mix, s, measured) => (measured?.[s] ? measuredText(measured[s]) : qualityText(mix[s]));
function mixLabel(mix, measured = {}) {
  return STEPS.filter((s) => mix[s] !== undefined).map((s) => `${s}=${entryText(mix, s, measured)}`).join(", ");
}
/** The mix in short, in the order of the design's characteristics: "LQ / LQ / LQ / SQ". */
function mixShort(mix, measured = {}) {
  return STEPS.map((s) => entryText(mix, s, measured)).join(" / ");
}

// The saved cost table that prices plans: {id, name, version, table}; null until one is saved or opened.
let pricing = null;

/** The cost of a mix by the saved table, when every step's choice is one of its levels. */
function costOf(mix) {
  if (!pricing) return null;
  let total = 0;
  for (const step of STEPS) {
    const levels = pricing.table.steps.find((s) => s.step === step)?.levels ?? [];
    if (typeof mix[step] === "object") return null;
    const q = mix[step];
    const cp = typeof q === "number" ? q : LEVEL_CP[q];
    const l = levels.find((l) => l.level === q) ?? levels.find((l) => cp !== undefined && Math.abs(l.cp - cp) < 1e-9);
    if (!l) return null;
    total += l.cost;
  }
  return total;
}

/** The two areas of the latest plan in one sentence each: what the number is, and the share of its rockets inside. */
function explainAreas() {
  const latest = plans[plans.length - 1];
  if (!latest) return;
  const d = latest.evaluation.result.dispersion;
  const label = `${latest.label ?? `Plan ${plans.length}`}`;
  $("paper-area-says").replaceChildren(el("b", { text: "The paper's area" }),
    ` is the ellipse on the 95 % interval of range and the 95 % interval of drift (π·a·b, their half-widths as semi-axes), the measure the paper compares plans by (solid in the chart). For ${label} it is ${fmt(d.area_m2)} m²`
    + (d.area_share_ci95 ? ` and holds ${pct(d.area_share)} of its rockets [95 % CI ${pct(d.area_share_ci95[0])}, ${pct(d.area_share_ci95[1])}]: fewer than 95 %.` : "."));
  $("ellipse95-says").replaceChildren(el("b", { text: "The 95 % ellipse" }),
    ` is the ellipse of the impacts' spread that holds 95 % of the rockets (dashed). For ${label} it is ${fmt(d.ellipse95_area_m2)} m²`
    + (d.ellipse95_share_ci95 ? ` and holds 95 % of its rockets; of further rockets it would hold ${pct(d.ellipse95_share_ci95[0])} to ${pct(d.ellipse95_share_ci95[1])} (95 % interval).` : "."));
}

function renderPlans() {
  $("plans-pricing").textContent = pricing
    ? `Costs by the saved cost table “${pricing.name}”, version ${pricing.version} (on Costs and the optimum).`
    : "No cost table is saved yet: save one on Costs and the optimum to price the plans.";
  $("cost-head").textContent = pricing ? `Cost, ${pricing.table.currency} (v${pricing.version})` : "Cost";
  const tbody = $("plans").querySelector("tbody");
  tbody.replaceChildren();
  plans.forEach((p, k) => { p.label = `Plan ${k + 1}`; });
  explainAreas();
  plans.forEach((p, k) => {
    p.label = `Plan ${k + 1}`;
    const d = p.evaluation.result.dispersion;
    const cost = costOf(p.evaluation.request.mix);
    const remove = el("button", { type: "button", class: "plain", "aria-label": `Remove plan ${k + 1}`, text: "✕" });
    remove.onclick = () => {
      plans.splice(plans.indexOf(p), 1);
      keepPlans();
      renderPlans();
    };
    const csv = el("button", { type: "button", class: "plain small", dataTestid: "impacts-csv", "aria-label": `Download the impacts of plan ${k + 1} as CSV`, text: "CSV" });
    csv.onclick = () => apiBlob(`/api/evaluations/${p.id}`, "text/csv").then((b) => saveBlob(b, `impacts-evaluation-${p.id}.csv`)).catch((err) => showError(err, $("plan-form"), $("plan-news")));
    const report = el("button", { type: "button", class: "plain small", dataTestid: "plan-report", "aria-label": `Printable report of plan ${k + 1}`, text: "Report" });
    report.onclick = () => window.open(planReportUrl(p), "_blank");
    tbody.append(
      el("tr", { dataTestid: "plan-row", dataEvaluation: p.id },
        el("td", {}, el("span", { class: "swatch", style: `background:${p.color}` }), p.label),
        el("td", { class: "plan-mix", dataTestid: "plan-mix", title: mixLabel(p.evaluation.request.mix, p.measured), text: mixShort(p.evaluation.request.mix, p.measured) }),
        el("td", { class: "num", dataTestid: "plan-area", dataValue: d.area_m2 }, fmt(d.area_m2), el("div", { class: "ci", text: `[${fmt(d.area_ci95_m2[0])}, ${fmt(d.area_ci95_m2[1])}]` })),
        el("td", { class: "num", dataTestid: "plan-ellipse", dataValue: d.ellipse95_area_m2, text: fmt(d.ellipse95_area_m2) }),
        el("td", { class: "num", dataTestid: "plan-cost", dataValue: cost ?? "", dataTableVersion: pricing?.version ?? "", text: cost === null ? "—" : `${fmt(cost, 2)} ${pricing.table.currency}` }),
        el("td", { class: "num" }, el("div", { text: `range ${fmt(d.range.sd_m, 1)}` }), el("div", { text: `drift ${fmt(d.drift.sd_m, 1)}` })),
        el("td", { class: "num" }, el("div", { text: `range ${fmt(d.range.pi95_m[0])} … ${fmt(d.range.pi95_m[1])}` }), el("div", { text: `drift ${fmt(d.drift.pi95_m[0], 1)} … ${fmt(d.drift.pi95_m[1], 1)}` })),
        el("td", { class: "export" }, csv, " ", report),
        el("td", {}, remove)));
  });
  drawScatter($("scatter"), plans);
}

/** The report of a plan: the evaluation, and the sets its measured entries came from (step:set:version). */
function planReportUrl(p) {
  const q = new URLSearchParams({ evaluation: p.id });
  const m = Object.entries(p.measured ?? {}).map(([step, x]) => `${step}:${x.set}:${x.version}`);
  if (m.length) q.set("measured", m.join(","));
  return `report.html?${q}`;
}

/**
 * What drives a plan's dispersion: its contributions on the linear surface of its rocket and
 * scenario. Measured entries are sent as such (`measured` {step: {set, version}}, for a plan read
 * again, whose evaluation kept only the σ and mean it flew), so the prediction carries their
 * uncertainty.
 */
async function showDrivers(body, measured = {}) {
  const surface = { scenario: body.scenario, method: "linear" };
  if (body.rocket_id) surface.rocket_id = body.rocket_id;
  const s = (await api("POST", "/api/surfaces", surface)).data;
  if (s.state !== "done") return;
  const mix = { ...body.mix };
  for (const [step, m] of Object.entries(measured)) mix[step] = { measured: m.set, version: m.version };
  const t = (await api("POST", `/api/surfaces/${s.id}/contributions`, { mix })).data;
  drawDrivers($("drivers"), t.contributions, STEP_LABEL);
  showPrediction(t);
}

/** The prediction on the surface, with the interval the measured parts' uncertainty gives it. */
function showPrediction(t) {
  const box = $("prediction"), u = t.uncertainty;
  box.hidden = !u;
  if (!u) return box.replaceChildren();
  const terms = u.terms.map((x) => `${x.characteristic}: ${x.n} parts, ${pct(x.share, 0)} of that uncertainty`).join("; ");
  const si = u.surface_interval;
  box.replaceChildren(el("b", { text: "The latest plan on the linear surface: " }), `paper's area ${fmt(u.area_m2)} m², `,
    el("span", { dataTestid: "prediction-interval", dataLow: u.interval.low, dataHigh: u.interval.high, text: `95 % interval [${fmt(u.interval.low)}, ${fmt(u.interval.high)}] m²` }),
    ` with the uncertainty of the measured parts (${terms})` + (si ? `; the surface's own error alone gives [${fmt(si.low)}, ${fmt(si.high)}] m².` : "."));
}

// ---------------------------------------------------------------- costs and the optimum
function levelRow(stepIdx, lvlIdx, l) {
  const id = (f) => `lvl-${stepIdx}-${lvlIdx}-${f}`;
  const field = (f) => `table.steps[${stepIdx}].levels[${lvlIdx}].${f}`;
  const name = `${STEP_LABEL[STEPS[stepIdx]]}, level ${lvlIdx + 1}`;
  const row = el("div", { class: "level-row" },
    el("input", { id: id("level"), type: "text", value: l.level, dataField: field("level"), "aria-label": `${name}: name` }),
    el("input", { id: id("cp"), type: "number", step: "any", value: l.cp, dataField: field("cp"), dataRule: "number", dataWords: "a Cp greater than 0, such as 1.33", "aria-label": `${name}: Cp` }),
    el("input", { id: id("cpk"), type: "number", step: "any", value: l.cpk ?? "", placeholder: "centred", dataField: field("cpk"), "aria-label": `${name}: Cpk (blank: centred)` }),
    el("input", { id: id("cost"), type: "number", step: "any", value: l.cost, dataField: field("cost"), dataRule: "number", dataWords: "a cost per rocket, 0 or more", "aria-label": `${name}: cost per rocket` }));
  const remove = el("button", { type: "button", class: "plain", "aria-label": `Remove level ${l.level} of ${STEPS[stepIdx]}`, text: "✕" });
  remove.onclick = () => {
    const t = tableFromForm();
    t.steps[stepIdx].levels.splice(lvlIdx, 1);
    renderLevels(t);
  };
  row.append(remove);
  return row;
}

function renderLevels(table) {
  const grid = $("levels-grid");
  grid.replaceChildren();
  $("currency").value = table.currency;
  STEPS.forEach((step, i) => {
    const levels = table.steps.find((s) => s.step === step)?.levels ?? [];
    const head = el("div", { class: "level-head", "aria-hidden": "true" }, el("span", { text: "Level" }), el("span", { text: "Cp" }), el("span", { text: "Cpk" }), el("span", { text: `Cost, ${table.currency}` }));
    const box = el("div", { class: "step-levels", dataStep: step }, el("h3", { text: STEP_LABEL[step] }, el("span", { class: "hint", text: ` (${limits(CHARS[i])})` })), head);
    levels.forEach((l, j) => box.append(levelRow(i, j, l)));
    const add = el("button", { type: "button", class: "plain", text: "Add a level" });
    add.onclick = () => {
      const t = tableFromForm();
      t.steps[i].levels.push({ level: "new", cp: 1.0, cost: 0 });
      renderLevels(t);
    };
    box.append(add);
    grid.append(box);
  });
}

/** The table as typed (numbers as typed; the server checks them). */
function tableFromForm() {
  return {
    currency: $("currency").value,
    steps: STEPS.map((step, i) => ({
      step,
      levels: [...document.querySelectorAll(`.step-levels[data-step="${step}"] .level-row`)].map((_, j) => {
        const l = { level: $(`lvl-${i}-${j}-level`).value, cp: Number($(`lvl-${i}-${j}-cp`).value), cost: Number($(`lvl-${i}-${j}-cost`).value) };
        const cpk = $(`lvl-${i}-${j}-cpk`).value.trim();
        if (cpk !== "") l.cpk = Number(cpk);
        return l;
      }),
    })),
  };
}

/** Whether a stored table prices exactly the design's characteristics. */
const fitsDesign = (table) => table.steps.map((s) => s.step).sort().join(",") === [...STEPS].sort().join(",");

async function loadTables(select) {
  const tables = await listAll("/api/cost-tables", "cost_tables");
  const sel = $("cost-table");
  sel.replaceChildren(el("option", { value: "", text: "(a new table)" }));
  for (const t of tables) sel.append(el("option", { value: t.id, text: `${t.name} (version ${t.version})` }));
  if (select !== undefined) sel.value = String(select);
  return tables;
}

/** Opens the table chosen in the list (a new one from the example when none is). */
async function openTable() {
  const form = $("table-form"), status = $("table-status");
  clearErrors(form);
  const id = $("cost-table").value;
  try {
    if (!id) {
      const t = await exampleTable();
      renderLevels(t);
      $("versions").replaceChildren();
      say(status, t.fromExample ? "A new table, from the example: save it to price plans and solve goals." : "A new table: give each level's Cp and cost, then save it.");
      pricing = null;
    } else {
      const { data } = await api("GET", `/api/cost-tables/${id}`);
      pricing = { id: data.id, name: data.name, version: data.version, table: data.table };
      $("table-name").value = data.name;
      renderLevels(data.table);
      say(status, `Version ${data.version} of ${when(data.created_at)}.`);
      await loadVersions(id);
    }
    renderPlans();
  } catch (err) {
    showError(err, form, status);
  }
}

/** A starting table for the design: the example's for the two example designs, otherwise the three
 * standard levels of each characteristic at no cost, to be filled in. */
async function exampleTable() {
  for (const file of ["examples/cost-table.json", "examples/eight-characteristics-costs.json"]) {
    const t = await (await fetch(file)).json();
    if (fitsDesign(t)) return { ...t, fromExample: true };
  }
  return { currency: "EUR", steps: STEPS.map((step) => ({ step, levels: Object.entries(LEVEL_CP).map(([level, cp]) => ({ level, cp, cost: 0 })) })) };
}

/** A table from a file, CSV (characteristic,level,cp,cost[,cpk][,currency]) or JSON, stored as a
 * new table named after the file; the server checks it and names the line of a bad row. */
async function loadTableFile() {
  const form = $("table-form"), status = $("table-status");
  clearErrors(form);
  const file = $("table-file").files[0];
  if (!file) return;
  try {
    const text = await file.text();
    const name = file.name.replace(/\.(csv|json)$/i, "");
    let data;
    if (/\.json$/i.test(file.name)) {
      data = (await api("POST", "/api/cost-tables", { name, table: JSON.parse(text) })).data;
    } else {
      const q = new URLSearchParams({ name, currency: $("currency").value });
      data = (await apiText("POST", `/api/cost-tables?${q}`, text, "text/csv")).data;
    }
    await loadTables(data.id);
    await openTable();
    say(status, `Loaded ${file.name} as version ${data.version} of “${data.name}”.`);
  } catch (err) {
    showError(err, form, status);
  } finally {
    $("table-file").value = "";
  }
}

/** The stored table as a CSV file. */
async function downloadTable() {
  const form = $("table-form"), status = $("table-status");
  clearErrors(form);
  const id = $("cost-table").value;
  if (!id) {
    warn(status, "Save the cost table first; then it can be downloaded as CSV.");
    return;
  }
  try {
    saveBlob(await apiBlob(`/api/cost-tables/${id}`, "text/csv"), `${$("table-name").value || "cost-table"}.csv`);
  } catch (err) {
    showError(err, form, status);
  }
}

async function loadVersions(id) {
  const { data } = await api("GET", `/api/cost-tables/${id}/versions`);
  $("versions").replaceChildren(...data.versions.map((v) => el("li", { text: `version ${v.version}, ${when(v.created_at)}: ` + v.table.steps.map((s) => `${s.step} ` + s.levels.map((l) => `${l.level} ${fmt(l.cost, 2)}`).join("/")).join("; ") })));
}

async function saveTable(ev) {
  ev.preventDefault();
  const form = $("table-form"), status = $("table-status");
  clearErrors(form);
  if (refused(form, status)) return;
  const table = tableFromForm();
  const id = $("cost-table").value;
  const button = $("save-table");
  button.disabled = true;
  try {
    const { data } = id ? await api("PUT", `/api/cost-tables/${id}`, { table }) : await api("POST", "/api/cost-tables", { name: $("table-name").value, table });
    pricing = { id: data.id, name: data.name, version: data.version, table: data.table };
    await loadTables(data.id);
    await loadVersions(data.id);
    // The goals on the table are solved again by the server's duty pass, after this answer.
    const toSolve = data.goals_to_solve ?? [];
    say(status, `Saved as version ${data.version}.` + (toSolve.length ? ` ${toSolve.length} goal(s) on it are being solved again.` : ""));
    renderPlans();
    if (currentGoal && toSolve.includes(currentGoal)) {
      await solvedOn(currentGoal, data.version);
      say(status, `Saved as version ${data.version}. ${toSolve.length} goal(s) on it solved again.`);
      await showGoal(currentGoal);
    }
  } catch (err) {
    showError(err, form, status);
  } finally {
    button.disabled = false;
  }
}

let currentGoal = null;
// The goal whose solution is on screen (its charts' exports say so).
let shownGoal = null;

async function loadGoals(select) {
  const goals = await listAll("/api/optimisations", "optimisations");
  const sel = $("goal");
  sel.replaceChildren(el("option", { value: "", text: "(a new goal)" }));
  for (const g of goals) sel.append(el("option", { value: g.id, text: `${g.name} (table ${g.cost_table_id})` }));
  if (select !== undefined) sel.value = String(select);
}

const AREA_SAYS = {
  paper: "The paper's area: the ellipse on the 95 % interval of range and the 95 % interval of drift (π·a·b), the measure the paper compares plans by; it holds fewer than 95 % of the rockets.",
  ellipse95: "The 95 % ellipse: the ellipse of the impacts' spread that holds 95 % of the rockets.",
};
const explainAreaKind = () => ($("area-kind-says").textContent = AREA_SAYS[$("area-kind").value]);

// ---------------------------------------------------------------- the requirement sheet editor
// A sheet goal: requirements (a kind and its limit, in every condition or in those named) and the
// conditions (a range, a site altitude) they must hold in. The rows are rebuilt from what is typed
// (sheetFromForm) whenever one is added or removed or a kind changes, as the cost table's are.
const SPREAD = ["sd_range", "sd_deflection", "pe_range", "pe_deflection"];
/** A new requirement of `kind` with a limit to start from. */
function newRequirement(kind, conds = "") {
  const limit = { pe_range: "0.0055", pe_deflection: "0.003", sd_range: "0.008", sd_deflection: "0.0045", cep: "60", paper_area: "60000", ellipse95_area: "100000", box: "0.9", circle: "0.9" }[kind];
  return { kind, limit, per: SPREAD.includes(kind) ? "range" : "m", length: "400", width: "200", biasR: "", biasD: "", radius: "150", conds };
}
const GOAL_KIND_SAYS = {
  area: "The cheapest mix whose predicted area at the scenario's range stays within the target.",
  sheet: "The cheapest mix that meets every requirement in every condition it holds in; the confirming run flies the condition that binds.",
};
function showGoalKind() {
  const sheet = $("goal-kind").value === "sheet";
  $("area-fields").hidden = sheet;
  $("sheet-fields").hidden = !sheet;
  $("goal-kind-says").textContent = GOAL_KIND_SAYS[$("goal-kind").value];
}

/** The sheet as typed: every field's text as it stands. */
function sheetFromForm() {
  const v = (id) => $(id)?.value ?? "";
  const conditions = [...$("conditions-list").children].map((_, i) => ({ name: v(`cond-${i}-name`), range: v(`cond-${i}-range`), alt: v(`cond-${i}-alt`) }));
  const requirements = [...$("requirements-list").children].map((_, i) => {
    const f = (name) => v(`req-${i}-${name}`);
    return { kind: f("kind"), limit: f("limit"), per: f("per") || "m", length: f("length"), width: f("width"), biasR: f("bias-r"), biasD: f("bias-d"), radius: f("radius"), conds: f("conds") };
  });
  return { conditions, requirements };
}

function renderSheet(sheet) {
  $("conditions-list").replaceChildren(...sheet.conditions.map(conditionRow));
  $("requirements-list").replaceChildren(...sheet.requirements.map(requirementRow));
}

/** Changes the sheet as typed and rebuilds its rows, keeping the focus where it was. */
function editSheet(change) {
  const focused = document.activeElement?.id;
  const sheet = sheetFromForm();
  change(sheet);
  renderSheet(sheet);
  if (focused && $(focused)) $(focused).focus();
}

function removeButton(label, remove) {
  const b = el("button", { type: "button", class: "plain", "aria-label": label, text: "✕" });
  b.onclick = () => editSheet(remove);
  return b;
}

function conditionRow(c, i) {
  const id = (f) => `cond-${i}-${f}`, at = `conditions[${i}]`, n = `Condition ${i + 1}`;
  return el("div", { class: "field sheet-row", dataTestid: "condition-row" },
    el("label", { for: id("name"), text: n }),
    el("div", { class: "row tight" },
      el("input", { id: id("name"), type: "text", value: c.name, placeholder: "its range in km", dataField: `${at}.name`, "aria-label": `${n}: name (blank: its range in km)` }),
      el("input", { id: id("range"), type: "number", step: "any", value: c.range, dataField: `${at}.range_m`, dataRule: "number", dataWords: "the condition's range in metres", "aria-label": `${n}: range, m` }),
      el("span", { class: "hint", text: "m, altitude" }),
      el("input", { id: id("alt"), type: "number", step: "any", value: c.alt, placeholder: "0", dataField: `${at}.site_altitude_m`, dataRule: "number-or-blank", dataWords: "the site's altitude in metres, or blank for the scenario's", "aria-label": `${n}: site altitude, m (blank: the scenario's)` }),
      el("span", { class: "hint", text: "m" }),
      removeButton(`Remove condition ${i + 1}`, (s) => s.conditions.splice(i, 1))));
}

function requirementRow(q, i) {
  const id = (f) => `req-${i}-${f}`, at = `requirements[${i}]`, n = `Requirement ${i + 1}`;
  const prob = PROBABILITY.includes(q.kind), spread = SPREAD.includes(q.kind);
  const number = (f, value, field, words, label, rule = "number") =>
    el("input", { id: id(f), type: "number", step: "any", value, dataField: `${at}.${field}`, dataRule: rule, dataWords: words, "aria-label": `${n}: ${label}` });
  const kind = el("select", { id: id("kind"), dataField: `${at}.kind`, "aria-label": `${n}: kind` });
  for (const [k, t] of Object.entries(REQ_KINDS)) kind.append(el("option", { value: k, text: t }));
  kind.value = q.kind;
  kind.onchange = () => editSheet((s) => (s.requirements[i] = newRequirement(kind.value, s.requirements[i].conds)));
  const limitField = prob ? "min_probability" : spread && q.per === "range" ? "max_fraction_of_range" : "max";
  const limit = number("limit", q.limit, limitField, prob ? "the least probability, above 0.5 and below 1" : "the largest value allowed",
    prob ? "least probability" : "largest value allowed");
  let unit = el("span", { class: "hint", text: kindUnit(q.kind) === "probability" ? "" : kindUnit(q.kind) });
  if (spread) {
    unit = el("select", { id: id("per"), "aria-label": `${n}: unit of the limit` }, el("option", { value: "m", text: "m" }), el("option", { value: "range", text: "× range" }));
    unit.value = q.per;
    // In metres the limit is `max`; per range, `max_fraction_of_range`.
    unit.onchange = () => (limit.dataset.field = `${at}.${unit.value === "range" ? "max_fraction_of_range" : "max"}`);
  }
  const lines = [el("div", { class: "row tight" }, kind, el("span", { text: prob ? "≥" : "≤" }), limit, unit, removeButton(`Remove requirement ${i + 1}`, (s) => s.requirements.splice(i, 1)))];
  if (q.kind === "box") {
    lines.push(el("div", { class: "row tight" },
      el("span", { class: "hint", text: "box" }),
      number("length", q.length, "length_m", "the box's length in range, m", "box length in range, m"),
      el("span", { class: "hint", text: "×" }),
      number("width", q.width, "width_m", "the box's width in deflection, m", "box width in deflection, m"),
      el("span", { class: "hint", text: "m, mean point off by" }),
      number("bias-r", q.biasR, "bias_m", "the mean point's offset in range, m (blank: none)", "mean point's offset in range, m (blank: none)", "number-or-blank"),
      number("bias-d", q.biasD, "bias_m", "the mean point's offset in deflection, m (blank: none)", "mean point's offset in deflection, m (blank: none)", "number-or-blank"),
      el("span", { class: "hint", text: "m" })));
  }
  if (q.kind === "circle") {
    lines.push(el("div", { class: "row tight" }, el("span", { class: "hint", text: "disk of radius" }), number("radius", q.radius, "radius_m", "the disk's radius, m", "disk radius, m"), el("span", { class: "hint", text: "m" })));
  }
  lines.push(el("div", { class: "row tight" }, el("span", { class: "hint", text: "holds in" }),
    el("input", { id: id("conds"), type: "text", value: q.conds, placeholder: "all conditions", dataField: `${at}.conditions`, "aria-label": `${n}: the conditions it holds in, by name, separated by commas (blank: all)` })));
  return el("div", { class: "field sheet-row", dataTestid: "requirement-row" }, el("label", { for: id("kind"), text: n }), ...lines);
}

/** The sheet's part of a goal's body: its conditions and requirements, numbers as typed. */
function sheetBody(sheet) {
  const given = (s) => s.trim() !== "";
  const conditions = sheet.conditions.map((c) => {
    const out = { range_m: Number(c.range) };
    if (given(c.name)) out.name = c.name.trim();
    if (given(c.alt)) out.site_altitude_m = Number(c.alt);
    return out;
  });
  const requirements = sheet.requirements.map((q) => {
    const out = { kind: q.kind };
    if (PROBABILITY.includes(q.kind)) out.min_probability = Number(q.limit);
    else if (SPREAD.includes(q.kind) && q.per === "range") out.max_fraction_of_range = Number(q.limit);
    else out.max = Number(q.limit);
    if (q.kind === "box") {
      out.length_m = Number(q.length);
      out.width_m = Number(q.width);
      if (given(q.biasR) || given(q.biasD)) out.bias_m = [Number(q.biasR || 0), Number(q.biasD || 0)];
    }
    if (q.kind === "circle") out.radius_m = Number(q.radius);
    const names = q.conds.split(",").map((x) => x.trim()).filter(given);
    if (names.length) out.conditions = names;
    return out;
  });
  return { conditions, requirements };
}

async function solve(ev) {
  ev.preventDefault();
  const form = $("goal-form"), news = $("solve-news");
  clearErrors(form);
  const tableId = $("cost-table").value;
  if (!tableId) {
    warn(news, "Save the cost table first (above): a goal is solved on a stored table, and again on each new version.");
    $("save-table").focus();
    return;
  }
  const sheet = $("goal-kind").value === "sheet" ? sheetFromForm() : null;
  if (sheet && (!sheet.conditions.length || !sheet.requirements.length)) {
    warn(news, "A sheet needs at least one condition and one requirement: add them above.");
    return;
  }
  if (refused(form, news)) return;
  const body = sheet ? sheetGoalBody(Number(tableId), sheet) : {
    cost_table_id: Number(tableId),
    target_area_m2: num("target-area"),
    area_kind: $("area-kind").value,
    method: $("surface-method").value,
    samples: num("goal-samples"),
    name: `${fmt(num("target-area"))} m² on ${$("table-name").value}`,
  };
  if (rocketId()) body.rocket_id = rocketId();
  if ($("use-confidence").checked && !sheet) body.confidence = num("confidence");
  if ($("confirm-seed").value.trim() !== "") body.confirm_seed = num("confirm-seed");
  const button = $("solve");
  button.disabled = true;
  say(news, "Submitting the goal…");
  try {
    const { data } = await api("POST", "/api/optimisations", body);
    currentGoal = data.id;
    await loadGoals(data.id);
    await showGoal(data.id);
  } catch (err) {
    showError(err, form, news);
  } finally {
    button.disabled = false;
  }
}

/** A sheet goal's body: its conditions and requirements, on the surface chosen below them. */
function sheetGoalBody(tableId, sheet) {
  const { conditions, requirements } = sheetBody(sheet);
  const where = conditions.map((c) => c.name ?? `${c.range_m / 1000} km`).join(", ");
  const name = `${requirements.map((q) => REQ_KINDS[q.kind]).join(", ")} at ${where} on ${$("table-name").value}`;
  return {
    cost_table_id: tableId,
    conditions,
    requirements,
    method: $("surface-method").value,
    samples: num("goal-samples"),
    name: name.length > 200 ? name.slice(0, 199) + "…" : name,
  };
}

/** Waits (up to a minute) until goal `id`'s solution is one on cost table version `version`. */
async function solvedOn(id, version) {
  for (let i = 0; i < 240; i++) {
    const g = (await api("GET", `/api/optimisations/${id}`)).data;
    if ((g.solution?.cost_table_version ?? 0) >= version) return;
    await sleep(250);
  }
}

/** Reads a goal until it is solved and its confirming run is done, telling each state under Solve. */
async function showGoal(id) {
  currentGoal = id;
  const box = $("goal-progress"), news = $("solve-news");
  for (;;) {
    const g = (await api("GET", `/api/optimisations/${id}`)).data;
    if (g.state !== "solved") {
      box.hidden = false;
      $("goal-progress-bar").max = Math.max(g.surface.runs_total, 1);
      $("goal-progress-bar").value = g.surface.runs_done;
      $("goal-progress-text").textContent = `${g.surface.runs_done} of ${g.surface.runs_total} runs`;
      if (!news.textContent.startsWith("Building")) say(news, "Building the dispersion surface: one Monte Carlo run per characteristic and level.");
      await sleep(400);
      continue;
    }
    box.hidden = true;
    renderSolution(g);
    await renderHistory(id);
    const conf = g.solution.confirmation, c = conf.state;
    say(news, solvedNews(g));
    // A run that shows the target missed makes the next round's version: follow it.
    const roundDue = c === "done" && conf.verdict?.missed_at_95 && g.solution.round < 3;
    if (!roundDue && (c === "done" || c === "failed" || c === "cancelled" || c === "not_submitted")) return;
    await sleep(500);
  }
}

/** One line under Solve: what was found, and where the confirming run stands. */
function solvedNews(g) {
  const v = g.solution, r = v.result, c = v.confirmation;
  if (r.plan) return sheetNews(g);
  const found = r.feasible
    ? `Solved (version ${v.version}): ${fmt(r.cost, 2)} ${r.currency} per rocket, predicted area ${fmt(r.area_m2)} m² against ${fmt(r.target_area_m2)} m².`
    : `No mix meets ${fmt(r.target_area_m2)} m²; the smallest reachable is ${fmt(r.smallest_area_m2)} m².`;
  const run = c.state === "done" ? ` Confirming run: ${fmt(c.verdict?.area_m2 ?? c.area_m2)} m².` : c.state === "not_submitted" ? "" : " The confirming Monte Carlo run is under way.";
  return found + run + " The details are in the solution.";
}

/** "Proved optimal" in one line: what the proof covers. */
function optimalSentence(r, v, tableId) {
  const table = pricing && pricing.id === tableId ? `“${pricing.name}” ` : "";
  const area = r.area_kind === "ellipse95" ? "95 % ellipse" : "paper's area";
  if (!r.feasible) return `No mix from cost table ${table}version ${v.cost_table_version} meets the target on this dispersion surface; shown is the cheapest of those with the smallest area.`;
  return r.proved_optimal
    ? `Proved optimal: no other mix of the levels in cost table ${table}version ${v.cost_table_version} costs less and keeps the predicted ${area} within the target, on this dispersion surface.`
    : `Not proved optimal: the best mix found is within ${fmt(100 * r.gap, 2)} % of the proved lower bound.`;
}

function renderSolution(g) {
  shownGoal = g;
  const v = g.solution, r = v.result;
  $("solution").hidden = false;
  showSheetParts(Boolean(r.plan));
  if (r.plan) return renderSheetSolution(g);
  $("solution-title").textContent = "The cheapest mix";
  $("solution-version").textContent = `version ${v.version} (${v.reason.replace(/_/g, " ")}, cost table version ${v.cost_table_version})`;
  const cur = r.currency;
  const summary = r.feasible
    ? `Cost ${fmt(r.cost, 2)} ${cur} per rocket; predicted area ${fmt(r.area_m2)} m² [95 % CI ${fmt(r.area_ci95_m2[0])}, ${fmt(r.area_ci95_m2[1])}] against the target ${fmt(r.target_area_m2)} m².`
    : `No mix meets ${fmt(r.target_area_m2)} m²: the smallest area any mix reaches is ${fmt(r.smallest_area_m2)} m², and the cheapest mix that reaches it costs ${fmt(r.cost, 2)} ${cur}. Raise the target, or offer better levels.`;
  $("solution-summary").replaceChildren(el("span", { dataTestid: "solution-cost", dataValue: r.cost, text: summary }));
  $("solution-optimal").textContent = optimalSentence(r, v, g.cost_table_id);
  const c = r.certificate;
  const proof = [
    ["Lower bound", `${fmt(r.lower_bound, 2)} ${cur} (gap ${fmt(100 * r.gap, 4)} %)`],
    ["Search", `${c.nodes_explored} nodes, ${c.relaxations_solved} relaxations solved, root bound ${fmt(c.root_bound, 2)} ${cur}`],
    ["Method", c.method],
    ["Surface", r.surface_method === "linear" ? "linear (impact derivatives): the mix is optimal for this surface; the confirming run judges it on the rockets" : "Monte Carlo: the mix is optimal for this surface; the confirming run judges it on the rockets"],
  ];
  $("proof-facts").replaceChildren(...proof.flatMap(([k, val]) => [el("dt", { text: k }), el("dd", { dataTestid: `proof-${k.toLowerCase().replace(/[^a-z]+/g, "-")}`, text: val })]));
  const tbody = $("solution-mix").querySelector("tbody");
  tbody.replaceChildren();
  for (const step of STEPS.filter((s) => r.mix[s] !== undefined)) {
    const m = r.marginals.find((x) => x.step === step) ?? {};
    tbody.append(el("tr", { dataStep: step },
      el("th", { scope: "row", text: STEP_LABEL[step] }),
      el("td", { dataTestid: "mix-level", text: r.mix[step] }),
      el("td", { class: "num", text: fmt(r.mix_cp[step], 4) }),
      el("td", { text: m.to_level ?? "top level" }),
      el("td", { class: "num", text: m.extra_cost === null || m.extra_cost === undefined ? "—" : `${fmt(m.extra_cost, 2)} ${cur}` }),
      el("td", { class: "num", text: fmt(m.area_saved_m2) }),
      el("td", { class: "num", text: m.cost_per_m2 === null || m.cost_per_m2 === undefined ? "—" : `${fmt(m.cost_per_m2, 4)} ${cur}/m²` })));
  }
  const facts = [
    ["Runner-up", r.runner_up ? `${mixLabel(r.runner_up.mix)}: ${fmt(r.runner_up.cost, 2)} ${cur} (+${fmt(r.runner_up.margin, 2)}), area ${fmt(r.runner_up.area_m2)} m²` : "none"],
    ["Continuous optimum", r.continuous.cost === null ? r.continuous.status : `${fmt(r.continuous.cost, 2)} ${cur} at Cp ` + STEPS.filter((s) => r.continuous.cp[s] !== undefined).map((s) => `${s} ${fmt(r.continuous.cp[s], 3)}`).join(", ")],
    ["95 % ellipse", `${fmt(r.predicted.ellipse95_area_m2)} m² [95 % CI ${fmt(r.predicted.ellipse95_area_ci95_m2[0])}, ${fmt(r.predicted.ellipse95_area_ci95_m2[1])}]: the predicted ellipse that holds 95 % of the rockets`
      + (r.predicted.paper_area_share ? `; the paper's area holds ${pct(r.predicted.paper_area_share)} of them` : "")],
    ["Corrections", (r.correction ? `corrected by confirming runs (round ${r.correction.round}: range variance ×${fmt(r.correction.range_variance_scale, 3)}, drift ×${fmt(r.correction.drift_variance_scale, 3)})` : "none")
      + (r.sampling ? (r.sampling.runner_up_could_overtake ? "; within its sampling error the chosen mix may miss the target (the runner-up could overtake)" : "; its sampling error cannot change the choice") : "")],
    ["Confirming Monte Carlo", confirmationText(v.confirmation)],
  ];
  drawDrivers($("solution-drivers"), r.contributions ?? [], STEP_LABEL);
  $("solution-facts").replaceChildren(...facts.flatMap(([k, val]) => [el("dt", { text: k }), el("dd", { dataTestid: `fact-${k.toLowerCase().replace(/[^a-z0-9]+/g, "-")}`, text: val })]));
  drawTradeoff($("tradeoff"), r, mixLabel);
  $("open-report").onclick = () => window.open(`report.html?goal=${g.id}&version=${v.version}`, "_blank");
}

// ---------------------------------------------------------------- a sheet goal's answer
/** Shows the parts of the solution for a sheet goal (its table) or for an area goal (the area's marginals and charts). */
function showSheetParts(sheet) {
  $("sheet-answer").hidden = !sheet;
  for (const part of [$("solution-mix").closest(".table-wrap"), $("solution-drivers-figure"), $("tradeoff-figure")]) part.hidden = sheet;
}



/** The sheet goal's rows (its requirements, or a budget's one measure), its cells and its conditions. */
function sheetParts(g) {
  const r = g.solution.result, req = g.request, budget = r.plan === "budget";
  const cells = (budget ? r.budget : r.sheet).cells;
  const conditions = req.conditions?.length ? req.conditions : [...new Set(cells.map((c) => c.condition))].map((name) => ({ name }));
  return { budget, cells, conditions, rows: budget ? [req.budget.minimize] : req.requirements, binding: cells.find((c) => c.binds) };
}

/** One cell of the table: the predicted value with its interval, the limit and the margin, and whether it binds. */
function sheetCell(c) {
  const lines = [
    // (σ and the paper's area are the predicted variances' own: no interval of their own.)
    el("div", {}, el("b", { text: cellValue(c.predicted, c.unit) }), c.predicted_ci95[0] === c.predicted_ci95[1] ? "" : el("span", { class: "ci", text: ` [95 % CI ${cellValue(c.predicted_ci95[0], c.unit)}, ${cellValue(c.predicted_ci95[1], c.unit)}]` })),
    c.limit === null
      ? el("div", { class: "limit", text: c.unit === "probability" ? "no limit: made as large as the budget allows" : "no limit: made as small as the budget allows" })
      : el("div", { class: "limit" }, `limit ${cellValue(c.limit, c.unit)}, margin `, el("span", { class: c.margin < 0 ? "unmet" : "", text: cellMargin(c.margin, c.unit) + (c.margin < 0 ? " (not met)" : "") })),
  ];
  if (c.binds) lines.push(el("div", { class: "binds-mark", text: "binds" }));
  return el("td", { class: c.binds ? "sheet-cell binding" : "sheet-cell", dataTestid: "sheet-cell", dataRequirement: c.requirement, dataCondition: c.condition, dataBinds: String(c.binds) }, ...lines);
}

/** The table of requirements (rows) by conditions (columns). */
function renderSheetTable(g) {
  const { budget, cells, conditions, rows } = sheetParts(g);
  const table = $("sheet-table");
  table.querySelector("thead").replaceChildren(el("tr", {}, el("th", { scope: "col", text: "Requirement" }),
    ...conditions.map((c) => el("th", { scope: "col", dataTestid: "sheet-condition" }, c.name,
      c.range_m === undefined ? "" : el("div", { class: "hint", text: `${fmt(c.range_m)} m, altitude ${fmt(c.site_altitude_m ?? 0)} m` })))));
  table.querySelector("tbody").replaceChildren(...rows.map((q, k) => el("tr", { dataTestid: "sheet-row" },
    el("th", { scope: "row", text: requirementText(q, budget && g.request.budget) }),
    ...conditions.map((c) => {
      const cell = cells.find((x) => x.requirement === k && x.condition === c.name);
      return cell ? sheetCell(cell) : el("td", { class: "hint", text: "does not apply" });
    }))));
}

/** The confirming run's reading of the flown condition, cell by cell, beside the model's. */
function renderSheetVerdict(g) {
  const sv = g.solution.confirmation.sheet_verdict;
  $("sheet-verdict-box").hidden = !sv;
  if (!sv) return;
  const { budget, rows } = sheetParts(g);
  $("sheet-verdict-caption").textContent = `The confirming Monte Carlo run at ${sv.condition}, ${fmt(sv.samples)} rockets: the flown rockets against the model`;
  $("sheet-verdict").querySelector("tbody").replaceChildren(...sv.cells.map((c) => el("tr", { dataTestid: "verdict-row", dataRequirement: c.requirement, class: c.model_differs ? "differs" : null },
    el("th", { scope: "row", text: requirementText(rows[c.requirement], budget && g.request.budget) }),
    el("td", { class: "num", text: c.limit === null ? "—" : cellValue(c.limit, c.unit) }),
    el("td", { class: "num", text: flownText(c) }),
    el("td", { class: "num" }, cellValue(c.model, c.unit), c.model_differs ? el("div", { dataTestid: "model-differs", text: "model differs: outside the flown interval" }) : ""),
    el("td", { text: c.meets === null ? "—" : c.meets ? "yes" : "no" }))));
  const said = budget ? `The budget's measure read off the rockets flown at ${sv.condition}.` : sv.meets ? `Every requirement at ${sv.condition} holds on the flown rockets.` : `A requirement at ${sv.condition} is missed on the flown rockets.`;
  $("sheet-verdict-says").textContent = said
    + (sv.model_differs ? " Where the model differs, the surface's model and the rockets disagree by more than the run's sampling error." : " The model's values lie within the flown intervals.")
    + (sv.impacts_pruned ? " The run's impacts were pruned: only σ and the areas could be read again." : "");
}

/** "Proved optimal" in one line for a sheet or a budget: what the proof covers. */
function sheetOptimalSentence(g) {
  const v = g.solution, r = v.result;
  const table = pricing && pricing.id === g.cost_table_id ? `“${pricing.name}” ` : "";
  const levels = `the levels in cost table ${table}version ${v.cost_table_version}`;
  if (r.plan === "budget") {
    const per = `${fmt(g.request.budget.per_rocket, 2)} ${r.currency} per rocket`;
    if (!r.feasible) return `No mix of ${levels} costs ${per} or less; shown is the cheapest mix.`;
    return r.proved_optimal ? `Proved the best: no other mix of ${levels} within ${per} does better in its worst condition, on these dispersion surfaces.` : `Not proved the best within ${per}.`;
  }
  if (!r.feasible) return `No mix of ${levels} meets every requirement in every condition; shown is the nearest miss.`;
  const gap = r.sheet.certificate?.gap;
  return r.proved_optimal
    ? `Proved optimal: no other mix of ${levels} costs less and meets every requirement in every condition it holds in, on these dispersion surfaces.`
    : `Not proved optimal${gap === null || gap === undefined ? "" : `: the best mix found is within ${fmt(100 * gap, 2)} % of the proved lower bound`}.`;
}

/** The confirming run of a sheet goal: where it stands, or what it read. */
function sheetConfirmationText(g) {
  const conf = g.solution.confirmation, sv = conf.sheet_verdict;
  const at = g.solution.result.confirm_condition;
  if (conf.state !== "done") return `${conf.state.replace(/_/g, " ")} (at ${at}, the binding condition)`;
  const budget = g.solution.result.plan === "budget";
  if (!sv) return `${fmt(g.request.samples)} rockets at ${at}${budget ? "" : `: ${conf.confirmed ? "meets the sheet" : "misses the sheet"}`}`;
  const said = budget ? "the measure read off the rockets" : sv.meets ? "every requirement there holds" : "a requirement there is missed";
  return `${fmt(g.request.samples)} rockets at ${sv.condition}: ${said}${sv.model_differs ? "; the model differs from the rockets in some cell" : ""} (the table above)`;
}

function sheetNews(g) {
  const v = g.solution, r = v.result, c = v.confirmation;
  const { binding, rows, budget } = sheetParts(g);
  const binds = binding ? ` The binding cell: ${REQ_KINDS[rows[binding.requirement].kind]} at ${binding.condition}, ${cellValue(binding.predicted, binding.unit)}.` : "";
  const found = r.feasible ? `Solved (version ${v.version}): ${fmt(r.cost, 2)} ${r.currency} per rocket.` : budget ? `No mix fits the budget (version ${v.version}).` : `No mix meets the sheet (version ${v.version}): the nearest miss costs ${fmt(r.cost, 2)} ${r.currency}.`;
  const run = c.state === "done" ? ` Confirming run: ${budget ? `flown at ${r.confirm_condition}` : c.confirmed ? "meets the sheet" : "misses the sheet"}.` : c.state === "not_submitted" ? "" : " The confirming Monte Carlo run is under way.";
  return found + binds + run + " The details are in the solution.";
}

function renderSheetSolution(g) {
  const v = g.solution, r = v.result, cur = r.currency;
  const { budget, binding, rows } = sheetParts(g);
  const answer = budget ? r.budget : r.sheet;
  $("solution-title").textContent = budget ? "The best mix for the budget" : "The cheapest mix that meets the sheet";
  $("solution-version").textContent = `version ${v.version} (${v.reason.replace(/_/g, " ")}, cost table version ${v.cost_table_version})`;
  const where = binding ? `; it binds at ${binding.condition}: ${REQ_KINDS[rows[binding.requirement].kind]} ${cellValue(binding.predicted, binding.unit)}${binding.limit === null ? "" : ` against ${cellValue(binding.limit, binding.unit)}`}` : "";
  const summary = budget
    ? (r.feasible ? `Cost ${fmt(r.cost, 2)} ${cur} per rocket, within the budget of ${fmt(g.request.budget.per_rocket, 2)} ${cur}${where}.` : `No mix costs ${fmt(g.request.budget.per_rocket, 2)} ${cur} or less; the cheapest costs ${fmt(r.cost, 2)} ${cur}${where}.`)
    : (r.feasible ? `Cost ${fmt(r.cost, 2)} ${cur} per rocket; every requirement is met in every condition it holds in${where}.` : `No mix meets every requirement: the nearest miss costs ${fmt(r.cost, 2)} ${cur}${where}. Loosen a requirement, or offer better levels.`);
  $("solution-summary").replaceChildren(el("span", { dataTestid: "solution-cost", dataValue: r.cost, text: summary }));
  $("solution-optimal").textContent = sheetOptimalSentence(g);
  const c = answer.certificate;
  const proof = (c ? [
    ["Lower bound", c.lower_bound === null ? "—" : `${fmt(c.lower_bound, 2)} ${cur} (gap ${fmt(100 * c.gap, 4)} %)`],
    ["Search", `${c.nodes_explored} nodes, ${c.relaxations_solved} relaxations solved`],
    ["Method", c.method],
  ] : []).concat([["Proof", answer.proof + (answer.settled === false ? "; the shape factors did not settle, so it is proved at the largest met" : "")]]);
  $("proof-facts").replaceChildren(...proof.flatMap(([k, val]) => [el("dt", { text: k }), el("dd", { dataTestid: `proof-${k.toLowerCase().replace(/[^a-z]+/g, "-")}`, text: val })]));
  $("sheet-mix").querySelector("tbody").replaceChildren(...STEPS.filter((s) => r.mix[s] !== undefined).map((step) => el("tr", { dataStep: step },
    el("th", { scope: "row", text: STEP_LABEL[step] }),
    el("td", { dataTestid: "sheet-mix-level", text: r.mix[step] }),
    el("td", { class: "num", text: fmt(r.mix_cp[step], 4) }))));
  renderSheetTable(g);
  renderSheetVerdict(g);
  const ru = answer.runner_up;
  const facts = [
    ["Runner-up", ru ? `${mixLabel(ru.mix)}: ${fmt(ru.cost, 2)} ${cur}${budget ? "" : `, its worst cell at ${fmt(ru.worst_ratio, 3)} of its limit`}` : "none"],
  ];
  if (answer.conditions) facts.push(["Conditions", answer.conditions.map((k) => `${k.name}: σ range ${fmt(k.range_sd_m, 1)} m, σ deflection ${fmt(k.deflection_sd_m, 1)} m, paper's area ${fmt(k.paper_area_m2)} m²`).join("; ")]);
  if (answer.more_budget) {
    // The worst value of the measure: a probability, a fraction of the range, or in its unit.
    const q = rows[0], worst = (x) => (PROBABILITY.includes(q.kind) ? pct(x, 2) : q.max_fraction_of_range !== undefined ? `${fmt(x, 5)} × range` : cellValue(x, kindUnit(q.kind)));
    facts.push(["More budget", answer.more_budget.map((m) => `${fmt(m.budget, 2)} ${cur}: ${m.worst_value === null ? "—" : worst(m.worst_value)}`).join("; ")]);
  }
  facts.push(["Confirming Monte Carlo", sheetConfirmationText(g)]);
  $("solution-facts").replaceChildren(...facts.flatMap(([k, val]) => [el("dt", { text: k }), el("dd", { dataTestid: `fact-${k.toLowerCase().replace(/[^a-z0-9]+/g, "-")}`, text: val })]));
  $("open-report").onclick = () => window.open(`report.html?goal=${g.id}&version=${v.version}`, "_blank");
}

/** The confirming run: its area with the one-sided 95 % bounds, and what that says of the target. */
function confirmationText(conf) {
  if (conf.state !== "done") return conf.state.replace(/_/g, " ");
  const v = conf.verdict;
  if (!v) return `${fmt(conf.area_m2)} m²: ${conf.confirmed ? "meets the target" : "misses the target"}`;
  const word = v.holds_at_95 ? "the target holds at 95 %" : v.missed_at_95 ? "the target is missed at 95 %: the surface is corrected and the goal solved again" : "the target holds within the run's sampling error";
  return `${fmt(v.area_m2)} m² from ${fmt(v.samples)} rockets (one-sided 95 %: ${fmt(v.lower95_m2)} … ${fmt(v.upper95_m2)} m²): ${word}`;
}

async function renderHistory(id) {
  const { data } = await api("GET", `/api/optimisations/${id}/history`);
  $("history").replaceChildren(...data.versions.map((v) => {
    const ch = v.changes;
    let what = "first solution";
    if (ch.previous_version !== null) {
      const moves = (ch.mix_changes ?? []).map((m) => `${m.step} ${m.from} → ${m.to}`).join(", ") || "same mix";
      what = `cost ${fmt(ch.cost_before, 2)} → ${fmt(ch.cost_after, 2)} (${ch.cost_change >= 0 ? "+" : ""}${fmt(ch.cost_change, 2)}); ${moves}`;
    }
    return el("li", { dataTestid: "history-entry", text: `version ${v.version}, ${v.reason.replace(/_/g, " ")} (table version ${v.cost_table_version}), ${when(v.created_at)}: ${what}` });
  }));
}


// ---------------------------------------------------------------- capability
// A CSV of measured parts is stored as a measurement set of a stored design; the server answers with
// each characteristic's capability (figures with intervals, control charts, checks in words), which
// is drawn here. "Use in plan" puts {"measured": set} into Plan a mix for that characteristic.
const FORM_SAYS = {
  signed: "signed values, against both limits",
  magnitude: "sizes only (runout), against the one-sided upper limit of the size",
  components: "two components, judged on their size against its one-sided upper limit",
};

/** The stored designs a set can be measured on (the reference rocket is built in, not stored). */
function fillCapabilityRockets(rockets) {
  const sel = $("capability-rocket"), keep = sel.value;
  sel.replaceChildren(...rockets.map((r) => el("option", { value: r.id, text: r.name ?? `rocket ${r.id}` })),
    el("option", { value: "example", text: "Add the example with eight characteristics…" }));
  const want = [keep, String(rocketId() ?? "")].find((v) => v !== "" && v !== "example" && [...sel.options].some((o) => o.value === v));
  sel.value = want ?? sel.options[0].value;
}

/** The example design, stored once (by its name): its id. */
async function storeExample() {
  const design = await (await fetch(EXAMPLE_DESIGN)).json();
  const stored = (await listAll("/api/rockets", "rockets")).find((r) => r.name === design.name);
  return stored ? stored.id : (await api("POST", "/api/rockets", { design })).data.id;
}

/** The design chosen for the set: its id (the example stored first when it is chosen). */
async function capabilityRocket() {
  if ($("capability-rocket").value !== "example") return Number($("capability-rocket").value);
  const id = await storeExample();
  await loadRockets($("rocket").value);
  $("capability-rocket").value = String(id);
  return id;
}

async function loadCapabilitySets(select) {
  const sets = await listAll("/api/measurement-sets", "measurement_sets");
  const sel = $("capability-set");
  sel.replaceChildren(el("option", { value: "", text: sets.length ? "(choose a set)" : "(none stored yet)" }));
  for (const m of sets) {
    const parts = Math.max(0, ...Object.values(m.parts ?? {}));
    sel.append(el("option", { value: m.id, text: `${m.name} (set ${m.id}, version ${m.version}, ${Object.keys(m.parts ?? {}).length} characteristics, ${parts} parts)` }));
  }
  if (select !== undefined) sel.value = String(select);
}

/** A file chosen: its text goes into the box (where an error in it is shown), its name names the set. */
async function loadCapabilityFile() {
  const file = $("capability-file").files[0];
  if (!file) return;
  clearErrors($("capability-form"));
  $("capability-csv").value = await file.text();
  if (!$("capability-name").value.trim() || $("capability-name").dataset.fromFile === "true") {
    $("capability-name").value = file.name.replace(/\.(csv|txt)$/i, "");
    $("capability-name").dataset.fromFile = "true";
  }
  say($("capability-news"), `Read ${file.name}: ${$("capability-csv").value.split(/\r?\n/).filter((l) => l.trim()).length} lines. Analyse it, or correct it in the box first.`);
}

async function pasteExampleMeasurements() {
  const form = $("capability-form"), news = $("capability-news");
  clearErrors(form);
  try {
    $("capability-csv").value = await (await fetch("examples/eight-characteristics-measurements.csv")).text();
    if (!$("capability-name").value.trim()) $("capability-name").value = "example lot";
    const design = await (await fetch(EXAMPLE_DESIGN)).json();
    const stored = [...$("capability-rocket").options].find((o) => o.textContent === design.name);
    $("capability-rocket").value = stored ? stored.value : "example";
    say(news, "The example's 50 parts, measured on the eight-characteristic design: Analyse them.");
  } catch (err) {
    showError(err, form, news);
  }
}

/** Where a refused set goes wrong: its name or design, or else the CSV (the row and column named). */
function showCapabilityError(err, form, news) {
  if (!(err instanceof ApiError) || !err.field || err.status !== 422) return showError(err, form, news);
  const input = { name: $("capability-name"), rocket_id: $("capability-rocket") }[err.field];
  if (input) {
    warn(news, "One value needs correcting; it is marked.");
    fieldError(input, plainWords(err.message, input, err.field));
    return;
  }
  const box = $("capability-csv");
  const text = err.message.startsWith(err.field) ? err.message : `${err.field}: ${err.message}`;
  warn(news, `The CSV was not stored: ${err.field} needs correcting (marked beside the box).`);
  fieldError(box, sentence(text));
  // The row named is selected in the box (row 1 is the header).
  const row = /^row (\d+)/.exec(err.field);
  const lines = box.value.split("\n");
  if (row && Number(row[1]) <= lines.length) {
    const start = lines.slice(0, Number(row[1]) - 1).reduce((n, l) => n + l.length + 1, 0);
    box.setSelectionRange(start, start + lines[Number(row[1]) - 1].length);
  }
}

async function analyse(ev) {
  ev.preventDefault();
  const form = $("capability-form"), news = $("capability-news");
  clearErrors(form);
  const csv = $("capability-csv").value, name = $("capability-name").value.trim();
  if (!csv.trim()) fieldError($("capability-csv"), "Paste the CSV of the measured parts here, or choose its file above.", false);
  if (!name) fieldError($("capability-name"), "Give the set a name, such as the lot's.", false);
  if (!csv.trim() || !name) {
    warn(news, "Some values need correcting; they are marked.");
    form.querySelector('[aria-invalid="true"]').focus();
    return;
  }
  const button = $("capability-analyse");
  button.disabled = true;
  say(news, "Analysing the measured parts…");
  try {
    const rocket = await capabilityRocket();
    const q = new URLSearchParams({ name, rocket_id: rocket });
    const { data } = await apiText("POST", `/api/measurement-sets?${q}`, csv, "text/csv");
    await loadCapabilitySets(data.id);
    showCapability(data);
    say(news, `Stored as set ${data.id} (“${data.name}”, version ${data.version}): ${data.capability.characteristics.length} characteristics analysed, below.`);
  } catch (err) {
    showCapabilityError(err, form, news);
  } finally {
    button.disabled = false;
  }
}

async function openCapabilitySet() {
  const id = $("capability-set").value, form = $("capability-form"), news = $("capability-news");
  if (!id) return;
  clearErrors(form);
  try {
    const { data } = await api("GET", `/api/measurement-sets/${id}`);
    showCapability(data);
    say(news, `Set ${data.id} (“${data.name}”, version ${data.version}) is shown.`);
  } catch (err) {
    showError(err, form, news);
  }
}

/** "Stability fails for propellant, warns for nozzle": one kind of check across the characteristics. */
function checkSummary(chars, kind) {
  const by = (v) => chars.filter((c) => c.checks.find((k) => k.kind === kind)?.verdict === v).map((c) => c.characteristic);
  const list = (names) => (names.length === chars.length && names.length > 2 ? `all ${names.length}` : names.join(", "));
  const [fails, warns] = [by("fail"), by("warn")];
  const said = [fails.length ? `fails for ${list(fails)}` : "", warns.length ? `warns for ${list(warns)}` : ""].filter(Boolean).join(", ");
  return `${CHECK_KIND[kind].toLowerCase()} ${said || "passes for every one"}`;
}

/** The set on screen, one card per characteristic. */
function showCapability(set) {
  const cap = set.capability, chars = cap.characteristics;
  $("capability-empty").hidden = true;
  $("capability-report").hidden = false;
  $("capability-report").dataset.set = set.id;
  $("capability-title").textContent = `“${set.name}”: set ${set.id}, version ${set.version}`;
  const design = [...$("capability-rocket").options].find((o) => o.value === String(set.rocket_id))?.textContent ?? `rocket ${set.rocket_id}`;
  $("capability-summary").textContent = `${chars.length} characteristic${chars.length === 1 ? "" : "s"} of ${design}, stored ${when(set.created_at)}; intervals at ${pct(cap.confidence, 0)}. `
    + sentence(["stability", "normality", "data"].map((k) => checkSummary(chars, k)).join("; "))
    + (cap.not_computed?.length ? ` Not computed: ${cap.not_computed.map((n) => `${n.characteristic} (${n.reason})`).join("; ")}.` : "");
  $("capability-list").replaceChildren(...chars.map((ch) => capabilityCard(set, ch)));
}


function indicesTable(ch) {
  const f = ch.figures, oneSided = ch.lsl === null || ch.lsl === undefined;
  const rows = [["Cp", f.cp, "potential: the tolerance over 6 σ within"], ["Cpk", f.cpk, "with the mean's offset, σ within"],
    ["Pp", f.pp, "as Cp, with σ overall"], ["Ppk", f.ppk, "as Cpk, with σ overall"]];
  if (oneSided) rows.push(["Cpu", f.cpu, "against the upper limit only"]);
  const body = rows.filter(([, x]) => x).map(([name, x, what]) => el("tr", { dataIndex: name.toLowerCase() },
    el("th", { scope: "row", title: what, text: name }),
    el("td", { class: "num", text: fmt(x.value, 2) }),
    el("td", { class: "ci", text: `[${fmt(x.interval.low, 2)}, ${fmt(x.interval.high, 2)}]` })));
  for (const [name, x] of [["ppm out, within", f.ppm_within], ["ppm out, overall", f.ppm_overall]]) {
    if (!x) continue;
    body.push(el("tr", { dataIndex: name.replace(/[^a-z]+/g, "-") }, el("th", { scope: "row", text: name }),
      el("td", { class: "num", text: ppmText(x.value) }), el("td", { class: "ci", text: `[${ppmText(x.interval.low)}, ${ppmText(x.interval.high)}]` })));
  }
  return el("table", { class: "indices" }, el("caption", { text: `Indices [${pct(f.confidence ?? 0.95, 0)} interval]` }),
    el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "Index" }), el("th", { scope: "col", text: "Value" }), el("th", { scope: "col", text: "Interval" }))),
    el("tbody", {}, ...body));
}

/** "rule 1 at 23; rule 2 at 8–14, 24, 35–42": a chart's broken rules, points in runs. */
function violationsText(chart) {
  const byRule = new Map();
  for (const v of chart.violations) byRule.set(v.rule, [...(byRule.get(v.rule) ?? []), v.index]);
  return [...byRule].sort(([a], [b]) => a - b).map(([rule, idx]) => {
    const runs = [];
    for (const i of [...new Set(idx)].sort((a, b) => a - b)) {
      const last = runs[runs.length - 1];
      if (last && i === last[1] + 1) last[1] = i;
      else runs.push([i, i]);
    }
    return `rule ${rule} at ${runs.map(([a, b]) => (a === b ? a : `${a}–${b}`)).join(", ")}`;
  }).join("; ");
}

function capabilityCard(set, ch) {
  const name = ch.characteristic, u = UNIT[ch.unit] ?? ch.unit, f = ch.figures;
  const half = ch.form !== "signed";
  const spec = half ? `USL ${written(ch.usl)} ${u} on the size` : `LSL ${written(ch.lsl)}, USL ${written(ch.usl)} ${u}`;
  const hist = svgEl("svg", { class: "histogram", role: "img", "aria-label": `${ch.label}: histogram of the ${f.n} values with the specification limits and the fitted ${half ? "half-normal" : "normal"} curve`, viewBox: "0 0 320 196" });
  drawHistogram(hist, { ...ch, unitText: u });
  const fit = half ? `the half-normal of scale σ overall ${fmt(f.sigma_overall, 4)} ${u}` : `the normal of mean ${fmt(f.mean, 4)} and σ overall ${fmt(f.sigma_overall, 4)} ${u} (dashed: the mean)`;
  const charts = ch.charts.map((c) => {
    const svg = svgEl("svg", { class: "control-chart", role: "img", "aria-label": `${ch.label}: ${CHART_NAMES[c.name] ?? c.name} chart, ${c.violations.length} point(s) breaking a rule`, viewBox: "0 0 320 150" });
    drawControlChart(svg, c);
    return svg;
  });
  const broken = ch.charts.filter((c) => c.violations.length);
  const chartName = (c) => (c.name === "Xbar" ? "X̄" : c.name);
  const chartSays = broken.length
    ? [`Red points break a run rule (point at one for its rule): `, broken.map((c) => `${chartName(c)} chart ${violationsText(c)}`).join("; "), "."]
    : ["No point breaks a run rule."];
  const details = broken.length ? el("details", {}, el("summary", { text: "Each rule broken" }),
    el("ul", { class: "violations-list" }, ...broken.flatMap((c) => c.violations.map((v) => el("li", { text: `${chartName(c)}, rule ${v.rule}: ${v.text}` }))))) : "";
  const verdicts = el("ul", { class: "verdicts" }, ...ch.checks.map((k) => el("li", { class: "verdict", dataKind: k.kind, dataVerdict: k.verdict },
    el("b", { text: `${CHECK_KIND[k.kind] ?? k.kind} ` }), el("span", { class: `badge ${k.verdict}`, text: k.verdict }), " ", k.sentence)));
  const use = el("button", { type: "button", class: "use-in-plan", dataName: name, "aria-label": `Use the measured ${ch.label} (set ${set.id}) in Plan a mix`, text: `Use in plan (Cp ${fmt(ch.model.cp, 2)})` });
  use.onclick = () => useInPlan(set, ch);
  return el("article", { class: "capability-characteristic", dataName: name, "aria-labelledby": `cap-${name}-title` },
    el("h3", { id: `cap-${name}-title`, text: ch.label }),
    el("p", { class: "hint spec-line" }, el("b", { text: name }), ` · ${spec} · ${FORM_SAYS[ch.form] ?? ch.form}`),
    el("div", { class: "capability-grid" },
      el("figure", { class: "chart" }, hist, el("figcaption", { text: `The ${f.n} parts (bars), the specification limits (red) and ${fit}.` })),
      el("figure", { class: "chart" }, ...charts, el("figcaption", {}, ...chartSays, details)),
      el("div", {}, indicesTable(ch),
        el("p", { class: "hint", text: `n ${f.n} · mean ${fmt(f.mean, 4)} ${u} · σ within ${fmt(f.sigma_within, 4)} ${u} (${(f.within_method ?? "").replace(/_/g, " ")}) · σ overall ${fmt(f.sigma_overall, 4)} ${u}` })),
      el("div", {}, verdicts, el("p", { class: "trusted-for" }, el("b", { text: "Trusted for: " }), ch.trusted_for),
        el("div", { class: "row" }, use, el("span", { class: "hint", text: "A plan flies its σ overall and its mean." })))));
}

/** Puts the measured characteristic into Plan a mix (its design chosen first) and goes there. */
async function useInPlan(set, ch) {
  const news = $("capability-news");
  try {
    if (rocketId() !== set.rocket_id) {
      await loadRockets(set.rocket_id);
      await useDesign();
    }
    if (!$(`q-${ch.characteristic}`)) throw new ApiError(422, { detail: `the design has no characteristic ${ch.characteristic}` });
    setMeasured(ch.characteristic, { set: set.id, version: set.version, cp: ch.model.cp, name: set.name });
    showView("tab-plan");
    $(`q-${ch.characteristic}`).focus();
    say($("plan-news"), `${ch.label}: measured, from set ${set.id} (“${set.name}”, version ${set.version}), Cp ${fmt(ch.model.cp, 2)} from its σ overall and its mean. Evaluate to fly it.`);
  } catch (err) {
    showError(err, $("capability-form"), news);
  }
}

// ---------------------------------------------------------------- exported charts
const CHART_TITLES = { scatter: "impact points", drivers: "what drives the latest plan", "solution-drivers": "what drives the chosen mix", tradeoff: "cost against area" };

/**
 * What an exported chart is of (wireExports): its title lines — the design and the chart, then each
 * plan shown with its mix, rockets, seed and when it was flown, or the goal's solution with its mix,
 * cost, surface, rockets per run, seed and when it was solved — and a file name made of the design,
 * the evaluations' or the goal's ids, the chart and the day, so that no two exports of different
 * charts or data share one.
 */
function chartExport(id) {
  const head = `tolplan · ${DESIGN_NAME} · ${CHART_TITLES[id] ?? id}`;
  if (id === "scatter" || id === "drivers") {
    const shown = id === "scatter" ? plans : plans.slice(-1);
    const lines = shown.map((p) => {
      const q = p.evaluation.request;
      return `${p.label ?? "Plan"} (evaluation ${p.id}): ${mixShort(q.mix, p.measured)}; ${fmt(q.samples)} rockets, seed ${q.seed}; flown ${when(p.evaluation.created_at)}`;
    });
    const newest = shown.map((p) => p.evaluation.created_at).sort().pop();
    const whose = shown.length ? `eval-${shown.map((p) => p.id).join("-")}` : "no-plan";
    return { name: exportName(DESIGN_NAME, whose, id, localDay(newest)), lines: [head, ...lines] };
  }
  const g = shownGoal;
  if (!g) return { name: exportName(DESIGN_NAME, "no-goal", id, localDay()), lines: [head] };
  const v = g.solution, r = v.result, q = g.request;
  return {
    name: exportName(DESIGN_NAME, `goal-${g.id}-v${v.version}`, id, localDay(v.created_at)),
    lines: [head, `Goal ${g.id} “${g.name}”, solution version ${v.version}: ${mixLabel(r.mix)}; ${fmt(r.cost, 2)} ${r.currency} per rocket`,
      `${q.method === "monte_carlo" ? "Monte Carlo" : "linear"} surface, ${fmt(q.samples)} rockets per run, seed ${q.seed}; solved ${when(v.created_at)}`],
  };
}

// ---------------------------------------------------------------- start
/** The stored rocket being planned, or null for the built-in reference rocket. */
const rocketId = () => ($("rocket").value && $("rocket").value !== "example" ? Number($("rocket").value) : null);

async function loadRockets(select) {
  const rockets = await listAll("/api/rockets", "rockets");
  const sel = $("rocket");
  sel.replaceChildren(el("option", { value: "", text: "Reference 122 mm rocket (the paper's four characteristics)" }));
  for (const r of rockets) sel.append(el("option", { value: r.id, text: r.name ?? `rocket ${r.id}` }));
  sel.append(el("option", { value: "example", text: "Add the example with eight characteristics…" }));
  if (select !== undefined && [...sel.options].some((o) => o.value === String(select ?? ""))) sel.value = String(select ?? "");
  fillCapabilityRockets(rockets);
}

/** Switches the page to the chosen design: its characteristics, its latest saved cost table (or the example), its kept plans. */
async function useDesign({ keepPlans: restoring = false } = {}) {
  if ($("rocket").value === "example") await loadRockets(await storeExample());
  localStorage.setItem(ROCKET_KEY, JSON.stringify(rocketId()));
  const path = rocketId() ? `/api/rockets/${rocketId()}` : "/api/rockets/reference";
  const rocket = (await api("GET", path)).data;
  useCharacteristics(rocket.design.characteristics);
  DESIGN_NAME = rocket.design.name;
  // A stored design chosen here is the one new measurement sets are for, too.
  if (rocketId()) $("capability-rocket").value = String(rocketId());
  $("design-summary").textContent = `${rocket.design.name}: ${CHARS.length} characteristics.`;
  buildQualityGrid();
  showPrediction({});
  plans.length = 0;
  if (restoring && (await restorePlans())) {
    say($("plan-news"), `${plans.length} plan(s) kept from your last visit.`);
    const latest = plans[plans.length - 1];
    await showDrivers(latest.evaluation.request, latest.measured).catch((err) => warn($("plan-news"), `What drives the latest plan could not be worked out: ${err.message}.`));
  } else keepPlans();
  // The newest saved table that prices this design's characteristics, if any.
  const tables = await loadTables();
  const fitting = tables.filter((t) => fitsDesign(t.table));
  $("cost-table").value = fitting.length ? String(fitting.reduce((a, b) => (b.id > a.id ? b : a)).id) : "";
  await openTable();
}

async function chooseRocket() {
  $("message").hidden = true;
  try {
    await useDesign();
  } catch (err) {
    showError(err, $("plan-form"), $("plan-news"));
  }
}

async function start() {
  drawScatter($("scatter"), []);
  $("plan-form").onsubmit = evaluate;
  $("table-form").onsubmit = saveTable;
  $("goal-form").onsubmit = solve;
  $("cost-table").onchange = openTable;
  $("goal").onchange = () => $("goal").value && showGoal(Number($("goal").value)).catch((e) => showError(e, $("goal-form"), $("solve-news")));
  $("rocket").onchange = chooseRocket;
  $("area-kind").onchange = explainAreaKind;
  $("goal-kind").onchange = showGoalKind;
  $("add-condition").onclick = () => editSheet((s) => s.conditions.push({ name: "", range: "", alt: "" }));
  $("add-requirement").onclick = () => editSheet((s) => s.requirements.push(newRequirement("pe_deflection")));
  renderSheet({ conditions: [{ name: "13.7 km", range: "13700", alt: "" }], requirements: [newRequirement("pe_range")] });
  showGoalKind();
  $("table-file").onchange = loadTableFile;
  $("download-table").onclick = downloadTable;
  $("capability-form").onsubmit = analyse;
  $("capability-file").onchange = loadCapabilityFile;
  $("capability-example").onclick = pasteExampleMeasurements;
  $("capability-set").onchange = openCapabilitySet;
  $("capability-name").oninput = () => delete $("capability-name").dataset.fromFile;
  wireExports(chartExport);
  explainAreaKind();
  try {
    let kept = null;
    try { kept = JSON.parse(localStorage.getItem(ROCKET_KEY) ?? "null"); } catch { kept = null; }
    await loadRockets(kept ?? "");
    await loadGoals();
    await loadCapabilitySets();
    await useDesign({ keepPlans: true });
  } catch (err) {
    if (err instanceof ApiError) showMessage(`${sentence(err.message)} Reload the page to try again.`);
    else showMessage(`Could not reach the server (${err.message}). Check that tolplan serve is running, then reload.`);
  }
  document.body.dataset.ready = "true";
}
start();
