// The page's charts, drawn as SVG from the API's answers (the planning page and the report share
// them): the impact scatter with both areas and the aim point, what drives a plan, and the trade-off
// of cost against area. Each chart carries its own legend, so an exported SVG or PNG explains itself.
"use strict";

/** A round tick step (1, 2 or 5 × 10^k) at least `raw`. */
function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

/**
 * Semi-axes and angle of the 95 % ellipse from σ, ρ and its squared Mahalanobis radius q (x = drift,
 * y = range): the ellipse of the impacts' shape that holds 95 % of the rockets. A result stored before
 * q was kept (statistics version 1) has none, and is drawn at the normal theory's q = 5.99.
 */
function ellipse95(d) {
  const sx = d.drift.sd_m, sy = d.range.sd_m, c = d.correlation * sx * sy;
  const tr = sx * sx + sy * sy, det = sx * sx * sy * sy - c * c;
  const root = Math.sqrt(Math.max(0, (tr * tr) / 4 - det));
  const l1 = tr / 2 + root, l2 = tr / 2 - root;
  const k = d.ellipse95_radius2 > 0 ? d.ellipse95_radius2 : -2 * Math.log(0.05);
  const angle = Math.abs(c) < 1e-12 ? (sx >= sy ? 0 : Math.PI / 2) : Math.atan2(l1 - sx * sx, c);
  return { a: Math.sqrt(k * l1), b: Math.sqrt(k * Math.max(l2, 0)), angle };
}

/** A legend box in the chart's top right: rows of [a symbol drawn at (x, y), its text]. */
function legend(svg, width, rows) {
  const rowH = 17, w = 12 + Math.max(...rows.map(([, t]) => t.length)) * 6.4 + 30;
  const x0 = width - w - 6, y0 = 6;
  const g = svgEl("g", { class: "legend", "data-testid": "legend" });
  g.append(svgEl("rect", { x: x0, y: y0, width: w, height: rows.length * rowH + 8, fill: "#fff", "fill-opacity": 0.92, stroke: "#d0d5db", rx: 4 }));
  rows.forEach(([symbol, text], k) => {
    const y = y0 + 12 + k * rowH;
    const entry = svgEl("g", { class: "legend-entry" });
    symbol(entry, x0 + 16, y);
    entry.append(svgEl("text", { x: x0 + 32, y: y + 4 }, text));
    g.append(entry);
  });
  svg.append(g);
}
const symbols = {
  dot: (color) => (g, x, y) => g.append(svgEl("circle", { cx: x, cy: y, r: 4, fill: color, "fill-opacity": 0.6 })),
  line: (color, dash) => (g, x, y) => g.append(svgEl("line", { x1: x - 10, x2: x + 10, y1: y, y2: y, stroke: color, "stroke-width": 2, ...(dash ? { "stroke-dasharray": dash } : {}) })),
  cross: (color) => (g, x, y) => g.append(crossPath(x, y, 6, color)),
  ring: (color) => (g, x, y) => g.append(svgEl("circle", { cx: x, cy: y, r: 5, fill: "#fff", stroke: color, "stroke-width": 3 })),
  diamond: (color) => (g, x, y) => g.append(diamondPath(x, y, 6, color)),
};
function crossPath(x, y, r, color) {
  return svgEl("path", { d: `M${x - r},${y}H${x + r}M${x},${y - r}V${y + r}`, stroke: color, "stroke-width": 2.5, fill: "none" });
}
function diamondPath(x, y, r, color) {
  return svgEl("path", { d: `M${x},${y - r}L${x + r},${y}L${x},${y + r}L${x - r},${y}Z`, fill: "#fff", stroke: color, "stroke-width": 2.5 });
}

/**
 * The impact points of up to three plans, each with the paper's ellipse (solid, on the two 95 %
 * prediction intervals) and the 95 % ellipse (dashed, holding 95 % of the rockets), and the aim point(s), on
 * equal scales. `plans`: [{id, color, label, evaluation}] as the API answers an evaluation.
 */
function drawScatter(svg, plans) {
  svg.replaceChildren();
  const W = 640, H = 480, pad = 48;
  if (plans.length === 0) {
    svg.append(svgEl("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, "Evaluate a plan to see its impact points."));
    return;
  }
  const aims = [...new Set(plans.map((p) => p.evaluation.request.scenario.aim.range_m))];
  const xs = [0], ys = [...aims];
  for (const p of plans) {
    const d = p.evaluation.result.dispersion;
    for (const i of p.evaluation.impacts) { xs.push(i.drift_m); ys.push(i.range_m); }
    xs.push(...d.drift.pi95_m);
    ys.push(...d.range.pi95_m);
    const e = ellipse95(d);
    xs.push(d.drift.mean_m - e.a, d.drift.mean_m + e.a);
    ys.push(d.range.mean_m - e.a, d.range.mean_m + e.a);
  }
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  // Equal scales in both directions, centred; room on the right for the legend.
  const scale = Math.min((W - 2 * pad - 150) / (x1 - x0 || 1), (H - 2 * pad) / (y1 - y0 || 1));
  const cx = (x0 + x1) / 2 + 75 / scale, cy = (y0 + y1) / 2;
  const X = (x) => W / 2 + (x - cx) * scale, Y = (y) => H / 2 - (y - cy) * scale;
  const step = niceStep(Math.max(W, H) / scale / 8);
  const gx0 = Math.ceil((cx - W / 2 / scale) / step) * step, gy0 = Math.ceil((cy - H / 2 / scale) / step) * step;
  for (let x = gx0; X(x) < W; x += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(x), x2: X(x), y1: 0, y2: H - 20 }));
    svg.append(svgEl("text", { x: X(x), y: H - 6, "text-anchor": "middle" }, fmt(x)));
  }
  for (let y = gy0; Y(y) > 0; y += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: 40, x2: W, y1: Y(y), y2: Y(y) }));
    svg.append(svgEl("text", { x: 4, y: Y(y) + 4 }, fmt(y)));
  }
  svg.append(svgEl("text", { x: W - 4, y: H - 24, "text-anchor": "end" }, "drift, m →"));
  svg.append(svgEl("text", { x: 44, y: 14 }, "↑ range, m"));
  for (const p of plans) {
    const d = p.evaluation.result.dispersion;
    const g = svgEl("g", { "data-evaluation": p.id, fill: p.color, "fill-opacity": "0.45" });
    for (const i of p.evaluation.impacts) g.append(svgEl("circle", { class: "impact", cx: X(i.drift_m), cy: Y(i.range_m), r: 1.8 }));
    svg.append(g);
    const mx = d.drift.mean_m, my = d.range.mean_m;
    svg.append(svgEl("ellipse", { class: "paper-ellipse", cx: X(mx), cy: Y(my), rx: ((d.drift.pi95_m[1] - d.drift.pi95_m[0]) / 2) * scale, ry: ((d.range.pi95_m[1] - d.range.pi95_m[0]) / 2) * scale, fill: "none", stroke: p.color, "stroke-width": 2 }));
    const e = ellipse95(d);
    svg.append(svgEl("ellipse", { class: "ellipse95", cx: X(mx), cy: Y(my), rx: e.a * scale, ry: e.b * scale, fill: "none", stroke: p.color, "stroke-width": 2, "stroke-dasharray": "6 4", transform: `rotate(${(-e.angle * 180) / Math.PI} ${X(mx)} ${Y(my)})` }));
  }
  for (const range of aims) {
    const mark = crossPath(X(0), Y(range), 8, "#a4161a");
    mark.setAttribute("class", "aim-point");
    mark.setAttribute("data-range-m", range);
    mark.append(svgEl("title", {}, `aim point: range ${fmt(range)} m on the line of fire`));
    svg.append(mark);
  }
  legend(svg, W, [
    ...plans.map((p) => [symbols.dot(p.color), p.label]),
    [symbols.line("#5b6470"), "paper's ellipse (on the 95 % intervals)"],
    [symbols.line("#5b6470", "6 4"), "95 % ellipse (holds 95 %)"],
    [symbols.cross("#a4161a"), "aim point"],
  ]);
}

/** A Pareto chart of contributions: one bar per term, its area share, largest first, with the range and drift shares. */
function drawDrivers(svg, contributions, labels = {}) {
  svg.replaceChildren();
  const rows = contributions.slice(0, 8);
  const left = 170, right = 420, top = 12, rowH = Math.min(24, (210 - top) / Math.max(rows.length, 1));
  svg.setAttribute("viewBox", `0 0 640 ${top + rows.length * rowH + 8}`);
  rows.forEach((c, k) => {
    const y = top + k * rowH;
    const w = Math.max(0, c.area_share) * (right - left);
    const name = svgEl("text", { x: left - 6, y: y + rowH * 0.65, "text-anchor": "end" }, c.name);
    if (labels[c.name]) name.append(svgEl("title", {}, labels[c.name]));
    svg.append(name);
    svg.append(svgEl("rect", { x: left, y: y + 2, width: w, height: rowH - 6, fill: "#1f6fb2", "data-testid": "driver-bar", "data-name": c.name, "data-share": c.area_share }));
    svg.append(svgEl("text", { x: left + w + 4, y: y + rowH * 0.65 }, `${fmt(100 * c.area_share, 1)} % (range ${fmt(100 * c.range_share, 1)} %, drift ${fmt(100 * c.drift_share, 1)} %)`));
  });
}

const sameMix = (a, b) => Object.keys(a).every((s) => a[s] === b[s]);

/**
 * Cost against predicted area of every non-dominated mix, the target as a dashed line, the chosen mix
 * (for a goal no mix meets, the smallest reachable) ringed and the runner-up as a diamond, each labelled with its cost; the cheapest and the smallest
 * area are labelled too. `short(mix)` names a mix in a tooltip. `r` is a solution's result.
 */
function drawTradeoff(svg, r, short) {
  svg.replaceChildren();
  // The runner-up need not be on the curve (a dominated mix can be the second cheapest that meets
  // the target): then it is drawn beside it.
  const curve = r.tradeoff ?? [];
  const offCurve = r.runner_up && !curve.some((p) => sameMix(r.runner_up.mix, p.mix)) ? [{ ...r.runner_up, offCurve: true }] : [];
  const pts = curve.concat(offCurve);
  const W = 640, H = 360, left = 64, bottom = 40, top = 12, right = 16;
  if (curve.length === 0) {
    svg.append(svgEl("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, "Too many mixes to draw the curve."));
    return;
  }
  const areas = pts.map((p) => p.area_m2).concat([r.target_area_m2]), costs = pts.map((p) => p.cost);
  const [a0, a1, c0, c1] = [0, Math.max(...areas) * 1.05, Math.min(...costs) * 0.95, Math.max(...costs) * 1.05];
  const X = (a) => left + ((a - a0) / (a1 - a0)) * (W - left - right), Y = (c) => H - bottom - ((c - c0) / (c1 - c0 || 1)) * (H - bottom - top);
  const sa = niceStep((a1 - a0) / 6), sc = niceStep((c1 - c0) / 5);
  for (let a = 0; a <= a1; a += sa) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(a), x2: X(a), y1: top, y2: H - bottom }));
    svg.append(svgEl("text", { x: X(a), y: H - bottom + 16, "text-anchor": "middle" }, fmt(a)));
  }
  for (let c = Math.ceil(c0 / sc) * sc; c <= c1; c += sc) {
    svg.append(svgEl("line", { class: "grid-line", x1: left, x2: W - right, y1: Y(c), y2: Y(c) }));
    svg.append(svgEl("text", { x: left - 6, y: Y(c) + 4, "text-anchor": "end" }, fmt(c)));
  }
  svg.append(svgEl("text", { x: W - right, y: H - 4, "text-anchor": "end" }, "predicted area, m² →"));
  svg.append(svgEl("text", { x: 4, y: top + 2 }, `↑ cost, ${r.currency}`));
  svg.append(svgEl("polyline", { points: curve.map((p) => `${X(p.area_m2)},${Y(p.cost)}`).join(" "), fill: "none", stroke: "#8a939d", "stroke-width": 1.5 }));
  svg.append(svgEl("line", { class: "target-line", x1: X(r.target_area_m2), x2: X(r.target_area_m2), y1: top, y2: H - bottom, stroke: "#a4161a", "stroke-dasharray": "5 4", "stroke-width": 2 }));
  svg.append(svgEl("text", { x: X(r.target_area_m2) + 4, y: H - bottom - 6, fill: "#a4161a" }, `target ${fmt(r.target_area_m2)} m²`));
  const cheapest = curve.reduce((a, b) => (b.cost < a.cost ? b : a), curve[0]);
  const smallest = curve.reduce((a, b) => (b.area_m2 < a.area_m2 ? b : a), curve[0]);
  const labels = [];
  for (const p of pts) {
    const chosen = sameMix(r.mix, p.mix);
    const runnerUp = r.runner_up && sameMix(r.runner_up.mix, p.mix);
    const x = X(p.area_m2), y = Y(p.cost);
    const tip = svgEl("title", {}, `${short(p.mix)}: ${fmt(p.cost, 2)} ${r.currency}, ${fmt(p.area_m2)} m²`);
    let mark;
    if (chosen) mark = svgEl("circle", { class: "tradeoff-point chosen", cx: x, cy: y, r: 6, fill: "#fff", stroke: "#0b5cad", "stroke-width": 3 });
    else if (runnerUp) { mark = diamondPath(x, y, 7, "#c2410c"); mark.setAttribute("class", p.offCurve ? "runner-up" : "tradeoff-point runner-up"); }
    else mark = svgEl("circle", { class: "tradeoff-point", cx: x, cy: y, r: 3.5, fill: "#0b5cad", stroke: "#0b5cad", "stroke-width": 1 });
    mark.append(tip);
    svg.append(mark);
    // A goal no mix meets has no chosen mix: its answer is the smallest area reachable.
    const word = chosen ? (r.feasible ? "chosen" : "smallest reachable") : runnerUp ? "runner-up" : p === cheapest ? "cheapest" : p === smallest ? "smallest area" : null;
    if (word) labels.push({ x, y, text: `${word}: ${fmt(p.cost, 2)}`, kind: word });
  }
  // Labels to the right of their point (left when near the edge), nudged apart vertically.
  labels.sort((a, b) => a.y - b.y);
  let lastY = -Infinity;
  for (const l of labels) {
    const y = Math.max(l.y - 8, lastY + 14);
    lastY = y;
    const toLeft = l.x > W - 170;
    svg.append(svgEl("text", { class: "point-label", "data-kind": l.kind, x: l.x + (toLeft ? -9 : 9), y, "text-anchor": toLeft ? "end" : "start" }, l.text));
  }
  legend(svg, W, [
    [symbols.dot("#0b5cad"), "a non-dominated mix"],
    [symbols.ring("#0b5cad"), r.feasible ? "the chosen mix" : "the smallest reachable (no mix meets the target)"],
    ...(r.runner_up ? [[symbols.diamond("#c2410c"), "the runner-up"]] : []),
    [symbols.line("#a4161a", "5 4"), "the target"],
  ]);
}

// ---------------------------------------------------------------- export
/** The chart as a standalone SVG document: the page's chart styles copied in, its size fixed. */
function svgDocument(svg) {
  const copy = svg.cloneNode(true);
  const [, , w, h] = (svg.getAttribute("viewBox") ?? "0 0 640 480").split(/\s+/).map(Number);
  copy.setAttribute("xmlns", "http://www.w3.org/2000/svg");
  copy.setAttribute("width", w);
  copy.setAttribute("height", h);
  const style = svgEl("style", {}, "text{font:12px system-ui,sans-serif;fill:#1b1f24}.grid-line{stroke:#e5e8eb;stroke-width:1}.axis{stroke:#8a939d}");
  copy.prepend(style, svgEl("rect", { width: w, height: h, fill: "#fff" }));
  return { text: '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(copy), w, h };
}

function downloadSvg(svg, name) {
  saveBlob(new Blob([svgDocument(svg).text], { type: "image/svg+xml" }), `${name}.svg`);
}

/** The chart drawn onto a canvas at twice its size and saved as PNG. */
async function downloadPng(svg, name) {
  const { text, w, h } = svgDocument(svg);
  const url = URL.createObjectURL(new Blob([text], { type: "image/svg+xml" }));
  try {
    const img = new Image();
    await new Promise((ok, bad) => { img.onload = ok; img.onerror = () => bad(new Error("the chart could not be drawn as an image")); img.src = url; });
    const canvas = el("canvas", { width: 2 * w, height: 2 * h });
    const ctx = canvas.getContext("2d");
    ctx.scale(2, 2);
    ctx.drawImage(img, 0, 0, w, h);
    const png = await new Promise((ok) => canvas.toBlob(ok, "image/png"));
    saveBlob(png, `${name}.png`);
  } finally {
    URL.revokeObjectURL(url);
  }
}

/** Wires every `data-export-svg` / `data-export-png` button to the chart it names. */
function wireExports(prefix) {
  for (const b of document.querySelectorAll("[data-export-svg], [data-export-png]")) {
    const id = b.dataset.exportSvg ?? b.dataset.exportPng;
    b.setAttribute("aria-label", `Download the ${id.replace(/-/g, " ")} chart as ${b.dataset.exportSvg ? "SVG" : "PNG"}`);
    b.onclick = () => (b.dataset.exportSvg ? downloadSvg($(id), `${prefix()}-${id}`) : downloadPng($(id), `${prefix()}-${id}`));
  }
}

// ---------------------------------------------------------------- capability: histogram and control charts
// Drawn in a 320-unit-wide box and shown near that width, so their 12-unit text stays legible on a
// 360 px phone; the caption under each (HTML) says what the marks are.

/** Round ticks over [lo, hi], about `count` of them, with the decimals their step needs. */
function ticksOver(lo, hi, count) {
  const step = niceStep((hi - lo) / count || 1);
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const values = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) values.push(Number(v.toFixed(digits + 2)));
  return { values, digits };
}
const normalPdf = (x, m, s) => Math.exp(-0.5 * ((x - m) / s) ** 2) / (s * Math.sqrt(2 * Math.PI));

/**
 * The histogram of a characteristic's measured values (capability report entry `ch`) with its
 * specification limits (both, or for a magnitude the upper only) and the fitted distribution, scaled
 * to the counts: the normal of the mean and the overall σ, or for a magnitude (and the size of two
 * components) the half-normal of scale σ overall.
 */
function drawHistogram(svg, ch) {
  svg.replaceChildren();
  const W = 320, H = 196, left = 30, right = 10, top = 24, bottom = 34;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const values = ch.values.filter(Number.isFinite);
  const half = ch.form !== "signed";
  const sigma = ch.figures.sigma_overall, mean = ch.figures.mean;
  const pdf = half ? (x) => (x < 0 ? 0 : 2 * normalPdf(x, 0, sigma)) : (x) => normalPdf(x, mean, sigma);
  if (values.length === 0) return;
  const dmin = Math.min(...values), dmax = Math.max(...values);
  // The x range: the data, the limits and the curve's body (±3.5 σ, or 0 to 3.5 σ).
  let lo = Math.min(dmin, ch.lsl ?? Infinity, half ? 0 : mean - 3.5 * sigma);
  let hi = Math.max(dmax, ch.usl ?? -Infinity, half ? 3.5 * sigma : mean + 3.5 * sigma);
  const pad = 0.04 * (hi - lo || 1);
  if (!half) lo -= pad;
  hi += pad;
  const k = Math.max(5, Math.min(16, Math.ceil(Math.sqrt(values.length))));
  const width = (dmax - dmin || Math.abs(dmax) || 1) / k;
  const start = dmin;
  const counts = new Array(Math.ceil((dmax - start) / width + 1e-9) || 1).fill(0);
  for (const v of values) counts[Math.min(counts.length - 1, Math.floor((v - start) / width))]++;
  const curve = [];
  for (let i = 0; i <= 120; i++) {
    const x = lo + ((hi - lo) * i) / 120;
    curve.push([x, values.length * width * pdf(x)]);
  }
  const ymax = Math.max(...counts, ...curve.map(([, y]) => y)) * 1.08;
  const X = (x) => left + ((x - lo) / (hi - lo)) * (W - left - right);
  const Y = (y) => H - bottom - (y / ymax) * (H - bottom - top);
  const yt = ticksOver(0, ymax, 3);
  for (const y of yt.values.filter((y) => Number.isInteger(y))) {
    svg.append(svgEl("line", { class: "grid-line", x1: left, x2: W - right, y1: Y(y), y2: Y(y) }));
    svg.append(svgEl("text", { x: left - 4, y: Y(y) + 4, "text-anchor": "end" }, fmt(y)));
  }
  const xt = ticksOver(lo, hi, 4);
  for (const x of xt.values) {
    svg.append(svgEl("line", { class: "axis", x1: X(x), x2: X(x), y1: H - bottom, y2: H - bottom + 4 }));
    svg.append(svgEl("text", { x: X(x), y: H - bottom + 16, "text-anchor": "middle" }, fmt(x, xt.digits)));
  }
  svg.append(svgEl("line", { class: "axis", x1: left, x2: W - right, y1: H - bottom, y2: H - bottom }));
  svg.append(svgEl("text", { x: W - right, y: H - 3, "text-anchor": "end" }, `${half ? "size" : "value"}, ${ch.unitText ?? ch.unit} →`));
  svg.append(svgEl("text", { x: 2, y: 12 }, "parts"));
  counts.forEach((n, i) => {
    if (n === 0) return;
    const x0 = X(start + i * width), x1 = X(start + (i + 1) * width);
    const bar = svgEl("rect", { class: "bar", x: x0, y: Y(n), width: Math.max(0.5, x1 - x0), height: Y(0) - Y(n) });
    bar.append(svgEl("title", {}, `${n} part${n === 1 ? "" : "s"} from ${fmt(start + i * width, xt.digits + 2)} to ${fmt(start + (i + 1) * width, xt.digits + 2)}`));
    svg.append(bar);
  });
  const fit = svgEl("polyline", { class: "fit-curve", points: curve.map(([x, y]) => `${X(x).toFixed(1)},${Y(y).toFixed(1)}`).join(" ") });
  fit.append(svgEl("title", {}, half ? `half-normal, scale σ ${fmt(sigma, 4)}` : `normal, mean ${fmt(mean, 4)}, σ overall ${fmt(sigma, 4)}`));
  svg.append(fit);
  if (!half) svg.append(svgEl("line", { class: "mean-line", x1: X(mean), x2: X(mean), y1: top, y2: H - bottom }));
  // The limits, labelled inside the tolerance so that the labels stay in the box.
  for (const [name, value, anchor] of [["LSL", ch.lsl, "start"], ["USL", ch.usl, "end"]]) {
    if (value === null || value === undefined) continue;
    const line = svgEl("line", { class: `spec-limit ${name.toLowerCase()}`, x1: X(value), x2: X(value), y1: top - 6, y2: H - bottom, "data-value": value });
    line.append(svgEl("title", {}, `${name} ${value}`));
    svg.append(line);
    svg.append(svgEl("text", { class: "spec-label halo", x: X(value) + (anchor === "start" ? 3 : -3), y: top + 6, "text-anchor": anchor }, `${name} ${written(value)}`));
  }
}

const CHART_NAMES = { I: "I: individual values", MR: "MR: moving ranges", Xbar: "X̄: subgroup means", S: "S: subgroup standard deviations" };

/**
 * One control chart of a capability report (`chart`: {name, points [{index, value, lcl, center,
 * ucl}], violations [{index, rule, text}]}): the points in order, the centre line and the control
 * limits (steps where the subgroup sizes differ), the points that break a rule marked `.violation`
 * with their rules in a tooltip.
 */
function drawControlChart(svg, chart) {
  svg.replaceChildren();
  const W = 320, H = 150, left = 44, right = 30, top = 22, bottom = 24;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  svg.dataset.chart = chart.name;
  const pts = chart.points.filter((p) => Number.isFinite(p.value));
  svg.append(svgEl("text", { x: 2, y: 13, class: "chart-name" }, CHART_NAMES[chart.name] ?? chart.name));
  if (pts.length === 0) {
    svg.append(svgEl("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, "no points to chart"));
    return;
  }
  const ys = pts.flatMap((p) => [p.value, p.lcl, p.center, p.ucl]).filter((v) => v !== null && Number.isFinite(v));
  let y0 = Math.min(...ys), y1 = Math.max(...ys);
  const pad = 0.06 * (y1 - y0 || Math.abs(y1) || 1);
  y0 -= pad;
  y1 += pad;
  const i0 = pts[0].index, i1 = Math.max(pts[pts.length - 1].index, i0 + 1);
  const X = (i) => left + ((i - i0) / (i1 - i0)) * (W - left - right);
  const Y = (v) => H - bottom - ((v - y0) / (y1 - y0)) * (H - bottom - top);
  const yt = ticksOver(y0, y1, 4);
  for (const v of yt.values) {
    svg.append(svgEl("line", { class: "grid-line", x1: left, x2: W - right, y1: Y(v), y2: Y(v) }));
    svg.append(svgEl("text", { x: left - 4, y: Y(v) + 4, "text-anchor": "end" }, fmt(v, yt.digits)));
  }
  const xt = ticksOver(i0, i1, 5);
  for (const i of xt.values.filter(Number.isInteger)) {
    svg.append(svgEl("line", { class: "axis", x1: X(i), x2: X(i), y1: H - bottom, y2: H - bottom + 4 }));
    svg.append(svgEl("text", { x: X(i), y: H - bottom + 16, "text-anchor": "middle" }, String(i)));
  }
  svg.append(svgEl("line", { class: "axis", x1: left, x2: W - right, y1: H - bottom, y2: H - bottom }));
  // A limit as steps: flat over each point's half-interval either side.
  const half = (W - left - right) / (i1 - i0) / 2;
  const steps = (key) => pts.filter((p) => p[key] !== null && Number.isFinite(p[key]))
    .map((p) => `${Math.max(left, X(p.index) - half).toFixed(1)},${Y(p[key]).toFixed(1)} ${Math.min(W - right, X(p.index) + half).toFixed(1)},${Y(p[key]).toFixed(1)}`).join(" ");
  // The lines' names in the right margin, level with each line's last value (kept 11 apart).
  const last = pts[pts.length - 1];
  const named = [];
  for (const [key, cls, name] of [["ucl", "control-limit ucl", "UCL"], ["center", "center-line", "CL"], ["lcl", "control-limit lcl", "LCL"]]) {
    const d = steps(key);
    if (!d) continue;
    const line = svgEl("polyline", { class: cls, points: d });
    line.append(svgEl("title", {}, `${name} ${fmt(last[key], yt.digits + 2)}`));
    svg.append(line);
    const y = Math.max(Y(last[key]) + 4, (named[named.length - 1] ?? -Infinity) + 11);
    named.push(y);
    svg.append(svgEl("text", { class: key === "center" ? "line-name center" : "line-name limit", x: W - right + 3, y }, name));
  }
  svg.append(svgEl("polyline", { class: "series", points: pts.map((p) => `${X(p.index).toFixed(1)},${Y(p.value).toFixed(1)}`).join(" ") }));
  const broken = new Map();
  for (const v of chart.violations) broken.set(v.index, [...(broken.get(v.index) ?? []), v]);
  for (const p of pts) {
    const vs = broken.get(p.index);
    const dot = svgEl("circle", { class: vs ? "point violation" : "point", cx: X(p.index), cy: Y(p.value), r: vs ? 3.6 : 2.2, "data-index": p.index });
    const rules = vs ? [...new Set(vs.map((v) => v.rule))] : [];
    if (vs) dot.dataset.rules = rules.join(",");
    dot.append(svgEl("title", {}, vs ? vs.map((v) => `Rule ${v.rule}: ${v.text}`).join("\n") : `point ${p.index}: ${fmt(p.value, yt.digits + 2)}`));
    svg.append(dot);
  }
}
