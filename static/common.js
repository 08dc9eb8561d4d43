// What the planning page and the printable report share: number formatting, element builders, and
// the API client (RFC 9457 problems as ApiError, the bearer token asked for once per session).
// Classic scripts sharing globals: nothing here is fetched from anywhere but this server.
"use strict";

const $ = (id) => document.getElementById(id);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** A number with thin-space thousands and a true minus: "−12 345.6"; "—" when there is none. */
function fmt(x, digits = 0) {
  if (x === null || x === undefined || !Number.isFinite(x)) return "—";
  const s = Math.abs(x).toFixed(digits);
  const [int, frac] = s.split(".");
  const grouped = int.replace(/\B(?=(\d{3})+(?!\d))/g, "\u202f");
  return (x < 0 && Number(s) !== 0 ? "−" : "") + grouped + (frac ? "." + frac : "");
}

/** A ppm figure with the digits it needs: "474", "2.7", "0.038", "0" (the page's capability view and the report). */
const ppmText = (x) => (x === null || x === undefined ? "—" : x >= 100 ? fmt(x) : x >= 1 ? fmt(x, 1) : x <= 0 ? "0" : fmt(x, Math.min(8, 1 - Math.floor(Math.log10(x)))));

/** A share as a percentage: "94.8 %"; "—" when there is none. */
function pct(x, digits = 1) {
  return x === null || x === undefined || !Number.isFinite(x) ? "—" : `${fmt(100 * x, digits)} %`;
}

// The server stores and answers times in UTC (ISO 8601). People read them in their own form and
// zone, with the zone named, so that a printed report says when in words its reader can check.
// (dateStyle/timeStyle cannot be combined with timeZoneName, hence the fields one by one.)
const WHEN = new Intl.DateTimeFormat(undefined, { year: "numeric", month: "short", day: "numeric", hour: "2-digit", minute: "2-digit", timeZoneName: "short" });
/** A stored time in the reader's local form with its zone, "Dec 25, 2026, 05:24 AM UTC"; now when none is given. */
function when(iso) {
  const d = iso === undefined ? new Date() : new Date(iso);
  return Number.isNaN(d.getTime()) ? String(iso ?? "—") : WHEN.format(d);
}
/** The reader's calendar day of a time (now when none is given), "2026-12-25": for file names. */
function localDay(iso) {
  const d = iso ? new Date(iso) : new Date();
  const two = (n) => String(n).padStart(2, "0");
  return `${d.getFullYear()}-${two(d.getMonth() + 1)}-${two(d.getDate())}`;
}
/** A name made safe for a file name: "Reference 122 mm rocket" → "reference-122-mm-rocket". */
function slug(s) {
  const all = String(s ?? "").normalize("NFKD").replace(/[\u0300-\u036f]/g, "").toLowerCase().replace(/[^a-z0-9]+/g, "-").replace(/^-+|-+$/g, "");
  // At most 40 characters, cut between words where it can be.
  const head = all.slice(0, 41);
  const cut = head.length <= 40 ? head : head.includes("-") ? head.replace(/-[^-]*$/, "") : head.slice(0, 40);
  return cut || "design";
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null) continue;
    if (k === "text") e.textContent = v;
    else if (k.startsWith("data")) e.setAttribute(k.replace(/[A-Z]/g, (c) => "-" + c.toLowerCase()), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function svgEl(tag, attrs = {}, text) {
  const e = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** "LQ", "Cp 1.2", "LQ/Cpk 0.7": one characteristic's quality as a request gives it. */
const qualityText = (q) => (typeof q === "number" ? `Cp ${q}` : typeof q === "object" && q !== null ? `${q.level ?? "Cp " + q.cp}/Cpk ${q.cpk ?? q.mean}` : q);

// ---------------------------------------------------------------- the API
/** An answer that is not 2xx: the problem's detail, code and the field it names. */
class ApiError extends Error {
  constructor(status, body) {
    super(body?.detail ?? `HTTP ${status}`);
    this.status = status;
    this.code = body?.code;
    this.field = body?.field;
  }
}

const TOKEN_KEY = "tolplan-token";

let askingToken = null;
/** Asks for the token (once for any number of requests waiting on it); `refused` says the last one was wrong. */
function askToken(refused) {
  if (askingToken) return askingToken;
  askingToken = new Promise((resolve) => {
    const d = $("token-dialog");
    const error = $("token-error");
    error.hidden = !refused;
    error.textContent = refused ? "The server refused that token. Check it (tokens are case-sensitive) and try again." : "";
    $("token-input").setAttribute("aria-invalid", String(Boolean(refused)));
    const done = (ok) => {
      d.close();
      askingToken = null;
      resolve(ok);
    };
    $("token-form").onsubmit = (ev) => {
      ev.preventDefault();
      sessionStorage.setItem(TOKEN_KEY, $("token-input").value);
      done(true);
    };
    $("token-cancel").onclick = () => done(false);
    if (!d.open) d.showModal();
    $("token-input").select();
  });
  return askingToken;
}

function authHeaders(headers) {
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (token) headers.authorization = `Bearer ${token}`;
  return headers;
}

/** A request; a 401 asks for the token and tries again, for as long as the user gives one. */
async function request(method, path, { body, type = "application/json", accept = "application/json" } = {}) {
  for (;;) {
    const headers = authHeaders({ accept });
    if (body !== undefined) headers["content-type"] = type;
    const hadToken = Boolean(sessionStorage.getItem(TOKEN_KEY));
    const res = await fetch(path, { method, headers, body });
    if (res.status === 401 && $("token-dialog") && (await askToken(hadToken))) continue;
    return res;
  }
}

async function api(method, path, body) {
  const res = await request(method, path, { body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await res.json().catch(() => null);
  if (!res.ok) throw new ApiError(res.status, data);
  return { status: res.status, data };
}

/** A request with a text body of the given type (the CSV cost tables); answered in JSON. */
async function apiText(method, path, text, type) {
  const res = await request(method, path, { body: text, type });
  const data = await res.json().catch(() => null);
  if (!res.ok) throw new ApiError(res.status, data);
  return { status: res.status, data };
}

/** A GET answered as a Blob of the given type (CSV impacts, a cost table as CSV). */
async function apiBlob(path, accept) {
  const res = await request("GET", path, { accept });
  if (!res.ok) throw new ApiError(res.status, await res.json().catch(() => null));
  return res.blob();
}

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
  return items;
}

/** Offers a Blob as a download named `name`. */
function saveBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = el("a", { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

// The checks of a measured characteristic's capability, as the page and the report both name them.
const CHECK_KIND = { normality: "Normality", stability: "Stability", data: "Enough data" };

// A sheet goal's requirements and cells, as the page and the report both write them.
const REQ_KINDS = {
  pe_range: "PE in range", pe_deflection: "PE in deflection", sd_range: "σ in range", sd_deflection: "σ in deflection",
  cep: "CEP", paper_area: "paper's area", ellipse95_area: "95 % ellipse", box: "probability in a box", circle: "probability in a disk",
};
const PROBABILITY = ["box", "circle"];
const kindUnit = (kind) => (PROBABILITY.includes(kind) ? "probability" : kind.endsWith("_area") ? "m²" : "m");
/** A cell's value in its unit. */
const cellValue = (x, unit) => (unit === "probability" ? pct(x, 2) : unit === "m²" ? `${fmt(x)} m²` : `${fmt(x, 1)} ${unit}`);
/** A margin: a probability's in percentage points. */
/** A flown cell's value as judged: the controlled estimate where the run has one (the flown rockets
 * corrected by their linear predictions), with the plain one beside it; else the plain one. */
const flownText = (c) => {
  const ci = (v, e) => `${cellValue(v, c.unit)} [${cellValue(e[0], c.unit)}, ${cellValue(e[1], c.unit)}]`;
  return c.controlled ? `${ci(c.controlled.value, c.controlled.ci95)} controlled; plain ${ci(c.flown, c.flown_ci95)}` : ci(c.flown, c.flown_ci95);
};
const cellMargin = (x, unit) => (unit === "probability" ? `${fmt(100 * x, 2)} pp` : cellValue(x, unit));
/** A limit as it was typed: its own decimals, or its exponent when tiny. */
const written = (x) => (/e/.test(String(x)) ? String(x) : fmt(x, (String(x).split(".")[1] ?? "").length));
/** A requirement as written: "PE in range ≤ 0.0055 × range", "probability in a box 400 × 200 m ≥ 0.9 (20 km only)". */
function requirementText(q, budget) {
  const prob = PROBABILITY.includes(q.kind);
  const shape = q.kind === "box" ? ` ${written(q.length_m)} × ${written(q.width_m)} m${q.bias_m ? ` (mean point off by ${written(q.bias_m[0])}, ${written(q.bias_m[1])} m)` : ""}`
    : q.kind === "circle" ? ` of radius ${written(q.radius_m)} m` : "";
  let limit;
  if (budget) limit = `: ${prob ? "the largest" : "the smallest"} a budget of ${fmt(budget.per_rocket, 2)} per rocket buys${q.max_fraction_of_range !== undefined ? ", per range" : ""}`;
  else if (prob) limit = ` ≥ ${written(q.min_probability)}`;
  else if (q.max_fraction_of_range !== undefined) limit = ` ≤ ${written(q.max_fraction_of_range)} × range`;
  else limit = ` ≤ ${written(q.max)} ${kindUnit(q.kind)}`;
  return REQ_KINDS[q.kind] + shape + limit + (q.conditions?.length ? ` (${q.conditions.join(", ")} only)` : "");
}
