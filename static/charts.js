// The page's charts, drawn as SVG from the API's answers (the planning page and the report share
// them): the impact scatter with both areas and the aim point, what drives a plan (a Pareto of the
// characteristics' shares with its cumulative line), and the trade-off of cost against area. Each
// chart carries its own legend, and an export carries a title line saying what it is of, so an
// exported SVG or PNG explains itself.
"use strict";

/** A round tick step (1, 2 or 5 × 10^k) at least `raw`. */
function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

// ---------------------------------------------------------------- layout: wide, or a phone's
// A chart is laid out 640 units wide and shown scaled to its box. On a phone that box is some 310 px,
// which would draw the 12-unit text at 6 px; so below PHONE_PX of rendered width a chart is laid out
// in as many units as it has pixels (at least 280), its legend under the plot rather than beside
// it: its text is then drawn at 12 px. It is drawn again when its width calls for the other layout
// (or changes, in the phone's), and in the wide one for print.
const PHONE_PX = 480;
const laidOut = new Set();
let printing = false;

/** The width, in the chart's own units, to lay `svg` out in: `wide`, or on a phone its width in px. */
function layoutWidth(svg, wide) {
  if (printing) return wide;
  const px = svg.getBoundingClientRect().width;
  return px > 0 && px < PHONE_PX ? Math.max(280, Math.floor(px)) : wide;
}

function redraw(svg) {
  const c = svg.chart;
  c.width = layoutWidth(svg, c.wide);
  svg.dataset.layout = c.width < c.wide ? "phone" : "wide";
  c.draw(c.width);
}

const onResize = typeof ResizeObserver === "function"
  ? new ResizeObserver((entries) => {
    for (const { target } of entries) if (target.chart && layoutWidth(target, target.chart.wide) !== target.chart.width) redraw(target);
  })
  : null;

/** Draws `svg` by `draw(W)` at the width its layout gives (`wide` units when wide), and again whenever that changes. */
function layoutChart(svg, wide, draw) {
  svg.chart = { wide, draw, width: null };
  laidOut.add(svg);
  onResize?.observe(svg);
  redraw(svg);
}
for (const [event, on] of [["beforeprint", true], ["afterprint", false]]) {
  addEventListener(event, () => {
    printing = on;
    for (const svg of laidOut) if (svg.isConnected) redraw(svg);
  });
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
  const k = radius2(d);
  const angle = Math.abs(c) < 1e-12 ? (sx >= sy ? 0 : Math.PI / 2) : Math.atan2(l1 - sx * sx, c);
  return { a: Math.sqrt(k * l1), b: Math.sqrt(k * Math.max(l2, 0)), angle };
}
const radius2 = (d) => (d.ellipse95_radius2 > 0 ? d.ellipse95_radius2 : -2 * Math.log(0.05));

/**
 * The share of a run's impacts inside each contour as drawScatter draws it, counted from the
 * impacts: the paper's ellipse (semi-axes the half-widths of the two 95 % intervals, about the mean)
 * and the 95 % ellipse (squared Mahalanobis distance from the mean, by σ and ρ, at most q). Null when
 * the run's impacts were pruned.
 */
function contourShares(evaluation) {
  const d = evaluation.result.dispersion, points = evaluation.impacts;
  if (!points?.length) return null;
  const mx = d.drift.mean_m, my = d.range.mean_m;
  const a = (d.drift.pi95_m[1] - d.drift.pi95_m[0]) / 2, b = (d.range.pi95_m[1] - d.range.pi95_m[0]) / 2;
  const sx = d.drift.sd_m, sy = d.range.sd_m, c = d.correlation * sx * sy, det = sx * sx * sy * sy - c * c, q = radius2(d);
  let paper = 0, inner = 0;
  for (const i of points) {
    const dx = i.drift_m - mx, dy = i.range_m - my;
    if ((dx / a) ** 2 + (dy / b) ** 2 <= 1) paper++;
    if ((sy * sy * dx * dx - 2 * c * dx * dy + sx * sx * dy * dy) / det <= q) inner++;
  }
  const n = points.length;
  return { n, paper: paper / n, ellipse95: inner / n, paperCount: paper, ellipse95Count: inner };
}

/**
 * A legend box: rows of [a symbol drawn at (x, y), its text], in the chart's top right, or at `at`
 * ({x, y}: under a phone's plot, as wide as the chart). Returns its height.
 */
function legend(svg, width, rows, at) {
  const rowH = 17, w = Math.min(12 + Math.max(...rows.map(([, t]) => t.length)) * 6.4 + 30, at ? width - 2 * at.x : Infinity);
  const x0 = at ? at.x : width - w - 6, y0 = at ? at.y : 6;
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
  return rows.length * rowH + 8;
}
const legendHeight = (rows) => rows.length * 17 + 8;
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
 * equal scales. `plans`: [{id, color, label, evaluation}] as the API answers an evaluation. With
 * `shares` (one plan), the legend gives the share of its rockets inside each contour (contourShares).
 */
function drawScatter(svg, plans, opts = {}) {
  layoutChart(svg, 640, (W) => scatterAt(svg, plans, opts, W));
}

function scatterAt(svg, plans, { shares = false }, W) {
  svg.replaceChildren();
  const phone = W < 640;
  const s = shares && plans.length === 1 ? contourShares(plans[0].evaluation) : null;
  const rows = [
    ...plans.map((p) => [symbols.dot(p.color), p.label]),
    [symbols.line("#5b6470"), s ? `paper's ellipse: ${pct(s.paper)} inside` : phone ? "paper's ellipse (95 % intervals)" : "paper's ellipse (on the 95 % intervals)"],
    [symbols.line("#5b6470", "6 4"), s ? `95 % ellipse: ${pct(s.ellipse95)} inside` : "95 % ellipse (holds 95 %)"],
    [symbols.cross("#a4161a"), "aim point"],
  ];
  // The plot's height; a phone's legend goes under it.
  const PH = phone ? Math.round(W * 0.9) : 480, pad = phone ? 30 : 48, side = phone ? 0 : 150;
  svg.setAttribute("viewBox", `0 0 ${W} ${phone && plans.length ? PH + legendHeight(rows) + 8 : PH}`);
  if (plans.length === 0) {
    svg.append(svgEl("text", { x: W / 2, y: PH / 2, "text-anchor": "middle" }, "Evaluate a plan to see its impact points."));
    return;
  }
  const aims = [...new Set(plans.map((p) => p.evaluation.request.scenario.aim.range_m))];
  const xs = [0], ys = [...aims];
  for (const p of plans) {
    const d = p.evaluation.result.dispersion;
    for (const i of p.evaluation.impacts ?? []) { xs.push(i.drift_m); ys.push(i.range_m); }
    xs.push(...d.drift.pi95_m);
    ys.push(...d.range.pi95_m);
    const e = ellipse95(d);
    xs.push(d.drift.mean_m - e.a, d.drift.mean_m + e.a);
    ys.push(d.range.mean_m - e.a, d.range.mean_m + e.a);
  }
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  // Equal scales in both directions, centred; room on the right for a wide chart's legend.
  const scale = Math.min((W - 2 * pad - side) / (x1 - x0 || 1), (PH - 2 * pad) / (y1 - y0 || 1));
  const cx = (x0 + x1) / 2 + side / 2 / scale, cy = (y0 + y1) / 2;
  const X = (x) => W / 2 + (x - cx) * scale, Y = (y) => PH / 2 - (y - cy) * scale;
  const step = niceStep(Math.max(W, PH) / scale / (phone ? 5 : 8));
  const gx0 = Math.ceil((cx - W / 2 / scale) / step) * step, gy0 = Math.ceil((cy - PH / 2 / scale) / step) * step;
  for (let x = gx0; X(x) < W; x += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(x), x2: X(x), y1: 0, y2: PH - 20 }));
    // (A label whose middle is at the very edge would be cut in half: only its grid line is drawn.)
    if (X(x) >= 18 && X(x) <= W - 18) svg.append(svgEl("text", { x: X(x), y: PH - 6, "text-anchor": "middle" }, fmt(x)));
  }
  for (let y = gy0; Y(y) > 0; y += step) {
    svg.append(svgEl("line", { class: "grid-line", x1: 40, x2: W, y1: Y(y), y2: Y(y) }));
    svg.append(svgEl("text", { x: 4, y: Y(y) + 4 }, fmt(y)));
  }
  svg.append(svgEl("text", { x: W - 4, y: PH - 24, "text-anchor": "end" }, "drift, m →"));
  svg.append(svgEl("text", { x: 44, y: 14 }, "↑ range, m"));
  for (const p of plans) {
    const d = p.evaluation.result.dispersion;
    const g = svgEl("g", { "data-evaluation": p.id, fill: p.color, "fill-opacity": "0.45" });
    for (const i of p.evaluation.impacts ?? []) g.append(svgEl("circle", { class: "impact", cx: X(i.drift_m), cy: Y(i.range_m), r: 1.8 }));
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
  legend(svg, W, rows, phone ? { x: 4, y: PH + 4 } : undefined);
}

/**
 * A Pareto chart of contributions: one bar per term, its share of the area, largest first, with the
 * cumulative share as a line over the bars (on the same 0–100 % scale) and each term's range and
 * drift shares beside it. Wide: the names left of the bars, the figures right of them; on a phone a
 * term's name and figures are a line, its bar under them.
 */
function drawDrivers(svg, contributions, labels = {}) {
  layoutChart(svg, 640, (W) => driversAt(svg, contributions, labels, W));
}

function driversAt(svg, contributions, labels, W) {
  svg.replaceChildren();
  const rows = contributions.slice(0, 8), phone = W < 640;
  let sum = 0;
  const cumulative = rows.map((c) => (sum += Math.max(0, c.area_share)));
  const top = 40, left = phone ? 4 : 150, right = phone ? W - 12 : 380;
  const rowH = phone ? 34 : Math.min(24, 200 / Math.max(rows.length, 1));
  const X = (share) => left + Math.min(1, share) * (right - left);
  const H = top + rows.length * rowH + 8;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  // What the marks are, and the share axis over the bars.
  svg.append(svgEl("rect", { x: left, y: 4, width: 14, height: 10, fill: "#1f6fb2" }), svgEl("text", { x: left + 19, y: 13 }, "share of the area"));
  const key = svgEl("g", { class: "cumulative-key" });
  symbols.line("#c2410c")(key, left + 170, 9);
  key.append(svgEl("circle", { cx: left + 170, cy: 9, r: 3, fill: "#c2410c" }), svgEl("text", { x: left + 185, y: 13 }, "cumulative share"));
  svg.append(key);
  for (const share of [0, 0.5, 1]) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(share), x2: X(share), y1: top - 4, y2: H - 6 }));
    const anchor = share === 0 ? "start" : share === 1 && phone ? "end" : "middle";
    svg.append(svgEl("text", { x: X(share), y: top - 8, "text-anchor": anchor }, `${fmt(100 * share)} %`));
  }
  // The bars, then the cumulative line over them, then the words (haloed: the line may cross them).
  const words = [];
  const centres = rows.map((c, k) => {
    const y = top + k * rowH, w = Math.max(0, Math.min(1, c.area_share)) * (right - left);
    const barY = phone ? y + 17 : y + 2, barH = phone ? 11 : rowH - 6;
    const name = svgEl("text", phone ? { x: left, y: y + 13, class: "halo" } : { x: left - 6, y: y + rowH * 0.65, "text-anchor": "end" }, c.name);
    if (labels[c.name]) name.append(svgEl("title", {}, labels[c.name]));
    svg.append(svgEl("rect", { x: left, y: barY, width: w, height: barH, fill: "#1f6fb2", "data-testid": "driver-bar", "data-name": c.name, "data-share": c.area_share }));
    const share = `${fmt(100 * c.area_share, 1)} %`;
    words.push(name, phone
      ? svgEl("text", { x: W - 4, y: y + 13, "text-anchor": "end", class: "halo" }, `${share}, cum. ${fmt(100 * cumulative[k], 1)} %`)
      : svgEl("text", { x: right + 8, y: y + rowH * 0.65 }, `${share} (range ${fmt(100 * c.range_share, 1)} %, drift ${fmt(100 * c.drift_share, 1)} %)`));
    return barY + barH / 2;
  });
  if (rows.length) svg.append(svgEl("polyline", { class: "cumulative-line", points: centres.map((y, k) => `${X(cumulative[k])},${y}`).join(" "), fill: "none", stroke: "#c2410c", "stroke-width": 1.5 }));
  svg.append(...words);
  centres.forEach((y, k) => {
    const dot = svgEl("circle", { class: "cumulative-point", cx: X(cumulative[k]), cy: y, r: 3, fill: "#c2410c", "data-cumulative": cumulative[k] });
    dot.append(svgEl("title", {}, `${rows.slice(0, k + 1).map((c) => c.name).join(" + ")}: ${fmt(100 * cumulative[k], 1)} % of the area`));
    svg.append(dot);
  });
}

const sameMix = (a, b) => Object.keys(a).every((s) => a[s] === b[s]);

/**
 * Cost against predicted area of every non-dominated mix, the target as a dashed line, the chosen mix
 * (for a goal no mix meets, the smallest reachable) ringed and the runner-up as a diamond, each labelled with its cost; the cheapest and the smallest
 * area are labelled too. `short(mix)` names a mix in a tooltip. `r` is a solution's result.
 */
function drawTradeoff(svg, r, short) {
  layoutChart(svg, 640, (W) => tradeoffAt(svg, r, short, W));
}

function tradeoffAt(svg, r, short, W) {
  svg.replaceChildren();
  // The runner-up need not be on the curve (a dominated mix can be the second cheapest that meets
  // the target): then it is drawn beside it.
  const curve = r.tradeoff ?? [];
  const offCurve = r.runner_up && !curve.some((p) => sameMix(r.runner_up.mix, p.mix)) ? [{ ...r.runner_up, offCurve: true }] : [];
  const pts = curve.concat(offCurve);
  const phone = W < 640;
  const rows = [
    [symbols.dot("#0b5cad"), "a non-dominated mix"],
    [symbols.ring("#0b5cad"), r.feasible ? "the chosen mix" : phone ? "the smallest reachable (none meets it)" : "the smallest reachable (no mix meets the target)"],
    ...(r.runner_up ? [[symbols.diamond("#c2410c"), "the runner-up"]] : []),
    [symbols.line("#a4161a", "5 4"), "the target"],
  ];
  // The plot's height; a phone's legend goes under it.
  const PH = phone ? Math.round(W * 0.85) : 360, left = phone ? 44 : 64, bottom = 40, top = 12, right = phone ? 10 : 16;
  svg.setAttribute("viewBox", `0 0 ${W} ${phone && curve.length ? PH + legendHeight(rows) + 8 : PH}`);
  if (curve.length === 0) {
    svg.append(svgEl("text", { x: W / 2, y: PH / 2, "text-anchor": "middle" }, "Too many mixes to draw the curve."));
    return;
  }
  const areas = pts.map((p) => p.area_m2).concat([r.target_area_m2]), costs = pts.map((p) => p.cost);
  const [a0, a1, c0, c1] = [0, Math.max(...areas) * 1.05, Math.min(...costs) * 0.95, Math.max(...costs) * 1.05];
  const X = (a) => left + ((a - a0) / (a1 - a0)) * (W - left - right), Y = (c) => PH - bottom - ((c - c0) / (c1 - c0 || 1)) * (PH - bottom - top);
  const sa = niceStep((a1 - a0) / (phone ? 3 : 6)), sc = niceStep((c1 - c0) / (phone ? 4 : 5));
  for (let a = 0; a <= a1; a += sa) {
    svg.append(svgEl("line", { class: "grid-line", x1: X(a), x2: X(a), y1: top, y2: PH - bottom }));
    svg.append(svgEl("text", { x: X(a), y: PH - bottom + 16, "text-anchor": a === 0 && phone ? "start" : "middle" }, fmt(a)));
  }
  for (let c = Math.ceil(c0 / sc) * sc; c <= c1; c += sc) {
    svg.append(svgEl("line", { class: "grid-line", x1: left, x2: W - right, y1: Y(c), y2: Y(c) }));
    svg.append(svgEl("text", { x: left - 6, y: Y(c) + 4, "text-anchor": "end" }, fmt(c)));
  }
  svg.append(svgEl("text", { x: W - right, y: PH - 4, "text-anchor": "end" }, "predicted area, m² →"));
  svg.append(svgEl("text", { x: 4, y: top + 2 }, `↑ cost, ${r.currency}`));
  svg.append(svgEl("polyline", { points: curve.map((p) => `${X(p.area_m2)},${Y(p.cost)}`).join(" "), fill: "none", stroke: "#8a939d", "stroke-width": 1.5 }));
  svg.append(svgEl("line", { class: "target-line", x1: X(r.target_area_m2), x2: X(r.target_area_m2), y1: top, y2: PH - bottom, stroke: "#a4161a", "stroke-dasharray": "5 4", "stroke-width": 2 }));
  const targetLeft = X(r.target_area_m2) > W - 130;
  svg.append(svgEl("text", { x: X(r.target_area_m2) + (targetLeft ? -4 : 4), y: PH - bottom - 6, fill: "#a4161a", "text-anchor": targetLeft ? "end" : "start" }, `target ${fmt(r.target_area_m2)} m²`));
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
    const toLeft = l.x > W - (phone ? 140 : 170);
    svg.append(svgEl("text", { class: "point-label", "data-kind": l.kind, x: l.x + (toLeft ? -9 : 9), y, "text-anchor": toLeft ? "end" : "start" }, l.text));
  }
  legend(svg, W, rows, phone ? { x: 4, y: PH + 4 } : undefined);
}

// ---------------------------------------------------------------- export
/** `text` in lines of at most `width` characters, broken between words. */
function wrapWords(text, width) {
  const lines = [];
  let line = "";
  // (Split at plain spaces only: a number's thin spaces and a time's narrow ones stay unbroken.)
  for (const word of text.split(/ +/)) {
    if (line && (line + " " + word).length > width) {
      lines.push(line);
      line = word;
    } else line = line ? `${line} ${word}` : word;
  }
  return line ? lines.concat(line) : lines;
}

/**
 * The chart as a standalone SVG document: its title lines above it (the first in bold: what the
 * chart is of; then the design's plans or goal with their mix, rockets, seed and date), wrapped to
 * its width, the page's chart styles copied in, its size fixed.
 */
function svgDocument(svg, lines = []) {
  const copy = svg.cloneNode(true);
  const [, , w, h] = (svg.getAttribute("viewBox") ?? "0 0 640 480").split(/\s+/).map(Number);
  const lineH = 16, title = lines.flatMap((l, k) => wrapWords(l, Math.floor((w - 12) / 6.6)).map((t) => [t, k === 0]));
  const top = title.length ? title.length * lineH + 8 : 0;
  copy.setAttribute("xmlns", "http://www.w3.org/2000/svg");
  copy.setAttribute("viewBox", `0 ${-top} ${w} ${h + top}`);
  copy.setAttribute("width", w);
  copy.setAttribute("height", h + top);
  const style = svgEl("style", {}, "text{font:12px system-ui,sans-serif;fill:#1b1f24}.export-title .chart-title{font-weight:600}.halo{paint-order:stroke;stroke:#fff;stroke-width:3px;stroke-linejoin:round}.grid-line{stroke:#e5e8eb;stroke-width:1}.axis{stroke:#8a939d}");
  const head = svgEl("g", { class: "export-title" });
  title.forEach(([t, bold], i) => head.append(svgEl("text", { x: 6, y: -top + lineH * (i + 1), ...(bold ? { class: "chart-title" } : {}) }, t)));
  copy.prepend(style, svgEl("rect", { x: 0, y: -top, width: w, height: h + top, fill: "#fff" }), head);
  return { text: '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(copy), w, h: h + top };
}

function downloadSvg(svg, name, lines) {
  saveBlob(new Blob([svgDocument(svg, lines).text], { type: "image/svg+xml" }), `${name}.svg`);
}

/** The chart drawn onto a canvas at twice its size and saved as PNG. */
async function downloadPng(svg, name, lines) {
  const { text, w, h } = svgDocument(svg, lines);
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

/** An export's file name: tolplan-<design>-<whose: the plans' or the goal's ids>-<chart>-<day>. */
const exportName = (design, whose, chart, day) => ["tolplan", slug(design), whose, chart, day].join("-");

/**
 * Wires every `data-export-svg` / `data-export-png` button to the chart it names. `describe(id)`
 * says what the chart shows now: {name (without extension), lines (its title lines)}. The file's
 * name is kept on the button (data-file) once it is made.
 */
function wireExports(describe) {
  for (const b of document.querySelectorAll("[data-export-svg], [data-export-png]")) {
    const id = b.dataset.exportSvg ?? b.dataset.exportPng, svgFile = b.dataset.exportSvg !== undefined;
    b.setAttribute("aria-label", `Download the ${id.replace(/-/g, " ")} chart as ${svgFile ? "SVG" : "PNG"}`);
    b.onclick = () => {
      const { name, lines } = describe(id);
      b.dataset.file = `${name}.${svgFile ? "svg" : "png"}`;
      return svgFile ? downloadSvg($(id), name, lines) : downloadPng($(id), name, lines);
    };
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
