// The Design tab: a design written in a form, checked by the server as it is typed, drawn from
// the side, saved and downloaded. Classic script after common.js, charts.js and app.js (it uses
// their api, el, svgEl, fmt, slug, saveBlob, loadRockets, useDesign and showView).
//
// The form is generated from small field descriptors (a property's name and the schema definition
// it belongs to): the design's JSON Schema (/api/schemas/design.json, generated from the Rust
// types) gives each input its description, its enum's choices and its range, and the property's
// unit suffix (`_m`, `_s`, `_deg`, `_kg`, …) its unit. Every input carries the path of its value in
// the design (`data-path="parts[8].solid.span_m"`), the same path the server names in a 422's
// `field`, so an error lands beside the input it is about without a table of mappings.
"use strict";

const EDITOR_EXAMPLE = "examples/three-fin-from-geometry.json";
// Each characteristic kind's units (Kind::units in src/rocket/characteristic.rs), first the default.
const KIND_UNITS = {
  part_tilt: ["deg"], thrust_tilt: ["deg"], fin_cant: ["deg"], fin_tilt: ["deg"],
  part_offset: ["mm"], thrust_offset: ["mm"], part_mass: ["kg", "percent"], impulse: ["percent"],
};
// Which of a characteristic's own fields each kind reads (the rest are dropped when the kind changes).
const KIND_FIELDS = { part_tilt: ["parts", "pivot_station_m", "nose_force"], part_offset: ["parts"], part_mass: ["part"], fin_tilt: ["fin"] };
// A property's unit, from its name's suffix (the house rule: units in names).
const SUFFIX_UNITS = [["_kg_m3", "kg/m³"], ["_m_s", "m/s"], ["_per_rad", "per rad"], ["_deg", "°"], ["_kg", "kg"], ["_m", "m"], ["_s", "s"]];

const editor = {
  schema: null,
  draft: null, // the design being edited, as the API reads it
  tablesKept: null, // the coefficient tables set aside while the design is from geometry
  geometryKept: null, // and the geometry set aside while it is on tables
  preview: null, // the last preview that passed
  seq: 0, // the number of the latest preview request (older answers are dropped)
  timer: null,
  tie: true, // fin set 1's count, span, chords, thickness and station also set the parts' fins solid
};

// ---------------------------------------------------------------- paths and the schema
const pathText = (path) => path.map((k, i) => (typeof k === "number" ? `[${k}]` : (i ? "." : "") + k)).join("");
const getAt = (obj, path) => path.reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), obj);
function setAt(obj, path, value) {
  const parent = getAt(obj, path.slice(0, -1));
  const key = path[path.length - 1];
  if (value === undefined) delete parent[key];
  else parent[key] = value;
}

const def = (name) => editor.schema.$defs[name];
/** A definition's property; a `Solid` property is looked up in the branch of the given solid kind. */
function propSchema(defName, prop, solidKind) {
  if (defName === "Solid") return (def("Solid").oneOf.find((b) => b.properties.kind.const === solidKind)?.properties ?? {})[prop] ?? {};
  if (defName === "RocketDesign") return editor.schema.properties[prop] ?? {};
  return def(defName)?.properties?.[prop] ?? {};
}
/** The choices of an enum definition, as [value, description]. */
const choices = (defName) => def(defName).oneOf.map((b) => [b.const, b.description]);
const unitOf = (prop) => SUFFIX_UNITS.find(([s]) => prop.endsWith(s))?.[1] ?? "";
/** "span_m" → "span", "specific_impulse_m_s" → "specific impulse". */
const wordsOf = (prop) => SUFFIX_UNITS.reduce((p, [s]) => (p.endsWith(s) ? p.slice(0, -s.length) : p), prop).replace(/_/g, " ");
/** The first sentence of a description, for the caption (the whole one is the tooltip). */
const firstSentence = (d) => (d ?? "").replace(/\s+/g, " ").replace(/\[`[^\]]*`\]/g, "").split(/(?<=\.)\s/)[0];

// ---------------------------------------------------------------- the generated inputs
let fieldCount = 0;
/**
 * One input for the value at `path` in the draft, labelled with its words and unit and captioned
 * with the schema's description. `d` is the descriptor: {prop, def, solidKind, type: number |
 * integer | text | enum | bool, enumDef, optional}.
 */
function input(path, d) {
  const s = propSchema(d.def, d.prop, d.solidKind);
  const id = `ed-${++fieldCount}`;
  const unit = unitOf(d.prop);
  const desc = (s.description ?? "").replace(/\s+/g, " ");
  const value = getAt(editor.draft, path);
  const type = d.type ?? (s.type === "integer" || (Array.isArray(s.type) && s.type.includes("integer")) ? "integer" : s.type === "string" ? "text" : s.type === "boolean" ? "bool" : "number");
  const common = { id, dataPath: pathText(path), title: desc, "aria-describedby": `${id}-says` };
  let control;
  if (d.enumDef) {
    control = el("select", common, ...(d.optional ? [el("option", { value: "", text: "(none)" })] : []),
      ...choices(d.enumDef).map(([v, t]) => el("option", { value: v, title: t, text: v.replace(/_/g, " ") })));
    control.value = value ?? "";
  } else if (type === "bool") {
    control = el("input", { ...common, type: "checkbox" });
    control.checked = Boolean(value);
  } else {
    const range = {};
    if (s.minimum !== undefined) range.min = s.minimum;
    if (s.maximum !== undefined) range.max = s.maximum;
    control = el("input", { ...common, ...range, type: type === "text" ? "text" : "number", step: type === "integer" ? "1" : type === "text" ? undefined : "any",
      placeholder: d.optional ? "default" : undefined });
    control.value = value === undefined || value === null ? "" : String(value);
  }
  control.addEventListener(type === "bool" || d.enumDef ? "change" : "input", () => {
    setAt(editor.draft, path, readControl(control, type, d));
    d.after?.(control);
    edited();
  });
  const label = el("label", { for: id, text: d.label ?? `${wordsOf(d.prop)}${unit ? `, ${unit}` : ""}` });
  const range = s.minimum !== undefined || s.maximum !== undefined ? ` [${s.minimum ?? "−∞"} … ${s.maximum ?? "∞"}]` : "";
  return el("div", { class: "field ed-field" }, label, control, el("small", { id: `${id}-says`, class: "hint ed-says", text: firstSentence(desc) + range }));
}

/** The value an input holds for the design: a number (null when it is no number, so the server names it), or blank for absent. */
function readControl(control, type, d) {
  if (type === "bool") return control.checked || undefined;
  const v = control.value.trim();
  if (v === "") return d.optional ? undefined : type === "text" || d.enumDef ? "" : null;
  if (type === "text" || d.enumDef) return v;
  const n = Number(v);
  return Number.isFinite(n) ? n : null;
}

/** Inputs for several properties of the object at `path`, all of one definition. */
const inputs = (path, defName, props, extra = {}) => props.map((p) => input([...path, p], { prop: p, def: defName, ...(extra[p] ?? {}) }));

function section(title, ...children) {
  return el("fieldset", { class: "ed-section" }, el("legend", { text: title }), ...children);
}
function item(title, onRemove, ...children) {
  const head = el("div", { class: "row ed-item-head" }, el("b", { text: title }));
  if (onRemove) {
    const b = el("button", { type: "button", class: "plain small", "aria-label": `Remove ${title}`, text: "Remove" });
    b.onclick = () => { onRemove(); rebuild(); };
    head.append(b);
  }
  return el("div", { class: "ed-item" }, head, el("div", { class: "fields" }, ...children));
}
function addButton(text, onAdd, id) {
  const b = el("button", { type: "button", class: "plain", id, text });
  b.onclick = () => { onAdd(); rebuild(); };
  return el("div", { class: "row" }, b);
}

// ---------------------------------------------------------------- the sections
function rocketSection() {
  return section("Rocket", el("div", { class: "fields" }, ...inputs([], "RocketDesign", ["name", "length_m", "reference_diameter_m"])));
}

const SOLID_DEFAULTS = { cylinder: { length_m: 0.1, outer_radius_m: 0.05 }, cone: { length_m: 0.1, front_radius_m: 0.05, aft_radius_m: 0.05 },
  shell: { length_m: 0.1, front_radius_m: 0.05, aft_radius_m: 0.05, wall_thickness_m: 0.002 }, fins: { count: 4, span_m: 0.1, chord_m: 0.2, thickness_m: 0.005, root_radius_m: 0.05 } };

function partItem(p, i) {
  const path = ["parts", i];
  const kind = p.solid?.kind ?? "cylinder";
  const solidProps = Object.keys(def("Solid").oneOf.find((b) => b.properties.kind.const === kind).properties).filter((k) => k !== "kind");
  const kindSelect = el("select", { id: `ed-part-${i}-kind`, dataPath: pathText([...path, "solid", "kind"]), title: def("Solid").description },
    ...def("Solid").oneOf.map((b) => el("option", { value: b.properties.kind.const, title: b.description, text: b.properties.kind.const })));
  kindSelect.value = kind;
  kindSelect.onchange = () => {
    // The new kind keeps the old one's values where they share a name (length, radii), the rest its defaults.
    const old = p.solid ?? {};
    const fresh = { kind: kindSelect.value, ...SOLID_DEFAULTS[kindSelect.value] };
    for (const k of Object.keys(fresh)) if (old[k] !== undefined && k !== "kind") fresh[k] = old[k];
    if (old.outer_radius_m !== undefined && fresh.front_radius_m !== undefined) fresh.front_radius_m = fresh.aft_radius_m = old.outer_radius_m;
    p.solid = fresh;
    rebuild();
  };
  const byMass = p.density_kg_m3 === undefined || p.density_kg_m3 === null;
  const massWay = el("select", { id: `ed-part-${i}-mass-way`, "aria-label": `${p.name}: mass or density` },
    el("option", { value: "mass_kg", text: "mass given" }), el("option", { value: "density_kg_m3", text: "density given" }));
  massWay.value = byMass ? "mass_kg" : "density_kg_m3";
  massWay.onchange = () => {
    const given = massWay.value;
    const other = given === "mass_kg" ? "density_kg_m3" : "mass_kg";
    p[given] = p[other] ?? (given === "mass_kg" ? 1 : 2700);
    delete p[other];
    rebuild();
  };
  return item(`Part ${i + 1}: ${p.name}`, () => editor.draft.parts.splice(i, 1),
    ...inputs(path, "Part", ["name", "role", "station_m"], { role: { enumDef: "PartRole" }, name: { after: () => refreshPartNames() } }),
    el("div", { class: "field ed-field" }, el("label", { for: `ed-part-${i}-kind`, text: "solid" }), kindSelect, el("small", { class: "hint ed-says", text: firstSentence(def("Solid").oneOf.find((b) => b.properties.kind.const === kind).description) })),
    ...solidProps.map((k) => input([...path, "solid", k], { prop: k, def: "Solid", solidKind: kind })),
    el("div", { class: "field ed-field" }, el("label", { for: `ed-part-${i}-mass-way`, text: "mass or density" }), massWay),
    input([...path, byMass ? "mass_kg" : "density_kg_m3"], { prop: byMass ? "mass_kg" : "density_kg_m3", def: "Part" }));
}

function partsSection() {
  const parts = editor.draft.parts ?? (editor.draft.parts = []);
  return section("Parts", el("p", { class: "hint", text: "Solids along the axis, stations in metres aft of the nose tip; exactly one is the propellant." }),
    ...parts.map(partItem),
    addButton("Add a part", () => parts.push({ name: `part_${parts.length + 1}`, role: "body", station_m: 0, solid: { kind: "cylinder", ...SOLID_DEFAULTS.cylinder }, mass_kg: 1 }), "ed-add-part"));
}

function motorSection() {
  const m = editor.draft.motor;
  const prof = m.thrust_profile;
  const rows = prof.time_fraction.map((_, k) => el("tr", {},
    ...["time_fraction", "relative_thrust"].map((col) => {
      const path = ["motor", "thrust_profile", col, k];
      const s = propSchema("ThrustProfile", col);
      const inp = el("input", { type: "number", step: "any", id: `ed-thrust-${col}-${k}`, dataPath: pathText(path), title: (s.description ?? "").replace(/\s+/g, " "), "aria-label": `${col.replace(/_/g, " ")} ${k + 1}` });
      inp.value = String(prof[col][k]);
      inp.oninput = () => { setAt(editor.draft, path, readControl(inp, "number", {})); edited(); };
      return el("td", {}, inp);
    }),
    el("td", {}, (() => {
      const b = el("button", { type: "button", class: "plain small", "aria-label": `Remove point ${k + 1}`, text: "✕" });
      b.onclick = () => { prof.time_fraction.splice(k, 1); prof.relative_thrust.splice(k, 1); rebuild(); };
      return b;
    })())));
  const table = el("table", { class: "ed-thrust", id: "ed-thrust" }, el("caption", { text: "Thrust profile: relative thrust against the fraction of the burn time (linear between points; rescaled to the total impulse)" }),
    el("thead", {}, el("tr", {}, el("th", { scope: "col", text: "time fraction (0 to 1)" }), el("th", { scope: "col", text: "relative thrust" }), el("th", { scope: "col" }))),
    el("tbody", {}, ...rows));
  return section("Motor", el("div", { class: "fields" }, ...inputs(["motor"], "Motor", ["burn_time_s", "specific_impulse_m_s", "nozzle_station_m", "nozzle_exit_radius_m"])),
    el("div", { class: "table-wrap" }, table),
    addButton("Add a point", () => { prof.time_fraction.push(1); prof.relative_thrust.push(0); }, "ed-add-thrust"),
    m.temperature ? el("p", { class: "hint", text: "The motor's temperature coefficients are kept as they were read." }) : "");
}

function launcherSection() {
  return section("Launcher", el("div", { class: "fields" }, ...inputs(["launcher"], "Launcher", ["tube_travel_m", "groove_lead_m"])));
}

const isGeometry = () => Boolean(editor.draft.aerodynamics?.from_geometry);
/** A first geometry for a design on tables: an ogive of three calibres and four fins at the tail. */
function startingGeometry() {
  const d = editor.draft.reference_diameter_m ?? 0.1, len = editor.draft.length_m ?? 2;
  return { from_geometry: { nose: { shape: "ogive", length_m: 3 * d }, fins: [{ count: 4, station_m: Math.max(0, len - 2.5 * d), root_chord_m: 2 * d, tip_chord_m: d, span_m: d, sweep_length_m: d, thickness_m: 0.005, cant_deg: 0 }],
    drag_form_factor: editor.draft.aerodynamics?.drag_form_factor ?? 1.4 } };
}

function switchAero(to) {
  if (to === "geometry" && !isGeometry()) {
    editor.tablesKept = editor.draft.aerodynamics;
    editor.draft.aerodynamics = editor.geometryKept ?? startingGeometry();
  } else if (to === "tables" && isGeometry()) {
    editor.geometryKept = editor.draft.aerodynamics;
    // The tables the server estimated from this geometry at the last preview, or those set aside.
    editor.draft.aerodynamics = editor.tablesKept ?? structuredClone(editor.preview?.aerodynamics);
  }
  rebuild();
}

function aeroSection() {
  const geo = isGeometry();
  const radio = (value, text) => {
    const r = el("input", { type: "radio", name: "ed-aero", id: `ed-aero-${value}`, value });
    r.checked = (value === "geometry") === geo;
    r.onchange = () => switchAero(value);
    return el("label", { for: `ed-aero-${value}`, class: "ed-radio" }, r, ` ${text}`);
  };
  const body = [el("div", { class: "row", role: "radiogroup", "aria-label": "Where the aerodynamics come from" },
    radio("tables", "coefficient tables against Mach"), radio("geometry", "from geometry (Barrowman)"))];
  if (!geo) {
    const a = editor.draft.aerodynamics ?? {};
    body.push(el("p", { class: "hint", id: "ed-tables-note", text: `The tables are kept as they were read (Mach ${(a.mach ?? []).join(", ")}; drag law “${a.drag_law?.name ?? "—"}” × ${a.drag_form_factor ?? "—"}); edit them in the JSON file, or switch to “from geometry” to design the shape here.` }));
    return section("Aerodynamics", ...body);
  }
  const g = ["aerodynamics", "from_geometry"];
  const geom = getAt(editor.draft, g);
  geom.transitions ??= [];
  body.push(el("div", { class: "fields" },
    input([...g, "nose", "shape"], { prop: "shape", def: "Nose", enumDef: "NoseShape", label: "nose shape" }),
    input([...g, "nose", "length_m"], { prop: "length_m", def: "Nose", label: "nose length, m" }),
    input([...g, "nose", "base_radius_m"], { prop: "base_radius_m", def: "Nose", label: "nose base radius, m", optional: true }),
    ...inputs(g, "AeroGeometry", ["body_radius_m", "drag_form_factor"], { body_radius_m: { optional: true } })));
  body.push(el("h3", { text: "Transitions" }), ...geom.transitions.map((t, k) => item(`Transition ${k + 1}`, () => geom.transitions.splice(k, 1),
    ...inputs([...g, "transitions", k], "Transition", ["station_m", "length_m", "front_radius_m", "aft_radius_m"]))),
    addButton("Add a transition", () => geom.transitions.push({ station_m: editor.draft.length_m * 0.9, length_m: 0.05, front_radius_m: editor.draft.reference_diameter_m / 2, aft_radius_m: editor.draft.reference_diameter_m * 0.4 }), "ed-add-transition"));
  const tie = el("input", { type: "checkbox", id: "ed-tie" });
  tie.checked = editor.tie;
  tie.onchange = () => { editor.tie = tie.checked; if (tie.checked) { tieFins(); rebuild(); } };
  body.push(el("h3", { text: "Fin sets" }),
    el("div", { class: "row" }, tie, el("label", { for: "ed-tie", text: "Fin set 1 also sizes the parts' fins solid (count, span, root chord, thickness, station), so its mass moves with its shape" })),
    ...geom.fins.map((f, k) => item(`Fin set ${k + 1}`, geom.fins.length > 1 ? () => geom.fins.splice(k, 1) : null,
      ...inputs([...g, "fins", k], "FinSet", ["count", "station_m", "root_chord_m", "tip_chord_m", "span_m", "sweep_length_m", "thickness_m", "cant_deg"],
        Object.fromEntries(["count", "station_m", "root_chord_m", "span_m", "thickness_m"].map((p) => [p, { after: () => k === 0 && tieFins(true) }]))))),
    addButton("Add a fin set", () => geom.fins.push(structuredClone(geom.fins[geom.fins.length - 1])), "ed-add-fins"));
  if (editor.draft.aerodynamics.overrides) body.push(el("p", { class: "hint", text: "The coefficient overrides are kept as they were read." }));
  return section("Aerodynamics", ...body);
}

/** Fin set 1 sizes the parts' fins solid (when tied): one fin design, in the mass and the aerodynamics alike. */
function tieFins(showInInputs = false) {
  const f = editor.draft.aerodynamics?.from_geometry?.fins?.[0];
  const i = (editor.draft.parts ?? []).findIndex((p) => p.solid?.kind === "fins");
  if (!editor.tie || !f || i < 0) return;
  const p = editor.draft.parts[i];
  const set = { "solid.count": f.count, "solid.span_m": f.span_m, "solid.chord_m": f.root_chord_m, "solid.thickness_m": f.thickness_m, station_m: f.station_m };
  for (const [k, v] of Object.entries(set)) {
    const path = ["parts", i, ...k.split(".")];
    setAt(editor.draft, path, v);
    const shown = document.querySelector(`#design-view [data-path="${pathText(path)}"]`);
    if (showInInputs && shown) shown.value = v === null || v === undefined ? "" : String(v);
  }
}

function characteristicItem(c, i) {
  const path = ["characteristics", i];
  const names = (editor.draft.parts ?? []).map((p) => p.name);
  const kindSel = input([...path, "kind"], { prop: "kind", def: "Characteristic", enumDef: "Kind", after: () => {
    for (const own of ["parts", "pivot_station_m", "nose_force", "part", "fin"]) if (!(KIND_FIELDS[c.kind] ?? []).includes(own)) delete c[own];
    if (!KIND_UNITS[c.kind].includes(c.unit)) c.unit = KIND_UNITS[c.kind][0];
    if ((KIND_FIELDS[c.kind] ?? []).includes("parts")) c.parts ??= [];
    if (c.kind === "part_mass") c.part ??= names[0];
    queueMicrotask(rebuild);
  } });
  const own = KIND_FIELDS[c.kind] ?? [];
  const fields = [...inputs(path, "Characteristic", ["name", "label"]), kindSel];
  if (own.includes("parts")) {
    const id = `ed-char-${i}-parts`;
    const sel = el("select", { id, multiple: "", size: String(Math.min(6, Math.max(2, names.length))), dataPath: pathText([...path, "parts"]), title: propSchema("Characteristic", "parts").description, class: "ed-parts" },
      ...names.map((n) => el("option", { value: n, text: n })));
    for (const o of sel.options) o.selected = (c.parts ?? []).includes(o.value);
    sel.onchange = () => { c.parts = [...sel.selectedOptions].map((o) => o.value); edited(); };
    fields.push(el("div", { class: "field ed-field" }, el("label", { for: id, text: "parts (moved together)" }), sel, el("small", { class: "hint ed-says", text: firstSentence(propSchema("Characteristic", "parts").description) + " Ctrl-click for several." })));
  }
  if (own.includes("pivot_station_m")) fields.push(input([...path, "pivot_station_m"], { prop: "pivot_station_m", def: "Characteristic" }));
  if (own.includes("nose_force")) fields.push(input([...path, "nose_force"], { prop: "nose_force", def: "Characteristic", type: "bool", label: "carries the nose" }));
  if (own.includes("part")) {
    const id = `ed-char-${i}-part`;
    const sel = el("select", { id, dataPath: pathText([...path, "part"]), title: propSchema("Characteristic", "part").description }, ...names.map((n) => el("option", { value: n, text: n })));
    sel.value = c.part ?? "";
    sel.onchange = () => { c.part = sel.value; edited(); };
    fields.push(el("div", { class: "field ed-field" }, el("label", { for: id, text: "part" }), sel, el("small", { class: "hint ed-says", text: firstSentence(propSchema("Characteristic", "part").description) })));
  }
  if (own.includes("fin")) fields.push(input([...path, "fin"], { prop: "fin", def: "Characteristic", type: "integer" }));
  // The unit: only those the kind allows.
  const uid = `ed-char-${i}-unit`;
  const unit = el("select", { id: uid, dataPath: pathText([...path, "unit"]), title: propSchema("Characteristic", "unit").description },
    ...KIND_UNITS[c.kind].map((u) => el("option", { value: u, title: choices("Unit").find(([v]) => v === u)?.[1], text: u })));
  unit.value = c.unit;
  unit.onchange = () => { c.unit = unit.value; rebuild(); };
  fields.push(el("div", { class: "field ed-field" }, el("label", { for: uid, text: "unit" }), unit, el("small", { class: "hint ed-says", text: firstSentence(propSchema("Characteristic", "unit").description) })));
  const u = UNIT[c.unit] ?? c.unit;
  for (const lim of ["lsl", "usl", "nominal"]) {
    fields.push(input([...path, lim], { prop: lim, def: "Characteristic", optional: lim === "nominal", label: `${{ lsl: "lower limit (LSL)", usl: "upper limit (USL)", nominal: "nominal" }[lim]}, ${u}` }));
  }
  return item(`Characteristic ${i + 1}: ${c.name}`, () => editor.draft.characteristics.splice(i, 1), ...fields);
}

function characteristicsSection() {
  const list = editor.draft.characteristics ?? (editor.draft.characteristics = []);
  return section("Characteristics", el("div", { id: "ed-characteristics" }, ...list.map(characteristicItem)),
    addButton("Add a characteristic", () => list.push({ name: `c${list.length + 1}`, label: "a new characteristic", kind: "thrust_tilt", unit: "deg", lsl: -0.1, usl: 0.1 }), "ed-add-characteristic"));
}

/** A part renamed: the characteristics' part choices follow (the form's other inputs keep their focus). */
function refreshPartNames() {
  const box = $("ed-characteristics");
  if (box) box.replaceChildren(...editor.draft.characteristics.map(characteristicItem));
}

/** Builds the whole form from the draft (after a structural change: an item added or removed, a kind switched). */
function rebuild() {
  fieldCount = 0;
  const scroll = window.scrollY;
  $("ed-form").replaceChildren(rocketSection(), partsSection(), motorSection(), launcherSection(), aeroSection(), characteristicsSection());
  window.scrollTo(0, scroll);
  edited();
}

// ---------------------------------------------------------------- the preview and its errors
function edited() {
  clearTimeout(editor.timer);
  editor.timer = setTimeout(runPreview, 300);
  $("design-view").dataset.previewState = "pending";
}

function clearEditorErrors() {
  for (const e of $("design-view").querySelectorAll(".field-error[data-for]")) e.remove();
  for (const e of $("design-view").querySelectorAll('[aria-invalid="true"]')) e.removeAttribute("aria-invalid");
}

/** The input a problem's `field` is about: itself, else the first inside it (a parent path), else its nearest ancestor with an input. */
function inputFor(field, detail) {
  const all = [...$("ed-form").querySelectorAll("[data-path]")];
  const exact = (p) => all.find((i) => i.dataset.path === p);
  if (exact(field)) return exact(field);
  // A parse error names the object and says which member: "missing field `outer_radius_m`".
  const member = /field `([a-z_0-9]+)`/.exec(detail ?? "")?.[1];
  if (member && exact(`${field}.${member}`)) return exact(`${field}.${member}`);
  const inside = all.find((i) => i.dataset.path.startsWith(field + ".") || i.dataset.path.startsWith(field + "["));
  if (inside) return inside;
  for (let p = field; p; p = p.replace(/(\.[^.[\]]+|\[\d+\])$/, "")) {
    if (exact(p)) return exact(p);
    if (!/(\.[^.[\]]+|\[\d+\])$/.test(p)) break;
  }
  return null;
}

function showEditorError(err) {
  const news = $("ed-news");
  if (!(err instanceof ApiError)) {
    warn(news, `Could not reach the server (${err.message}).`);
    return;
  }
  const field = (err.field ?? "").replace(/^design\.?/, "");
  const target = field ? inputFor(field, err.message) : null;
  const detail = err.message.replace(/^design\./, "");
  if (target) {
    const id = `${target.id}-error`;
    const note = el("p", { id, class: "field-error", dataFor: target.id, dataTestid: "field-error", dataPath: field, text: sentence(detail) });
    // Right under the input, above its caption.
    target.after(note);
    target.setAttribute("aria-invalid", "true");
    target.setAttribute("aria-describedby", `${id} ${target.getAttribute("aria-describedby") ?? ""}`.trim());
    warn(news, `The design cannot be built: ${detail} (marked beside its field).`);
  } else warn(news, `The design cannot be built: ${detail}`);
}

async function runPreview() {
  const seq = ++editor.seq;
  const view = $("design-view");
  try {
    const { data } = await api("POST", "/api/rockets/preview", { design: editor.draft });
    if (seq !== editor.seq) return;
    clearEditorErrors();
    editor.preview = data;
    drawSideView(data);
    const cp = data.centre_of_pressure[0];
    say($("ed-news"), `Builds: ${fmt(data.launch.mass_kg, 2)} kg at launch, ${fmt(data.burnout.mass_kg, 2)} kg at burn-out; static margin ${fmt(cp.static_margin_launch_calibres, 2)} calibres at launch, ${fmt(cp.static_margin_burnout_calibres, 2)} at burn-out (Mach ${cp.mach}).`);
    view.dataset.previewState = "ok";
  } catch (err) {
    if (seq !== editor.seq) return;
    clearEditorErrors();
    showEditorError(err);
    drawSideView(null);
    view.dataset.previewState = "error";
  }
  view.dataset.previews = String(Number(view.dataset.previews ?? 0) + 1);
}

// ---------------------------------------------------------------- the side view
const SIDE = { w: 960, h: 300, left: 40, right: 20, axis: 150 };

/** The nose's radius at x (0 at the tip, L at the base), for its shape. */
function noseRadius(shape, x, L, R) {
  const u = Math.min(1, Math.max(0, x / L));
  switch (shape) {
    case "conical": return R * u;
    case "elliptical": return R * Math.sqrt(1 - (1 - u) ** 2);
    case "parabolic": return R * (2 * u - u * u);
    case "von_karman": case "lv_haack": {
      const th = Math.acos(1 - 2 * u), C = shape === "lv_haack" ? 1 / 3 : 0;
      return (R / Math.sqrt(Math.PI)) * Math.sqrt(th - Math.sin(2 * th) / 2 + C * Math.sin(th) ** 3);
    }
    default: { // tangent ogive
      const rho = (R * R + L * L) / (2 * R);
      return Math.sqrt(rho * rho - (L - x) ** 2) + R - rho;
    }
  }
}

/** The side view: the parts' solids, the shape the aerodynamics are estimated from, the scale, and CG and CP from the preview. */
function drawSideView(preview) {
  const svg = $("ed-side");
  svg.replaceChildren();
  const d = editor.draft;
  const L = d.length_m > 0 ? d.length_m : 1;
  const parts = d.parts ?? [];
  const geo = d.aerodynamics?.from_geometry;
  const rBody = (geo?.body_radius_m ?? (d.reference_diameter_m ?? 0.1) / 2) || 0.05;
  let rMax = rBody;
  for (const p of parts) {
    const s = p.solid ?? {};
    rMax = Math.max(rMax, s.outer_radius_m ?? 0, s.front_radius_m ?? 0, s.aft_radius_m ?? 0, (s.root_radius_m ?? 0) + (s.span_m ?? 0));
  }
  for (const f of geo?.fins ?? []) rMax = Math.max(rMax, rBody + (f.span_m ?? 0));
  const k = Math.min((SIDE.w - SIDE.left - SIDE.right) / L, (SIDE.axis - 40) / rMax);
  const X = (s) => SIDE.left + s * k, Y = (r) => SIDE.axis - r * k;
  const pts = (list) => list.map(([s, r]) => `${X(s).toFixed(1)},${Y(r).toFixed(1)}`).join(" ");
  const mirrored = (list) => [...list, ...list.slice().reverse().map(([s, r]) => [s, -r])];
  const num = (x) => (Number.isFinite(x) ? x : 0);

  // The solids, as they lie along the axis (the mass model).
  const solids = svgEl("g", { class: "ed-solids" });
  for (const p of parts) {
    const s = p.solid ?? {}, x0 = num(p.station_m), len = num(s.length_m ?? s.chord_m);
    let shape;
    if (s.kind === "cylinder") shape = mirrored([[x0, num(s.outer_radius_m)], [x0 + len, num(s.outer_radius_m)]]);
    else if (s.kind === "cone" || s.kind === "shell") shape = mirrored([[x0, num(s.front_radius_m)], [x0 + len, num(s.aft_radius_m)]]);
    else if (s.kind === "fins") {
      for (const sign of [1, -1]) {
        const r0 = num(s.root_radius_m), r1 = r0 + num(s.span_m);
        solids.append(svgEl("polygon", { points: pts([[x0, sign * r0], [x0 + len, sign * r0], [x0 + len, sign * r1], [x0, sign * r1]]), class: `ed-solid role-${p.role}`, "data-part": p.name }));
      }
      continue;
    }
    if (shape) solids.append(svgEl("polygon", { points: pts(shape), class: `ed-solid role-${p.role}`, "data-part": p.name }, undefined));
  }
  for (const e of solids.children) e.append(svgEl("title", {}, e.dataset.part));
  svg.append(solids);

  // The outer shape the aerodynamics come from: the nose, body, transitions and fin sets.
  if (geo) {
    const nose = geo.nose ?? {}, Ln = num(nose.length_m) || 0.01, Rn = nose.base_radius_m ?? rBody;
    const outline = [];
    for (let j = 0; j <= 24; j++) outline.push([(Ln * j) / 24, noseRadius(nose.shape, (Ln * j) / 24, Ln, Rn)]);
    let r = Rn;
    for (const t of [...(geo.transitions ?? [])].sort((a, b) => a.station_m - b.station_m)) {
      outline.push([num(t.station_m), num(t.front_radius_m)], [num(t.station_m) + num(t.length_m), num(t.aft_radius_m)]);
      r = num(t.aft_radius_m);
    }
    outline.push([L, r]);
    svg.append(svgEl("polygon", { points: pts(mirrored(outline)), class: "ed-outline", "data-testid": "ed-outline" }));
    (geo.fins ?? []).forEach((f, j) => {
      for (const sign of [1, -1]) {
        const s0 = num(f.station_m), cr = num(f.root_chord_m), ct = num(f.tip_chord_m), sw = num(f.sweep_length_m), sp = num(f.span_m);
        svg.append(svgEl("polygon", { points: pts([[s0, sign * rBody], [s0 + sw, sign * (rBody + sp)], [s0 + sw + ct, sign * (rBody + sp)], [s0 + cr, sign * rBody]]),
          class: "ed-fin", "data-fin-set": j, "data-span-m": sp, "data-station-m": s0 }));
      }
    });
  }

  // The axis and its scale in metres.
  const axis = svgEl("g", { class: "ed-axis" });
  axis.append(svgEl("line", { x1: X(0), x2: X(L), y1: SIDE.axis, y2: SIDE.axis, class: "ed-centreline" }));
  const step = [0.05, 0.1, 0.2, 0.25, 0.5, 1, 2].find((s) => L / s <= 12) ?? 5;
  const yScale = SIDE.h - 30;
  axis.append(svgEl("line", { x1: X(0), x2: X(L), y1: yScale, y2: yScale }));
  for (let s = 0; s <= L + 1e-9; s += step) {
    axis.append(svgEl("line", { x1: X(s), x2: X(s), y1: yScale, y2: yScale + 5 }), svgEl("text", { x: X(s), y: yScale + 18, "text-anchor": "middle" }, fmt(s, step < 0.1 ? 2 : step < 1 ? 1 : 0)));
  }
  axis.append(svgEl("text", { x: X(L), y: yScale - 6, "text-anchor": "end" }, "station aft of the nose tip, m"));
  svg.append(axis);

  // CG at launch and at burn-out, CP at the lowest Mach of the grid.
  if (preview) {
    const cp = preview.centre_of_pressure[0];
    const markers = [
      ["cg-launch", preview.launch.cg_from_nose_m, `CG launch ${fmt(preview.launch.cg_from_nose_m, 3)} m`, 0, cp.static_margin_launch_calibres],
      ["cg-burnout", preview.burnout.cg_from_nose_m, `CG burn-out ${fmt(preview.burnout.cg_from_nose_m, 3)} m`, 1, cp.static_margin_burnout_calibres],
      ["cp", cp.cp_from_nose_m, `CP (Mach ${cp.mach}) ${fmt(cp.cp_from_nose_m, 3)} m`, 2, null],
    ];
    for (const [name, s, text, row, margin] of markers) {
      const g = svgEl("g", { id: `ed-marker-${name}`, class: `ed-marker ed-${name}`, "data-testid": `marker-${name}`, "data-station-m": s });
      if (margin !== null) g.setAttribute("data-static-margin-calibres", margin);
      const x = X(s), top = 14 + row * 16;
      g.append(svgEl("line", { x1: x, x2: x, y1: top + 4, y2: yScale - 12 }),
        name === "cp" ? svgEl("circle", { cx: x, cy: SIDE.axis, r: 6 }) : svgEl("path", { d: `M${x - 6},${SIDE.axis} a6,6 0 1,1 12,0 a6,6 0 1,1 -12,0 M${x},${SIDE.axis - 6} v12 M${x - 6},${SIDE.axis} h12` }),
        svgEl("text", { x: x + 5, y: top + 8, "text-anchor": x > SIDE.w * 0.7 ? "end" : "start", dx: x > SIDE.w * 0.7 ? -10 : 0 }, text));
      svg.append(g);
    }
    svg.append(svgEl("text", { x: SIDE.left, y: SIDE.h - 52, class: "ed-margin", "data-testid": "ed-margin" },
      `Static margin ${fmt(cp.static_margin_launch_calibres, 2)} cal at launch, ${fmt(cp.static_margin_burnout_calibres, 2)} cal at burn-out`));
  }
}

// ---------------------------------------------------------------- starting, saving, downloading
function useDraft(design, from) {
  editor.draft = structuredClone(design);
  editor.tablesKept = editor.geometryKept = null;
  editor.preview = null;
  $("design-view").dataset.from = from;
  rebuild();
  say($("ed-news"), `Editing ${design.name} (from ${from}); checking it…`);
}

async function startFrom() {
  const v = $("ed-start").value;
  try {
    if (v === "reference") useDraft((await api("GET", "/api/rockets/reference")).data.design, "the reference");
    else if (v === "example") {
      const res = await fetch(EDITOR_EXAMPLE);
      if (!res.ok) throw new Error(`the example is missing (HTTP ${res.status})`);
      useDraft(await res.json(), "the three-fin example");
    } else if (v) useDraft((await api("GET", `/api/rockets/${v}`)).data.design, `stored rocket ${v}`);
  } catch (err) {
    showEditorError(err);
  }
}

async function fillStartChoices() {
  const sel = $("ed-start"), keep = sel.value;
  const rockets = await listAll("/api/rockets", "rockets");
  sel.replaceChildren(el("option", { value: "", text: "(choose where to start)" }), el("option", { value: "reference", text: "the reference 122 mm rocket (coefficient tables)" }),
    el("option", { value: "example", text: "the three-fin example (aerodynamics from geometry)" }),
    ...rockets.map((r) => el("option", { value: r.id, text: `stored: ${r.name ?? "rocket " + r.id} (${r.id})` })));
  sel.value = keep;
}

async function openDesignFile() {
  const file = $("ed-file").files[0];
  if (!file) return;
  try {
    const doc = JSON.parse(await file.text());
    useDraft(doc.design ?? doc, file.name);
  } catch (err) {
    warn($("ed-news"), `${file.name} is not a design: ${err.message}.`);
  }
  $("ed-file").value = "";
}

/** A static-firing thrust curve into the motor: its burn time and profile, and I_sp from its impulse over the propellant parts' mass. */
async function importThrust() {
  const file = $("ed-thrust-file").files[0];
  if (!file || !editor.draft) return;
  const format = /\.eng$/i.test(file.name) ? "eng" : "csv";
  try {
    const { data } = await apiText("POST", `/api/imports/thrust-curve?format=${format}`, await file.text(), "text/plain");
    const m = editor.draft.motor;
    m.burn_time_s = data.burn_time_s;
    m.thrust_profile = data.profile;
    const propellant = (editor.draft.parts ?? []).filter((p) => p.role === "propellant").reduce((a, p) => a + (p.mass_kg ?? 0), 0);
    if (propellant > 0) m.specific_impulse_m_s = data.total_impulse_n_s / propellant;
    rebuild();
    say($("ed-news"), `Read ${data.name}: ${data.points} points, ${fmt(data.burn_time_s, 3)} s, ${fmt(data.total_impulse_n_s)} N·s${propellant > 0 ? `; I_sp ${fmt(m.specific_impulse_m_s, 1)} m/s over ${fmt(propellant, 2)} kg of propellant` : ""}.`);
  } catch (err) {
    warn($("ed-news"), `${file.name}: ${err.message}`);
  }
  $("ed-thrust-file").value = "";
}

async function saveDesign() {
  const button = $("ed-save"), news = $("ed-save-news");
  button.disabled = true;
  try {
    const { status, data } = await api("POST", "/api/rockets", { design: editor.draft });
    $("design-view").dataset.savedId = String(data.id);
    await loadRockets(data.id);
    await useDesign();
    await fillStartChoices();
    say(news, `Saved as rocket ${data.id} (HTTP ${status}); it is now the design of the Plan and Costs tabs, to evaluate and solve with.`);
  } catch (err) {
    showEditorError(err);
    warn(news, `Not saved: ${err.message}`);
  } finally {
    button.disabled = false;
  }
}

function downloadDesign() {
  saveBlob(new Blob([JSON.stringify(editor.draft, null, 2) + "\n"], { type: "application/json" }), `${slug(editor.draft.name)}.json`);
}

async function startEditor() {
  try {
    editor.schema = (await api("GET", "/api/schemas/design.json")).data;
    await fillStartChoices();
  } catch (err) {
    warn($("ed-news"), `The design schema could not be read (${err.message}); reload the page.`);
    return;
  }
  $("ed-start").onchange = startFrom;
  $("ed-file").onchange = openDesignFile;
  $("ed-thrust-file").onchange = importThrust;
  $("ed-save").onclick = saveDesign;
  $("ed-download").onclick = downloadDesign;
  $("ed-start").value = "example";
  await startFrom();
  $("design-view").dataset.editorReady = "true";
}
startEditor();
