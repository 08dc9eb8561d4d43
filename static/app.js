// tolplan's planning page: plain JavaScript and SVG (common.js, charts.js), nothing from the network
// but this server. Two views as ARIA tabs: plan a mix (evaluate, compare up to three, kept over a
// reload), and costs and the optimum (edit a cost table, solve a goal, follow its re-optimisations,
// print its report). News of an action appears under the button that started it, and is announced.
"use strict";

// The characteristics of the design being planned, as its document lists them (name, label, kind,
// unit, lsl, usl): every form is built from them.
let CHARS = [];
let STEPS = [];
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
    if (rule === "integer-or-blank" && v === "") continue;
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
  const input = err.field ? [...form.querySelectorAll("[data-field]")].find((i) => !i.hidden && (err.field === i.dataset.field || err.field.endsWith("." + i.dataset.field))) : null;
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
const TABS = ["tab-plan", "tab-cost"];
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
    sel.onchange = () => (cp.hidden = sel.value !== "custom");
    const spec = el("span", { class: "hint spec", dataTestid: "spec-limits", text: limits(c) });
    grid.append(el("div", { class: "field quality" }, el("label", { for: `q-${step}`, text: c.label }), el("div", { class: "row tight" }, sel, cp, cpk, spec)));
  }
}

/** The mix as typed: a level or a Cp per characteristic, with its Cpk when one is given. */
function mixFromForm() {
  const mix = {};
  for (const step of STEPS) {
    const v = $(`q-${step}`).value;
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
  localStorage.setItem(PLANS_KEY, JSON.stringify({ rocket: rocketId(), plans: plans.map((p) => ({ id: p.id, color: p.color })) }));
}

/** The plans kept from an earlier visit, read again from the server (a removed one is skipped). */
async function restorePlans() {
  let kept;
  try { kept = JSON.parse(localStorage.getItem(PLANS_KEY) ?? "null"); } catch { kept = null; }
  if (!kept || kept.rocket !== rocketId()) return 0;
  for (const k of kept.plans.slice(0, MAX_PLANS)) {
    try {
      plans.push({ id: k.id, color: k.color, evaluation: (await api("GET", `/api/evaluations/${k.id}`)).data });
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
  const button = $("evaluate");
  button.disabled = true;
  say(news, `Submitting a plan of ${fmt(body.samples)} rockets…`);
  try {
    const { status, data } = await api("POST", "/api/evaluations", body);
    const id = status === 200 ? data.id : data.evaluation_id;
    if (status === 202) await followJob(data.job.id);
    const e = (await api("GET", `/api/evaluations/${id}`)).data;
    plans.push({ id, evaluation: e, color: COLORS.find((c) => !plans.some((p) => p.color === c)) });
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

function mixLabel(mix) {
  return STEPS.filter((s) => mix[s] !== undefined).map((s) => `${s}=${qualityText(mix[s])}`).join(", ");
}
/** The mix in short, in the order of the design's characteristics: "LQ / LQ / LQ / SQ". */
function mixShort(mix) {
  return STEPS.map((s) => qualityText(mix[s])).join(" / ");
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
    tbody.append(
      el("tr", { dataTestid: "plan-row", dataEvaluation: p.id },
        el("td", {}, el("span", { class: "swatch", style: `background:${p.color}` }), p.label),
        el("td", { title: mixLabel(p.evaluation.request.mix), text: mixShort(p.evaluation.request.mix) }),
        el("td", { class: "num", text: fmt(d.range.sd_m, 1) }),
        el("td", { class: "num", text: fmt(d.drift.sd_m, 1) }),
        el("td", { class: "num", text: `${fmt(d.range.pi95_m[0])} … ${fmt(d.range.pi95_m[1])}` }),
        el("td", { class: "num", text: `${fmt(d.drift.pi95_m[0], 1)} … ${fmt(d.drift.pi95_m[1], 1)}` }),
        el("td", { class: "num", dataTestid: "plan-area", dataValue: d.area_m2, text: `${fmt(d.area_m2)} [${fmt(d.area_ci95_m2[0])}, ${fmt(d.area_ci95_m2[1])}]` }),
        el("td", { class: "num", dataTestid: "plan-ellipse", dataValue: d.ellipse95_area_m2, text: fmt(d.ellipse95_area_m2) }),
        el("td", { class: "num", dataTestid: "plan-cost", dataValue: cost ?? "", dataTableVersion: pricing?.version ?? "", text: cost === null ? "—" : `${fmt(cost, 2)} ${pricing.table.currency}` }),
        el("td", {}, csv),
        el("td", {}, remove)));
  });
  drawScatter($("scatter"), plans);
}

/** What drives a plan's dispersion: its contributions on the linear surface of its rocket and scenario. */
async function showDrivers(body) {
  const surface = { scenario: body.scenario, method: "linear" };
  if (body.rocket_id) surface.rocket_id = body.rocket_id;
  const s = (await api("POST", "/api/surfaces", surface)).data;
  if (s.state !== "done") return;
  const t = (await api("POST", `/api/surfaces/${s.id}/contributions`, { mix: body.mix })).data;
  drawDrivers($("drivers"), t.contributions, STEP_LABEL);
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
      say(status, `Version ${data.version} of ${data.created_at}.`);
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
  $("versions").replaceChildren(...data.versions.map((v) => el("li", { text: `version ${v.version}, ${v.created_at}: ` + v.table.steps.map((s) => `${s.step} ` + s.levels.map((l) => `${l.level} ${fmt(l.cost, 2)}`).join("/")).join("; ") })));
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
  if (refused(form, news)) return;
  const body = {
    cost_table_id: Number(tableId),
    target_area_m2: num("target-area"),
    area_kind: $("area-kind").value,
    method: $("surface-method").value,
    samples: num("goal-samples"),
    name: `${fmt(num("target-area"))} m² on ${$("table-name").value}`,
  };
  if (rocketId()) body.rocket_id = rocketId();
  if ($("use-confidence").checked) body.confidence = num("confidence");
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
  const v = g.solution, r = v.result;
  $("solution").hidden = false;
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
    return el("li", { dataTestid: "history-entry", text: `version ${v.version}, ${v.reason.replace(/_/g, " ")} (table version ${v.cost_table_version}), ${v.created_at}: ${what}` });
  }));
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
}

/** Switches the page to the chosen design: its characteristics, its latest saved cost table (or the example), its kept plans. */
async function useDesign({ keepPlans: restoring = false } = {}) {
  if ($("rocket").value === "example") {
    const design = await (await fetch(EXAMPLE_DESIGN)).json();
    const stored = (await listAll("/api/rockets", "rockets")).find((r) => r.name === design.name);
    const id = stored ? stored.id : (await api("POST", "/api/rockets", { design })).data.id;
    await loadRockets(id);
  }
  localStorage.setItem(ROCKET_KEY, JSON.stringify(rocketId()));
  const path = rocketId() ? `/api/rockets/${rocketId()}` : "/api/rockets/reference";
  const rocket = (await api("GET", path)).data;
  useCharacteristics(rocket.design.characteristics);
  $("design-summary").textContent = `${rocket.design.name}: ${CHARS.length} characteristics.`;
  buildQualityGrid();
  plans.length = 0;
  if (restoring && (await restorePlans())) {
    say($("plan-news"), `${plans.length} plan(s) kept from your last visit.`);
    await showDrivers(plans[plans.length - 1].evaluation.request).catch((err) => warn($("plan-news"), `What drives the latest plan could not be worked out: ${err.message}.`));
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
  $("table-file").onchange = loadTableFile;
  $("download-table").onclick = downloadTable;
  wireExports(() => "tolplan");
  explainAreaKind();
  try {
    let kept = null;
    try { kept = JSON.parse(localStorage.getItem(ROCKET_KEY) ?? "null"); } catch { kept = null; }
    await loadRockets(kept ?? "");
    await loadGoals();
    await useDesign({ keepPlans: true });
  } catch (err) {
    if (err instanceof ApiError) showMessage(`${sentence(err.message)} Reload the page to try again.`);
    else showMessage(`Could not reach the server (${err.message}). Check that tolplan serve is running, then reload.`);
  }
  document.body.dataset.ready = "true";
}
start();
