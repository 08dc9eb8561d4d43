//! An SVG scatter of impact points with both dispersion ellipses (the paper's Figures 10 and 12):
//! the impacts, their mean, the paper's ellipse (axis-aligned, the prediction-interval half-widths
//! as semi-axes) and the 95 % ellipse of the range–drift covariance (the one that holds 95 % of the rockets), with round ticks,
//! grid lines, axis titles and a legend. Plain SVG, no dependencies, readable offline.
//!
//! Every chart of a set is drawn on one [`Scale`]: the same axis ranges and the same metres per
//! pixel, equal in range and drift, computed from all the charts' [`Extent`]s together. The
//! paper's point is how the cases' areas compare; with a scale per case every cloud filled its
//! frame and Case 9 looked as wide as Case 1. On one scale the charts can be laid side by side and
//! compared by eye, and a circle is a circle.

use std::fmt::Write;

use crate::dispersion::Dispersion;

/// Side of the (square) plot area, px.
pub const PLOT_PX: f64 = 400.0;
/// Room left of the plot (tick labels and the range title), px.
const LEFT: f64 = 64.0;
/// Room above the plot (the chart's title), px.
const TOP: f64 = 32.0;
/// Room right of the plot, px.
const RIGHT: f64 = 16.0;
/// Room below the plot (tick labels and the drift title), px.
const BOTTOM: f64 = 48.0;
/// About how many ticks an axis gets.
const TARGET_TICKS: f64 = 8.0;
/// The 95 % ellipse's squared Mahalanobis radius q (normal theory's χ²₂(0.95) for a result of
/// statistics version 1, which kept none).
fn radius2(d: &Dispersion) -> f64 {
    if d.ellipse95_radius2 > 0.0 { d.ellipse95_radius2 } else { crate::dispersion::stats::chi2_2_95() }
}

/// What one chart must show, m: the bounding box of its impacts and both ellipses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    pub drift: [f64; 2],
    pub range: [f64; 2],
}

impl Extent {
    /// The box around `points` (`(range_m, drift_m)`) and both ellipses of `d`. Points that are
    /// not finite are left out.
    pub fn of(points: &[(f64, f64)], d: &Dispersion) -> Extent {
        let (mr, md) = (d.range.mean_m, d.drift.mean_m);
        let chi2 = radius2(d);
        // The 95 % ellipse reaches √(q σ²) from the mean along each axis; the paper's, the
        // prediction interval.
        let (er, ed) = ((chi2 * d.range.sd_m.powi(2)).sqrt(), (chi2 * d.drift.sd_m.powi(2)).sqrt());
        let mut e = Extent {
            drift: [d.drift.pi95_m[0].min(md - ed), d.drift.pi95_m[1].max(md + ed)],
            range: [d.range.pi95_m[0].min(mr - er), d.range.pi95_m[1].max(mr + er)],
        };
        for &(r, dd) in points.iter().filter(|(r, dd)| r.is_finite() && dd.is_finite()) {
            e.drift = [e.drift[0].min(dd), e.drift[1].max(dd)];
            e.range = [e.range[0].min(r), e.range[1].max(r)];
        }
        e
    }
}

/// One axis: from `lo` to `hi`, m, both multiples of `step`, which is 1, 2 or 5 × 10^k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub step: f64,
}

impl Axis {
    /// The tick values, `lo` to `hi` (each an integer times `step`, so no rounding drift).
    pub fn ticks(&self) -> Vec<f64> {
        let (a, b) = ((self.lo / self.step).round() as i64, (self.hi / self.step).round() as i64);
        (a..=b).map(|k| k as f64 * self.step).collect()
    }

    /// A tick's label: as many decimals as the step needs, no more.
    pub fn label(&self, v: f64) -> String {
        let decimals = (-self.step.log10().floor()).max(0.0) as usize;
        let v = if v == 0.0 { 0.0 } else { v }; // no "-0"
        format!("{v:.decimals$}")
    }
}

/// The frame shared by a set of charts: both axes and the pixels per metre (the same across and up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    pub drift: Axis,
    pub range: Axis,
    pub px_per_m: f64,
}

impl Scale {
    /// One scale for every extent: a square window, the larger of the two spans in both axes,
    /// centred on the union of the extents and widened to whole ticks; the step is shared too.
    /// No extent, or none with a finite size, gives a 1 m window around 0.
    pub fn shared(extents: &[Extent]) -> Scale {
        let finite = |v: &[f64; 2]| v[0].is_finite() && v[1].is_finite();
        let union = extents.iter().filter(|e| finite(&e.drift) && finite(&e.range)).fold(None, |u: Option<Extent>, e| {
            Some(u.map_or(*e, |u| Extent {
                drift: [u.drift[0].min(e.drift[0]), u.drift[1].max(e.drift[1])],
                range: [u.range[0].min(e.range[0]), u.range[1].max(e.range[1])],
            }))
        });
        let u = union.unwrap_or(Extent { drift: [0.0, 0.0], range: [0.0, 0.0] });
        // 4 % room so no point sits on the frame; at least a metre so a point mass has a window.
        let span = ((u.drift[1] - u.drift[0]).max(u.range[1] - u.range[0]) * 1.08).max(1.0);
        let step = nice_step(span / TARGET_TICKS);
        let axis = |[lo, hi]: [f64; 2]| {
            let mid = (lo + hi) / 2.0;
            Axis { lo: ((mid - span / 2.0) / step).floor() * step, hi: ((mid + span / 2.0) / step).ceil() * step, step }
        };
        let (mut drift, mut range) = (axis(u.drift), axis(u.range));
        // Both axes as long as the longer (rounding can make them a step apart).
        let len = (drift.hi - drift.lo).max(range.hi - range.lo);
        drift.hi = drift.lo + len;
        range.hi = range.lo + len;
        Scale { drift, range, px_per_m: PLOT_PX / len }
    }

    fn x(&self, drift: f64) -> f64 {
        LEFT + (drift - self.drift.lo) * self.px_per_m
    }

    fn y(&self, range: f64) -> f64 {
        TOP + PLOT_PX - (range - self.range.lo) * self.px_per_m
    }
}

/// The smallest 1, 2 or 5 × 10^k at least `raw` (`raw` > 0).
pub fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    // A little slack so 2.0000000001 (from a division) stays 2.
    let m = [1.0, 2.0, 5.0].into_iter().find(|&m| norm <= m * (1.0 + 1e-9)).unwrap_or(10.0);
    m * mag
}

/// `&`, `<`, `>` and `"` escaped for XML text and attributes.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The scatter of `(range_m, drift_m)` points on `scale`: drift across, range up.
pub fn scatter(title: &str, points: &[(f64, f64)], d: &Dispersion, scale: &Scale) -> String {
    let (w, h) = (LEFT + PLOT_PX + RIGHT, TOP + PLOT_PX + BOTTOM);
    let (x0, x1, y0, y1) = (LEFT, LEFT + PLOT_PX, TOP, TOP + PLOT_PX);
    let title = escape(title);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r##"<title>{title}</title><rect width="100%" height="100%" fill="#fff"/>"##);
    let _ = writeln!(s, r#"<text x="{}" y="20" text-anchor="middle" font-size="14">{title}</text>"#, (x0 + x1) / 2.0);
    // Grid and ticks: the same values on every chart of the scale.
    let _ = writeln!(s, r##"<g class="grid" stroke="#e4e4e4" stroke-width="1">"##);
    for v in scale.drift.ticks() {
        let _ = writeln!(s, r#"<line x1="{0:.2}" y1="{y0}" x2="{0:.2}" y2="{y1}"/>"#, scale.x(v));
    }
    for v in scale.range.ticks() {
        let _ = writeln!(s, r#"<line x1="{x0}" y1="{0:.2}" x2="{x1}" y2="{0:.2}"/>"#, scale.y(v));
    }
    s.push_str("</g>\n");
    let _ = writeln!(s, r##"<rect x="{x0}" y="{y0}" width="{PLOT_PX}" height="{PLOT_PX}" fill="none" stroke="#999"/>"##);
    s.push_str("<g class=\"ticks\" font-size=\"11\" fill=\"#333\">\n");
    for v in scale.drift.ticks() {
        let _ = writeln!(s, r#"<text x="{:.2}" y="{}" text-anchor="middle">{}</text>"#, scale.x(v), y1 + 14.0, scale.drift.label(v));
    }
    for v in scale.range.ticks() {
        let _ = writeln!(s, r#"<text x="{}" y="{:.2}" text-anchor="end">{}</text>"#, x0 - 4.0, scale.y(v) + 4.0, scale.range.label(v));
    }
    s.push_str("</g>\n");
    let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">drift, m</text>"#, (x0 + x1) / 2.0, h - 10.0);
    // Rotations as translate-then-rotate: the three-argument rotate(a x y) is not read by every
    // SVG renderer.
    let _ = writeln!(s, r#"<text transform="translate(14 {}) rotate(-90)" text-anchor="middle">range, m</text>"#, (y0 + y1) / 2.0);
    // The data, clipped to the plot (a point outside a shared window would be a bug, but must not
    // draw over the labels).
    let _ = writeln!(s, r#"<clipPath id="plot"><rect x="{x0}" y="{y0}" width="{PLOT_PX}" height="{PLOT_PX}"/></clipPath>"#);
    s.push_str("<g clip-path=\"url(#plot)\">\n");
    for &(r, dd) in points {
        let _ = writeln!(
            s,
            r##"<circle class="impact" cx="{:.2}" cy="{:.2}" r="1.6" fill="#3465a4" fill-opacity="0.55"/>"##,
            scale.x(dd),
            scale.y(r)
        );
    }
    let (mr, md) = (d.range.mean_m, d.drift.mean_m);
    let (cx, cy) = (scale.x(md), scale.y(mr));
    // The paper's ellipse: axis-aligned, semi-axes the PI half-widths.
    let (rx, ry) =
        ((d.drift.pi95_m[1] - d.drift.pi95_m[0]) / 2.0 * scale.px_per_m, (d.range.pi95_m[1] - d.range.pi95_m[0]) / 2.0 * scale.px_per_m);
    let _ =
        writeln!(s, r##"<ellipse cx="{cx:.2}" cy="{cy:.2}" rx="{rx:.2}" ry="{ry:.2}" fill="none" stroke="#cc0000" stroke-width="1.5"/>"##);
    // The calibrated ellipse: eigen-axes of the covariance [[var_d, cov], [cov, var_r]], scaled by χ²₂(0.95).
    let cov = d.correlation * d.range.sd_m * d.drift.sd_m;
    let (a, b, c) = (d.drift.sd_m.powi(2), cov, d.range.sd_m.powi(2));
    let tr = (a + c) / 2.0;
    let root = (((a - c) / 2.0).powi(2) + b * b).sqrt();
    let (l1, l2) = (tr + root, (tr - root).max(0.0));
    let angle = 0.5 * (2.0 * b).atan2(a - c);
    // Drawn as a polygon of 96 points rather than a rotated <ellipse>: renderers disagree on
    // transformed ellipses, and the points are plain coordinates.
    let chi2 = radius2(d);
    let (u, v) = ((chi2 * l1).sqrt(), (chi2 * l2).sqrt());
    let (sa, ca) = angle.sin_cos();
    let outline: Vec<String> = (0..96)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 96.0;
            let (dd, dr) = (u * t.cos() * ca - v * t.sin() * sa, u * t.cos() * sa + v * t.sin() * ca);
            format!("{:.2},{:.2}", scale.x(md + dd), scale.y(mr + dr))
        })
        .collect();
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="none" stroke="#2e7d32" stroke-width="1.5" stroke-dasharray="5 3"/>"##,
        outline.join(" ")
    );
    let _ = writeln!(s, r##"<path d="M{:.2} {cy:.2}h10M{cx:.2} {:.2}v10" stroke="#000" stroke-width="1.5"/>"##, cx - 5.0, cy - 5.0);
    s.push_str("</g>\n");
    legend(&mut s, points, d, scale);
    s.push_str("</svg>\n");
    s
}

/// The legend, in the plot corner holding the fewest impacts.
fn legend(s: &mut String, points: &[(f64, f64)], d: &Dispersion, scale: &Scale) {
    const W: f64 = 222.0;
    const H: f64 = 70.0;
    let pad = 6.0;
    let corners = [
        (LEFT + pad, TOP + pad),
        (LEFT + PLOT_PX - W - pad, TOP + pad),
        (LEFT + pad, TOP + PLOT_PX - H - pad),
        (LEFT + PLOT_PX - W - pad, TOP + PLOT_PX - H - pad),
    ];
    let inside = |&(lx, ly): &(f64, f64)| {
        points
            .iter()
            .filter(|&&(r, dd)| {
                let (x, y) = (scale.x(dd), scale.y(r));
                (lx..=lx + W).contains(&x) && (ly..=ly + H).contains(&y)
            })
            .count()
    };
    // min_by_key keeps the first of equals: top left unless another corner is emptier.
    let (lx, ly) = corners.into_iter().min_by_key(inside).unwrap_or(corners[0]);
    let _ = writeln!(s, r#"<g class="legend" transform="translate({lx:.2} {ly:.2})">"#);
    let _ = writeln!(s, r##"<rect width="{W}" height="{H}" fill="#fff" fill-opacity="0.85" stroke="#bbb"/>"##);
    let rows = [
        (r##"<circle cx="14" cy="12" r="2.5" fill="#3465a4"/>"##.to_string(), format!("impacts (n = {})", d.n)),
        (r##"<path d="M9 28h10M14 23v10" stroke="#000" stroke-width="1.5"/>"##.to_string(), "mean impact".to_string()),
        (
            r##"<line x1="4" y1="44" x2="24" y2="44" stroke="#cc0000" stroke-width="1.5"/>"##.to_string(),
            format!("paper's ellipse (95 % PIs) {:.0} m²", d.area_m2),
        ),
        (
            r##"<line x1="4" y1="60" x2="24" y2="60" stroke="#2e7d32" stroke-width="1.5" stroke-dasharray="5 3"/>"##.to_string(),
            format!("95 % ellipse {:.0} m² (holds 95 %)", d.ellipse95_area_m2),
        ),
    ];
    for (k, (key, text)) in rows.iter().enumerate() {
        let _ = writeln!(s, r#"{key}<text x="30" y="{}">{}</text>"#, 16 + 16 * k, escape(text));
    }
    s.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::stats::dispersion;

    /// A cloud of `n` points around (range0, 0) with spreads `sr`, `sd` (deterministic).
    fn cloud(n: usize, range0: f64, sr: f64, sd: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let t = k as f64 * 2.399_963; // golden angle
                let rho = ((k as f64 + 0.5) / n as f64).sqrt() * 2.5;
                (range0 + sr * rho * t.sin(), sd * rho * t.cos())
            })
            .collect()
    }

    fn stats(points: &[(f64, f64)]) -> Dispersion {
        let (r, d): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
        dispersion(&r, &d).unwrap()
    }

    fn is_round(step: f64) -> bool {
        let mag = 10f64.powf(step.log10().floor());
        let m = step / mag;
        [1.0, 2.0, 5.0].iter().any(|x| (m - x).abs() < 1e-9)
    }

    #[test]
    fn steps_are_one_two_or_five_times_a_power_of_ten() {
        for (raw, step) in
            [(0.7, 1.0), (1.0, 1.0), (1.3, 2.0), (2.0, 2.0), (3.0, 5.0), (7.0, 10.0), (83.0, 100.0), (120.0, 200.0), (0.031, 0.05)]
        {
            assert!((nice_step(raw) - step).abs() < 1e-12, "{raw}: {}", nice_step(raw));
        }
        for k in 1..2000 {
            let raw = k as f64 * 0.37;
            let step = nice_step(raw);
            assert!(is_round(step) && step >= raw && step < raw * 2.5 + 1e-9, "{raw}: {step}");
        }
    }

    #[test]
    fn the_shared_scale_has_round_ticks_equal_axes_and_holds_every_case() {
        let clouds = [cloud(300, 13_700.0, 120.0, 70.0), cloud(300, 13_690.0, 30.0, 12.0), cloud(300, 13_720.0, 60.0, 40.0)];
        let extents: Vec<Extent> = clouds.iter().map(|c| Extent::of(c, &stats(c))).collect();
        let s = Scale::shared(&extents);
        for axis in [s.drift, s.range] {
            assert!(is_round(axis.step), "{axis:?}");
            for t in axis.ticks() {
                let k = t / axis.step;
                assert!((k - k.round()).abs() < 1e-9, "{t} not a multiple of {}", axis.step);
            }
            assert!((axis.hi - axis.lo) * s.px_per_m - PLOT_PX < 1e-9, "one metre is as many pixels across as up");
            assert!(axis.ticks().len() >= 4 && axis.ticks().len() <= 12, "{:?}", axis.ticks());
        }
        assert_eq!(s.drift.step, s.range.step);
        for e in &extents {
            assert!(s.drift.lo <= e.drift[0] && e.drift[1] <= s.drift.hi, "{e:?} in {s:?}");
            assert!(s.range.lo <= e.range[0] && e.range[1] <= s.range.hi, "{e:?} in {s:?}");
        }
        assert_eq!(s.range.label(13_700.0), "13700");
        assert_eq!(Axis { lo: -1.0, hi: 1.0, step: 0.5 }.label(-0.0), "0.0");
        assert_eq!(Axis { lo: -1.0, hi: 1.0, step: 0.05 }.label(0.15), "0.15");
    }

    #[test]
    fn a_point_mass_or_nothing_still_gets_a_window() {
        let s = Scale::shared(&[]);
        assert!(s.px_per_m.is_finite() && s.drift.hi > s.drift.lo);
        let e = Extent { drift: [5.0, 5.0], range: [100.0, 100.0] };
        let s = Scale::shared(&[e]);
        assert!(s.drift.lo <= 5.0 && 5.0 <= s.drift.hi && s.range.lo <= 100.0 && 100.0 <= s.range.hi, "{s:?}");
    }

    /// The attributes of the elements of the SVG, by element name, in order (parsing it checks it
    /// is well-formed XML).
    fn parse(svg: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not well-formed: {e}\n{svg}"))
    }

    fn texts(doc: &roxmltree::Document, group: &str) -> Vec<String> {
        doc.descendants()
            .filter(|n| n.attribute("class") == Some(group))
            .flat_map(|g| {
                g.children()
                    .filter(|c| c.is_element())
                    .map(|c| format!("{:?} {}", c.attributes().collect::<Vec<_>>(), c.text().unwrap_or("")))
            })
            .collect()
    }

    #[test]
    fn every_chart_on_one_scale_has_the_same_frame_and_is_well_formed_xml() {
        let clouds = [cloud(200, 13_700.0, 120.0, 70.0), cloud(50, 13_650.0, 20.0, 10.0)];
        let extents: Vec<Extent> = clouds.iter().map(|c| Extent::of(c, &stats(c))).collect();
        let scale = Scale::shared(&extents);
        let svgs: Vec<String> =
            clouds.iter().enumerate().map(|(k, c)| scatter(&format!("Case {k}: <A & B>"), c, &stats(c), &scale)).collect();
        let docs: Vec<roxmltree::Document> = svgs.iter().map(|s| parse(s)).collect();
        for (doc, c) in docs.iter().zip(&clouds) {
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg");
            assert_eq!(doc.descendants().filter(|n| n.attribute("class") == Some("impact")).count(), c.len());
            assert_eq!(doc.descendants().filter(|n| n.has_tag_name("ellipse")).count(), 1);
            assert_eq!(doc.descendants().filter(|n| n.has_tag_name("polygon")).count(), 1);
            let all_text: String = doc.descendants().filter_map(|n| n.text()).collect();
            for want in ["drift, m", "range, m", "impacts (n = ", "paper's ellipse", "95 % ellipse", "<A & B>"] {
                assert!(all_text.contains(want), "{want}");
            }
            // The tick labels are the scale's ticks, on both axes.
            let labels = texts(doc, "ticks");
            assert_eq!(labels.len(), scale.drift.ticks().len() + scale.range.ticks().len());
        }
        // Same size, same grid, same tick labels in the same places.
        assert_eq!(docs[0].root_element().attribute("viewBox"), docs[1].root_element().attribute("viewBox"));
        for group in ["grid", "ticks"] {
            assert_eq!(texts(&docs[0], group), texts(&docs[1], group), "{group}");
        }
        // A point maps to the same pixel in both (the first impact of chart 0 drawn on chart 1's scale).
        let p = clouds[0][0];
        let one = scatter("x", &[p], &stats(&clouds[0]), &scale);
        assert!(svgs[0].contains(&format!(r#"cx="{:.2}" cy="{:.2}""#, scale.x(p.1), scale.y(p.0))));
        assert!(one.contains(&format!(r#"cx="{:.2}" cy="{:.2}""#, scale.x(p.1), scale.y(p.0))));
    }
}
