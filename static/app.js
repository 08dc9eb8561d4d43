// tolplan's planning page: plain JavaScript and SVG, no libraries, nothing from the network but
// this server's /api. Two views: plan a mix (evaluate, compare up to three), and costs and the
// optimum (edit a cost table, solve a goal, follow its re-optimisations).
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
const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------- formatting
function fmt(x, digits = 0) {
  if (x === null || x === undefined || !Number.isFinite(x)) return "—";
  const s = Math.abs(x).toFixed(digits);
  const [int, frac] = s.split(".");
  const grouped = int.replace(/\B(?=(\d{3})+(?!\d))/g, "\u202f");
  return (x < 0 ? "−" : "") + grouped + (frac ? "." + frac : "");
}
function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") e.textContent = v;
    else if (k.startsWith("data")) e.setAttribute(k.replace(/[A-Z]/g, (c) => "-" + c.toLowerCase()), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}
function svgEl(tag, attrs = {}) {
  const e = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

// ---------------------------------------------------------------- messages
function showMessage(text, kind = "error") {
  const m = $("message");
  m.textContent = text;
  m.className = kind === "info" ? "info" : "";
  m.hidden = false;
}
function clearMessage() {
  $("message").hidden = true;
  document.querySelectorAll('[aria-invalid="true"]').forEach((e) => e.removeAttribute("aria-invalid"));
}

/** Shows an API error as something to act on, and marks the input it names. Nothing typed is cleared. */
function showError(err, formId) {
  if (!(err instanceof ApiError)) {
    showMessage(`Could not reach the server (${err.message}). Check that tolplan serve is running, then try again.`);
    return;
  }
  let input = null;
  if (err.field) {
    const scope = formId ? $(formId) : document;
    input = [...scope.querySelectorAll("[data-field]")].find((i) => err.field === i.dataset.field || err.field.endsWith("." + i.dataset.field) || err.field.endsWith(i.dataset.field));
    if (input) {
      input.setAttribute("aria-invalid", "true");
      input.focus();
    }
  }
  const what = input ? (document.querySelector(`label[for="${input.id}"]`)?.textContent ?? input.getAttribute("aria-label") ?? err.field) : err.field;
  const advice = {
    400: "Correct the value and submit again.",
    401: "Give the server's API token.",
    404: "It may have been removed; reload the lists.",
    409: "Wait until it is ready, then try again.",
    413: "The request is too large.",
    422: "Correct the value and submit again.",
    429: "The server is busy; try again in a few seconds.",
  }[err.status] ?? "Try again; if it persists, see the server's log.";
  showMessage(`${what ? what + ": " : ""}${err.message}. ${advice}`);
}

// ---------------------------------------------------------------- the API
// Errors are RFC 9457 problems: {type, title, status, detail, code, field}.
class ApiError extends Error {
  constructor(status, body) {
    super(body?.detail ?? `HTTP ${status}`);
    this.status = status;
    this.code = body?.code;
    this.field = body?.field;
  }
}

let askingToken = null;
function askToken() {
  if (askingToken) return askingToken;
  askingToken = new Promise((resolve) => {
    const d = $("token-dialog");
    const done = (ok) => {
      d.close();
      askingToken = null;
      resolve(ok);
    };
    $("token-form").onsubmit = (ev) => {
      ev.preventDefault();
      sessionStorage.setItem("tolplan-token", $("token-input").value);
      done(true);
    };
    $("token-cancel").onclick = () => done(false);
    d.showModal();
    $("token-input").focus();
  });
  return askingToken;
}

/** A request with a text body of the given type (the CSV cost tables); answered in JSON. */
async function apiText(method, path, text, type) {
  const headers = { accept: "application/json", "content-type": type };
  const token = sessionStorage.getItem("tolplan-token");
  if (token) headers.authorization = `Bearer ${token}`;
  const res = await fetch(path, { method, headers, body: text });
  const data = await res.json().catch(() => null);
  if (!res.ok) throw new ApiError(res.status, data);
  return { status: res.status, data };
}

async function api(method, path, body) {
  for (let attempt = 0; attempt < 3; attempt++) {
    const headers = { accept: "application/json" };
    const token = sessionStorage.getItem("tolplan-token");
    if (token) headers.authorization = `Bearer ${token}`;
    if (body !== undefined) headers["content-type"] = "application/json";
    const res = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
    const data = await res.json().catch(() => null);
    if (res.status === 401 && attempt < 2) {
      if (await askToken()) continue;
    }
    if (!res.ok) throw new ApiError(res.status, data);
    return { status: res.status, data };
  }
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** Every item of a paged list (`{key: [...], next}`), following `next` 100 at a time. */
async function listAll(path, key) {
  const items = [];
  let cursor = null;
  do {
    const query = `?limit=100${cursor ? `&cursor=${encodeURIComponent(cursor)}` : ""}`;
    const { data } = await api("GET", path + query);
    items.push(...(data[key] ?? []));
    cursor = data.next;
  } while (cursor);
  return { data: { [key]: items } };
}

// ---------------------------------------------------------------- view switching
function showView(which) {
  for (const [tab, view] of [["tab-plan", "plan-view"], ["tab-cost", "cost-view"]]) {
    const on = tab === which;
    $(tab).setAttribute("aria-selected", String(on));
    $(view).hidden = !on;
  }
}
$("tab-plan").onclick = () => showView("tab-plan");
$("tab-cost").onclick = () => showView("tab-cost");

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
    grid.append(el("label", { for: `q-${step}`, text: c.label }));
    const sel = el("select", { id: `q-${step}`, dataField: `mix.${step}` });
    for (const [v, t] of [["LQ", "LQ (Cp 0.8335)"], ["SQ", "SQ (Cp 1.165)"], ["HQ", "HQ (Cp 1.835)"], ["none", "no error"], ["custom", "custom Cp"]]) sel.append(el("option", { value: v, text: t }));
    const cp = el("input", { id: `cp-${step}`, type: "number", step: "any", value: "1.0", "aria-label": `${c.label}: custom Cp`, dataField: `mix.${step}`, hidden: "" });
    const cpk = el("input", { id: `cpk-${step}`, type: "number", step: "any", placeholder: "Cpk", class: "cpk", "aria-label": `${c.label}: Cpk (blank: centred)`, dataField: `mix.${step}` });
    sel.onchange = () => (cp.hidden = sel.value !== "custom");
    const spec = el("span", { class: "hint spec", dataTestid: "spec-limits", text: limits(c) });
    const cell = el("div", { class: "row" }, sel, cp, cpk, spec);
    cell.style.margin = "0";
    grid.append(cell);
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

const plans = [];

async function evaluate(ev) {
  ev.preventDefault();
  clearMessage();
  if (plans.length >= MAX_PLANS) {
    showMessage(`Up to ${MAX_PLANS} plans are compared at once: remove one from the table (its ✕ button) to add another.`);
    return;
  }
  const body = {
    scenario: { aim: { range_m: num("range-m") }, wind: { speed_m_s: num("wind-speed"), from_deg: num("wind-from") } },
    mix: mixFromForm(),
    samples: num("samples"),
    seed: num("seed"),
  };
  if (rocketId()) body.rocket_id = rocketId();
  const button = $("evaluate");
  button.disabled = true;
  try {
    let { status, data } = await api("POST", "/api/evaluations", body);
    let id = status === 200 ? data.id : data.evaluation_id;
    if (status === 202) await followJob(data.job.id);
    const e = (await api("GET", `/api/evaluations/${id}`)).data;
    plans.push({ id, evaluation: e, mix: body.mix, color: COLORS.find((c) => !plans.some((p) => p.color === c)) });
    renderPlans();
    await showDrivers(body);
  } catch (err) {
    showError(err, "plan-form");
  } finally {
    button.disabled = false;
    $("plan-progress").hidden = true;
  }
}

async function followJob(jobId) {
  const box = $("plan-progress");
  box.hidden = false;
  for (;;) {
    const j = (await api("GET", `/api/jobs/${jobId}`)).data;
    $("plan-progress-bar").value = j.progress;
    const left = j.seconds_left === null || j.seconds_left === undefined ? "" : `, about ${Math.ceil(j.seconds_left)} s left`;
    $("plan-progress-text").textContent = `${j.samples_done} of ${j.samples_total} rockets${left}`;
    if (j.state === "done") return;
    if (j.state === "failed") throw new ApiError(422, { detail: `the Monte Carlo run failed: ${j.error}` });
    if (j.state === "cancelled") throw new ApiError(409, { detail: "the run was cancelled" });
    await sleep(250);
  }
}

const qualityText = (q) => (typeof q === "number" ? `Cp ${q}` : typeof q === "object" && q !== null ? `${q.level ?? "Cp " + q.cp}/Cpk ${q.cpk ?? q.mean}` : q);
function mixLabel(mix) {
  return STEPS.map((s) => `${s}=${qualityText(mix[s])}`).join(", ");
}
/** The mix in short, in the order of the design's characteristics: "LQ / LQ / LQ / SQ". */
function mixShort(mix) {
  return STEPS.map((s) => qualityText(mix[s])).join(" / ");
}

/** The cost of a mix by the cost table on the costs view, when every step's choice is one of its levels. */
function costOf(mix) {
  if (!currentTable) return null;
  let total = 0;
  for (const step of STEPS) {
    const levels = currentTable.steps.find((s) => s.step === step)?.levels ?? [];
    if (typeof mix[step] === "object") return null;
    const q = mix[step];
    const cp = typeof q === "number" ? q : LEVEL_CP[q];
    const l = levels.find((l) => l.level === q) ?? levels.find((l) => cp !== undefined && Math.abs(l.cp - cp) < 1e-9);
    if (!l) return null;
    total += l.cost;
  }
  return total;
}

function renderPlans() {
  const tbody = $("plans").querySelector("tbody");
  tbody.replaceChildren();
  plans.forEach((p, k) => {
    const d = p.evaluation.result.dispersion;
    const cost = costOf(p.mix);
    const remove = el("button", { type: "button", class: "plain", "aria-label": `Remove plan ${k + 1}`, text: "✕" });
    remove.onclick = () => {
      plans.splice(plans.indexOf(p), 1);
      renderPlans();
    };
    tbody.append(
      el("tr", { dataTestid: "plan-row", dataEvaluation: p.id },
        el("td", {}, el("span", { class: "swatch", style: `background:${p.color}` }), `Plan ${k + 1}`),
        el("td", { title: mixLabel(p.mix), text: mixShort(p.mix) }),
        el("td", { class: "num", text: fmt(d.range.sd_m, 1) }),
        el("td", { class: "num", text: fmt(d.drift.sd_m, 1) }),
        el("td", { class: "num", text: `${fmt(d.range.pi95_m[0])} … ${fmt(d.range.pi95_m[1])}` }),
        el("td", { class: "num", text: `${fmt(d.drift.pi95_m[0], 1)} … ${fmt(d.drift.pi95_m[1], 1)}` }),
        el("td", { class: "num", dataTestid: "plan-area", dataValue: d.area_m2, text: `${fmt(d.area_m2)} [${fmt(d.area_ci95_m2[0])}, ${fmt(d.area_ci95_m2[1])}]` }),
        el("td", { class: "num", dataTestid: "plan-ellipse", dataValue: d.ellipse95_area_m2, text: fmt(d.ellipse95_area_m2) }),
        el("td", { class: "num", text: cost === null ? "—" : `${fmt(cost, 2)} ${currentTable.currency}` }),
        el("td", {}, remove)));
  });
  drawScatter();
}

/** What drives a plan's dispersion: its contributions on the linear surface of its rocket and scenario. */
async function showDrivers(body) {
  const surface = { scenario: body.scenario, method: "linear" };
  if (body.rocket_id) surface.rocket_id = body.rocket_id;
  const s = (await api("POST", "/api/surfaces", surface)).data;
  if (s.state !== "done") return;
  const t = (await api("POST", `/api/surfaces/${s.id}/contributions`, { mix: body.mix })).data;
  drawDrivers($("drivers"), t.contributions);
}

/** A Pareto chart of contributions: one bar per term, its area share, largest first, with the range and drift shares. */
function drawDrivers(svg, contributions) {
  svg.replaceChildren();
  const rows = contributions.slice(0, 8);
  const left = 170, right = 420, top = 12, rowH = Math.min(24, (210 - top) / Math.max(rows.length, 1));
  svg.setAttribute("viewBox", `0 0 640 ${top + rows.length * rowH + 8}`);
  rows.forEach((c, k) => {
    const y = top + k * rowH;
    const w = Math.max(0, c.area_share) * (right - left);
    const name = svgEl("text", { x: left - 6, y: y + rowH * 0.65, "text-anchor": "end", "font-size": 12 });
    name.textContent = c.name;
    if (STEP_LABEL[c.name]) name.append(Object.assign(svgEl("title", {}), { textContent: STEP_LABEL[c.name] }));
    svg.append(name);
    svg.append(svgEl("rect", { x: left, y: y + 2, width: w, height: rowH - 6, fill: "#1f6fb2", "data-testid": "driver-bar", "data-name": c.name, "data-share": c.area_share }));
    const t = svgEl("text", { x: left + w + 4, y: y + rowH * 0.65, "font-size": 12 });
    t.textContent = `${fmt(100 * c.area_share, 1)} % (range ${fmt(100 * c.range_share, 1)} %, drift ${fmt(100 * c.drift_share, 1)} %)`;
    svg.append(t);
  });
}

/** Semi-axes and angle of the calibrated 95 % ellipse from σ and ρ (x = drift, y = range). */
function ellipse95(d) {
  const sx = d.drift.sd_m, sy = d.range.sd_m, c = d.correlation * sx * sy;
  const tr = sx * sx + sy * sy, det = sx * sx * sy * sy - c * c;
  const l1 = tr / 2 + Math.sqrt(Math.max(0, (tr * tr) / 4 - det)), l2 = tr / 2 - Math.sqrt(Math.max(0, (tr * tr) / 4 - det));
  const k = -2 * Math.log(0.05);
  const angle = Math.abs(c) < 1e-12 ? (sx >= sy ? 0 : Math.PI / 2) : Math.atan2(l1 - sx * sx, c);
  return { a: Math.sqrt(k * l1), b: Math.sqrt(k * Math.max(l2, 0)), angle };
}

function drawScatter() {
  const svg = $("scatter");
  svg.replaceChildren();
  const W = 640, H = 480, pad = 48;
  if (plans.length === 0) {
    svg.append(Object.assign(svgEl("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }), { textContent: "Evaluate a plan to see its impact points." }));
    return;
  }
  let xs = [], ys = [];
  for (const p of plans) {
    const d = p.evaluation.result.dispersion;
    for (const i of p.evaluation.impacts) { xs.push(i.drift_m); ys.push(i.range_m); }
    xs.push(d.drift.pi95_m[0], d.drift.pi95_m[1]);
    ys.push(d.range.pi95_m[0], d.range.pi95_m[1]);
    const e = ellipse95(d);
    xs.push(d.drift.mean_m - e.a, d.drift.mean_m + e.a);
    ys.push(d.range.mean_m - e.a, d.range.mean_m + e.a);
  }
  let [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  // Equal scales in both directions, centred.
  const scale = Math.min((W - 2 * pad) / (x1 - x0 || 1), (H - 2 * pad) / (y1 - y0 || 1));
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const X = (x) => W / 2 + (x - cx) * scale, Y = (y) => H / 2 - (y - cy) * scale;
  // Grid and axes with round ticks.
  const step = niceStep(Math.max(W, H) / scale / 8);
  const gx0 = Math.ceil((cx - W / 2 / scale) / step) * step, gy0 = Math.ceil((cy - H / 2 / scale) / step) * step;
  for (let x = gx0; X(x) < W; x += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(x), x2: X(x), y1: 0, y2: H - 20 }));
    svg.append(Object.assign(svgEl("text", { x: X(x), y: H - 6, "text-anchor": "middle" }), { textContent: fmt(x) }));
  }
  for (let y = gy0; Y(y) > 0; y += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: 40, x2: W, y1: Y(y), y2: Y(y) }));
    svg.append(Object.assign(svgEl("text", { x: 4, y: Y(y) + 4 }), { textContent: fmt(y) }));
  }
  svg.append(Object.assign(svgEl("text", { x: W - 4, y: H - 24, "text-anchor": "end" }), { textContent: "drift, m →" }));
  svg.append(Object.assign(svgEl("text", { x: 44, y: 14 }), { textContent: "↑ range, m" }));
  plans.forEach((p) => {
    const d = p.evaluation.result.dispersion;
    const g = svgEl("g", { "data-evaluation": p.id, fill: p.color, "fill-opacity": "0.45" });
    for (const i of p.evaluation.impacts) g.append(svgEl("circle", { class: "impact", cx: X(i.drift_m), cy: Y(i.range_m), r: 1.8 }));
    svg.append(g);
    const mx = d.drift.mean_m, my = d.range.mean_m;
    svg.append(svgEl("ellipse", { class: "paper-ellipse", cx: X(mx), cy: Y(my), rx: ((d.drift.pi95_m[1] - d.drift.pi95_m[0]) / 2) * scale, ry: ((d.range.pi95_m[1] - d.range.pi95_m[0]) / 2) * scale, fill: "none", stroke: p.color, "stroke-width": 2 }));
    const e = ellipse95(d);
    svg.append(svgEl("ellipse", { class: "calibrated-ellipse", cx: X(mx), cy: Y(my), rx: e.a * scale, ry: e.b * scale, fill: "none", stroke: p.color, "stroke-width": 2, "stroke-dasharray": "6 4", transform: `rotate(${(-e.angle * 180) / Math.PI} ${X(mx)} ${Y(my)})` }));
  });
}

function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

// ---------------------------------------------------------------- costs and the optimum
let currentTable = null; // the table as the costs view shows it (for plan costs too)

function levelRow(stepIdx, lvlIdx, l) {
  const id = (f) => `lvl-${stepIdx}-${lvlIdx}-${f}`;
  const field = (f) => `table.steps[${stepIdx}].levels[${lvlIdx}].${f}`;
  const name = `${STEP_LABEL[STEPS[stepIdx]]}, level ${lvlIdx + 1}`;
  const row = el("div", { class: "level-row" },
    el("input", { id: id("level"), type: "text", value: l.level, dataField: field("level"), "aria-label": `${name}: name` }),
    el("input", { id: id("cp"), type: "number", step: "any", value: l.cp, dataField: field("cp"), "aria-label": `${name}: Cp` }),
    el("input", { id: id("cpk"), type: "number", step: "any", value: l.cpk ?? "", placeholder: "centred", dataField: field("cpk"), "aria-label": `${name}: Cpk (blank: centred)` }),
    el("input", { id: id("cost"), type: "number", step: "any", value: l.cost, dataField: field("cost"), "aria-label": `${name}: cost per rocket` }));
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
    const c = CHARS[i];
    const box = el("div", { class: "step-levels", dataStep: step }, el("h3", { text: STEP_LABEL[step] }, el("span", { class: "hint", text: ` (${limits(c)})` })), head);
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

async function loadTables(select) {
  const { data } = await listAll("/api/cost-tables", "cost_tables");
  const sel = $("cost-table");
  sel.replaceChildren(el("option", { value: "", text: "(a new table)" }));
  for (const t of data.cost_tables) sel.append(el("option", { value: t.id, text: `${t.name} (version ${t.version})` }));
  if (select !== undefined) sel.value = String(select);
}

async function openTable() {
  clearMessage();
  const id = $("cost-table").value;
  try {
    if (!id) {
      const t = await exampleTable();
      currentTable = t;
      renderLevels(t);
      $("versions").replaceChildren();
      $("table-status").textContent = t.fromExample ? "A new table, from the example; save it to use it." : "A new table: give each level's Cp and cost, then save it.";
    } else {
      const { data } = await api("GET", `/api/cost-tables/${id}`);
      currentTable = data.table;
      $("table-name").value = data.name;
      renderLevels(data.table);
      $("table-status").textContent = `Version ${data.version} of ${data.created_at}.`;
      await loadVersions(id);
    }
    renderPlans();
  } catch (err) {
    showError(err, "table-form");
  }
}

/** A starting table for the design: the example's for the two example designs, otherwise the three
 * standard levels of each characteristic at no cost, to be filled in. */
async function exampleTable() {
  const names = [...STEPS].sort().join(",");
  for (const file of ["examples/cost-table.json", "examples/eight-characteristics-costs.json"]) {
    const t = await (await fetch(file)).json();
    if (t.steps.map((s) => s.step).sort().join(",") === names) return { ...t, fromExample: true };
  }
  return { currency: "EUR", steps: STEPS.map((step) => ({ step, levels: Object.entries(LEVEL_CP).map(([level, cp]) => ({ level, cp, cost: 0 })) })) };
}

/** A table from a file, CSV (characteristic,level,cp,cost[,cpk][,currency]) or JSON, stored as a
 * new table named after the file; the server checks it and names the line of a bad row. */
async function loadTableFile() {
  clearMessage();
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
    $("table-status").textContent = `Loaded ${file.name} as version ${data.version} of “${data.name}”.`;
  } catch (err) {
    showError(err, "table-form");
  } finally {
    $("table-file").value = "";
  }
}

/** The stored table as a CSV file. */
async function downloadTable() {
  clearMessage();
  const id = $("cost-table").value;
  if (!id) {
    showMessage("Save the cost table first; then it can be downloaded as CSV.");
    return;
  }
  const headers = { accept: "text/csv" };
  const token = sessionStorage.getItem("tolplan-token");
  if (token) headers.authorization = `Bearer ${token}`;
  const res = await fetch(`/api/cost-tables/${id}`, { headers });
  if (!res.ok) return showError(new ApiError(res.status, await res.json().catch(() => null)), "table-form");
  const url = URL.createObjectURL(await res.blob());
  const a = el("a", { href: url, download: `${$("table-name").value || "cost-table"}.csv` });
  document.body.append(a);
  a.click();
  a.remove();
  URL.revokeObjectURL(url);
}

async function loadVersions(id) {
  const { data } = await api("GET", `/api/cost-tables/${id}/versions`);
  $("versions").replaceChildren(...data.versions.map((v) => el("li", { text: `version ${v.version}, ${v.created_at}: ` + v.table.steps.map((s) => `${s.step} ` + s.levels.map((l) => `${l.level} ${fmt(l.cost, 2)}`).join("/")).join("; ") })));
}

async function saveTable(ev) {
  ev.preventDefault();
  clearMessage();
  const table = tableFromForm();
  const id = $("cost-table").value;
  const button = $("save-table");
  button.disabled = true;
  try {
    const { data } = id ? await api("PUT", `/api/cost-tables/${id}`, { table }) : await api("POST", "/api/cost-tables", { name: $("table-name").value, table });
    currentTable = data.table;
    await loadTables(data.id);
    await loadVersions(data.id);
    const resolved = data.resolved_goals ?? [];
    $("table-status").textContent = `Saved as version ${data.version}.` + (resolved.length ? ` ${resolved.length} goal(s) on it solved again.` : "");
    renderPlans();
    if (currentGoal && resolved.some((r) => r.goal_id === currentGoal)) await showGoal(currentGoal);
  } catch (err) {
    showError(err, "table-form");
  } finally {
    button.disabled = false;
  }
}

let currentGoal = null;

async function loadGoals(select) {
  const { data } = await listAll("/api/optimisations", "optimisations");
  const sel = $("goal");
  sel.replaceChildren(el("option", { value: "", text: "(a new goal)" }));
  for (const g of data.optimisations) sel.append(el("option", { value: g.id, text: `${g.name} (table ${g.cost_table_id})` }));
  if (select !== undefined) sel.value = String(select);
}

async function solve(ev) {
  ev.preventDefault();
  clearMessage();
  const tableId = $("cost-table").value;
  if (!tableId) {
    showMessage("Save the cost table first: a goal is solved on a stored table (and again on each new version).");
    $("save-table").focus();
    return;
  }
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
  try {
    const { data } = await api("POST", "/api/optimisations", body);
    currentGoal = data.id;
    await loadGoals(data.id);
    await showGoal(data.id);
  } catch (err) {
    showError(err, "goal-form");
  } finally {
    button.disabled = false;
  }
}

/** Reads a goal until it is solved and its confirming run is done, showing each state. */
async function showGoal(id) {
  currentGoal = id;
  const box = $("goal-progress");
  for (;;) {
    const g = (await api("GET", `/api/optimisations/${id}`)).data;
    if (g.state !== "solved") {
      box.hidden = false;
      $("goal-progress-bar").max = g.surface.runs_total;
      $("goal-progress-bar").value = g.surface.runs_done;
      $("goal-progress-text").textContent = `${g.surface.runs_done} of ${g.surface.runs_total} Monte Carlo runs of the dispersion surface`;
      await sleep(400);
      continue;
    }
    box.hidden = true;
    renderSolution(g);
    await renderHistory(id);
    const conf = g.solution.confirmation, c = conf.state;
    // A run that shows the target missed makes the next round's version: follow it.
    const roundDue = c === "done" && conf.verdict?.missed_at_95 && g.solution.round < 3;
    if (!roundDue && (c === "done" || c === "failed" || c === "cancelled" || c === "not_submitted")) return;
    await sleep(500);
  }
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
  const c = r.certificate, conf = v.confirmation;
  const facts = [
    ["Proof", `${r.proved_optimal ? "proved optimal" : "not proved"}: lower bound ${fmt(r.lower_bound, 2)}, gap ${fmt(100 * r.gap, 4)} %, ${c.nodes_explored} nodes, ${c.relaxations_solved} relaxations (root bound ${fmt(c.root_bound, 2)})`],
    ["Method", c.method],
    ["Runner-up", r.runner_up ? `${mixLabel(r.runner_up.mix)}: ${fmt(r.runner_up.cost, 2)} ${cur} (+${fmt(r.runner_up.margin, 2)}), area ${fmt(r.runner_up.area_m2)} m²` : "none"],
    ["Continuous optimum", r.continuous.cost === null ? r.continuous.status : `${fmt(r.continuous.cost, 2)} ${cur} at Cp ` + STEPS.filter((s) => r.continuous.cp[s] !== undefined).map((s) => `${s} ${fmt(r.continuous.cp[s], 3)}`).join(", ")],
    ["Calibrated 95 % ellipse", `${fmt(r.predicted.ellipse95_area_m2)} m²`],
    ["Surface", `${r.surface_method === "linear" ? "linear (impact derivatives)" : "Monte Carlo"}: the mix is optimal for this surface; the confirming run judges it on the rockets`
      + (r.correction ? `; corrected by confirming runs (round ${r.correction.round}: range variance ×${fmt(r.correction.range_variance_scale, 3)}, drift ×${fmt(r.correction.drift_variance_scale, 3)})` : "")
      + (r.sampling ? (r.sampling.runner_up_could_overtake ? "; within its sampling error the chosen mix may miss the target (the runner-up could overtake)" : "; its sampling error cannot change the choice") : "")],
    ["Confirming Monte Carlo", confirmationText(conf, r)],
  ];
  drawDrivers($("solution-drivers"), r.contributions ?? []);
  $("solution-facts").replaceChildren(...facts.flatMap(([k, val]) => [el("dt", { text: k }), el("dd", { dataTestid: `fact-${k.toLowerCase().replace(/[^a-z]+/g, "-")}`, text: val })]));
  drawTradeoff(r);
}

/** The confirming run: its area with the one-sided 95 % bounds, and what that says of the target. */
function confirmationText(conf, r) {
  if (conf.state !== "done") return conf.state.replace(/_/g, " ");
  const v = conf.verdict;
  if (!v) return `${fmt(conf.area_m2)} m²: ${conf.confirmed ? "meets the target" : "misses the target"}`;
  const word = v.holds_at_95 ? "the target holds at 95 %" : v.missed_at_95 ? "the target is missed at 95 %: the surface is corrected and the goal solved again" : "the target holds within the run's sampling error";
  return `${fmt(v.area_m2)} m² from ${v.samples} rockets (one-sided 95 %: ${fmt(v.lower95_m2)} … ${fmt(v.upper95_m2)} m²): ${word}`;
}

function drawTradeoff(r) {
  const svg = $("tradeoff");
  svg.replaceChildren();
  const pts = r.tradeoff ?? [];
  const W = 640, H = 360, left = 64, bottom = 40, top = 12, right = 16;
  if (pts.length === 0) {
    svg.append(Object.assign(svgEl("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }), { textContent: "Too many mixes to draw the curve." }));
    return;
  }
  const areas = pts.map((p) => p.area_m2).concat([r.target_area_m2]), costs = pts.map((p) => p.cost);
  const [a0, a1, c0, c1] = [0, Math.max(...areas) * 1.05, Math.min(...costs) * 0.95, Math.max(...costs) * 1.05];
  const X = (a) => left + ((a - a0) / (a1 - a0)) * (W - left - right), Y = (c) => H - bottom - ((c - c0) / (c1 - c0 || 1)) * (H - bottom - top);
  const sa = niceStep((a1 - a0) / 6), sc = niceStep((c1 - c0) / 5);
  for (let a = 0; a <= a1; a += sa) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(a), x2: X(a), y1: top, y2: H - bottom }));
    svg.append(Object.assign(svgEl("text", { x: X(a), y: H - bottom + 16, "text-anchor": "middle" }), { textContent: fmt(a) }));
  }
  for (let c = Math.ceil(c0 / sc) * sc; c <= c1; c += sc) {
    svg.append(svgEl("line", { class: "grid-line", x1: left, x2: W - right, y1: Y(c), y2: Y(c) }));
    svg.append(Object.assign(svgEl("text", { x: left - 6, y: Y(c) + 4, "text-anchor": "end" }), { textContent: fmt(c) }));
  }
  svg.append(Object.assign(svgEl("text", { x: W - right, y: H - 4, "text-anchor": "end" }), { textContent: "predicted area, m² →" }));
  svg.append(Object.assign(svgEl("text", { x: 4, y: top + 2 }), { textContent: `↑ cost, ${r.currency}` }));
  svg.append(svgEl("polyline", { points: pts.map((p) => `${X(p.area_m2)},${Y(p.cost)}`).join(" "), fill: "none", stroke: "#8a939d", "stroke-width": 1.5 }));
  svg.append(svgEl("line", { class: "target-line", x1: X(r.target_area_m2), x2: X(r.target_area_m2), y1: top, y2: H - bottom, stroke: "#a4161a", "stroke-dasharray": "5 4", "stroke-width": 2 }));
  svg.append(Object.assign(svgEl("text", { x: X(r.target_area_m2) + 4, y: top + 14, fill: "#a4161a" }), { textContent: "target" }));
  for (const p of pts) {
    const chosen = Object.keys(r.mix).every((s) => p.mix[s] === r.mix[s]);
    const dot = svgEl("circle", { class: chosen ? "tradeoff-point chosen" : "tradeoff-point", cx: X(p.area_m2), cy: Y(p.cost), r: chosen ? 6 : 3.5, fill: chosen ? "#fff" : "#0b5cad", stroke: "#0b5cad", "stroke-width": chosen ? 3 : 1 });
    dot.append(Object.assign(svgEl("title"), { textContent: `${mixLabel(p.mix)}: ${fmt(p.cost, 2)}, ${fmt(p.area_m2)} m²` }));
    svg.append(dot);
  }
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
const rocketId = () => ($("rocket").value ? Number($("rocket").value) : null);

async function loadRockets(select) {
  const { data } = await listAll("/api/rockets", "rockets");
  const sel = $("rocket");
  sel.replaceChildren(el("option", { value: "", text: "Reference 122 mm rocket (the paper's four characteristics)" }));
  for (const r of data.rockets ?? []) sel.append(el("option", { value: r.id, text: r.name ?? `rocket ${r.id}` }));
  sel.append(el("option", { value: "example", text: "Add the example with eight characteristics…" }));
  if (select !== undefined) sel.value = String(select);
}

/** Switches the page to the chosen design: its characteristics, an example cost table, no plans. */
async function chooseRocket() {
  clearMessage();
  try {
    if ($("rocket").value === "example") {
      const design = await (await fetch(EXAMPLE_DESIGN)).json();
      const stored = (await listAll("/api/rockets", "rockets")).data.rockets.find((r) => r.name === design.name);
      const id = stored ? stored.id : (await api("POST", "/api/rockets", { design })).data.id;
      await loadRockets(id);
    }
    const path = rocketId() ? `/api/rockets/${rocketId()}` : "/api/rockets/reference";
    const rocket = (await api("GET", path)).data;
    useCharacteristics(rocket.design.characteristics);
    $("design-summary").textContent = `${rocket.design.name}: ${CHARS.length} characteristics.`;
    buildQualityGrid();
    plans.length = 0;
    renderPlans();
    $("cost-table").value = "";
    await openTable();
  } catch (err) {
    showError(err);
  }
}

async function start() {
  drawScatter();
  $("plan-form").onsubmit = evaluate;
  $("table-form").onsubmit = saveTable;
  $("goal-form").onsubmit = solve;
  $("cost-table").onchange = openTable;
  $("goal").onchange = () => $("goal").value && showGoal(Number($("goal").value)).catch((e) => showError(e));
  $("rocket").onchange = chooseRocket;
  $("table-file").onchange = loadTableFile;
  $("download-table").onclick = downloadTable;
  try {
    await loadRockets();
    await loadTables();
    await loadGoals();
    await chooseRocket();
  } catch (err) {
    showError(err);
  }
  document.body.dataset.ready = "true";
}
start();
