//! An SVG scatter of impact points with both dispersion ellipses (the paper's Figures 10 and 12):
//! the paper's, with the prediction-interval half-widths as semi-axes, and the calibrated 95 %
//! ellipse of the range–drift covariance. Plain SVG, no dependencies, readable offline.

use std::fmt::Write;

use super::stats::Dispersion;

const SIZE: f64 = 480.0;
const MARGIN: f64 = 56.0;

/// The scatter of `(range_m, drift_m)` points, drift across, range up.
pub fn scatter(title: &str, points: &[(f64, f64)], d: &Dispersion) -> String {
    let (mr, md) = (d.range.mean_m, d.drift.mean_m);
    // Square axes around the mean, wide enough for every point and both ellipses.
    let cov = d.correlation * d.range.sd_m * d.drift.sd_m;
    let (a, b, c) = (d.drift.sd_m.powi(2), cov, d.range.sd_m.powi(2));
    let chi2 = -2.0 * 0.05f64.ln();
    let half_span = points
        .iter()
        .map(|&(r, dd)| (r - mr).abs().max((dd - md).abs()))
        .fold((d.range.pi95_m[1] - mr).max(d.drift.pi95_m[1] - md), f64::max)
        .max((chi2 * a.max(c)).sqrt() * 1.5)
        * 1.08;
    let scale = (SIZE - 2.0 * MARGIN) / (2.0 * half_span);
    let x = |drift: f64| SIZE / 2.0 + (drift - md) * scale;
    let y = |range: f64| SIZE / 2.0 - (range - mr) * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {SIZE} {SIZE}" width="{SIZE}" height="{SIZE}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#fff"/><title>{title}</title>"##);
    let _ = writeln!(s, r#"<text x="{}" y="20" text-anchor="middle" font-size="14">{title}</text>"#, SIZE / 2.0);
    let (lo, hi) = (MARGIN, SIZE - MARGIN);
    let _ = writeln!(s, r##"<rect x="{lo}" y="{lo}" width="{}" height="{}" fill="none" stroke="#999"/>"##, hi - lo, hi - lo);
    let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">drift, m (mean {md:.1})</text>"#, SIZE / 2.0, SIZE - 16.0);
    // Rotations as translate-then-rotate: the three-argument rotate(a x y) is not read by every
    // SVG renderer.
    let _ =
        writeln!(s, r#"<text transform="translate(16 {}) rotate(-90)" text-anchor="middle">range, m (mean {mr:.1})</text>"#, SIZE / 2.0);
    for k in [-1.0, 1.0] {
        let off = k * half_span / 1.08 * 0.8;
        let _ = writeln!(s, r#"<text x="{:.1}" y="{}" text-anchor="middle">{:+.0} m</text>"#, x(md + off), hi + 14.0, off);
        let _ = writeln!(s, r#"<text x="{}" y="{:.1}" text-anchor="end">{:+.0} m</text>"#, lo - 4.0, y(mr + off) + 4.0, off);
    }
    for &(r, dd) in points {
        let _ = writeln!(s, r##"<circle cx="{:.2}" cy="{:.2}" r="1.6" fill="#3465a4" fill-opacity="0.55"/>"##, x(dd), y(r));
    }
    // The paper's ellipse: axis-aligned, semi-axes the PI half-widths.
    let (rx, ry) = ((d.drift.pi95_m[1] - d.drift.pi95_m[0]) / 2.0 * scale, (d.range.pi95_m[1] - d.range.pi95_m[0]) / 2.0 * scale);
    let _ = writeln!(
        s,
        r##"<ellipse cx="{:.2}" cy="{:.2}" rx="{rx:.2}" ry="{ry:.2}" fill="none" stroke="#cc0000" stroke-width="1.5"/>"##,
        x(md),
        y(mr)
    );
    // The calibrated ellipse: eigen-axes of the covariance [[var_d, cov], [cov, var_r]], scaled by χ²₂(0.95).
    let tr = (a + c) / 2.0;
    let root = (((a - c) / 2.0).powi(2) + b * b).sqrt();
    let (l1, l2) = (tr + root, (tr - root).max(0.0));
    let angle = 0.5 * (2.0 * b).atan2(a - c);
    // Drawn as a polygon of 96 points rather than a rotated <ellipse>: renderers disagree on
    // transformed ellipses, and the points are plain coordinates.
    let (u, v) = ((chi2 * l1).sqrt(), (chi2 * l2).sqrt());
    let (sa, ca) = angle.sin_cos();
    let outline: Vec<String> = (0..96)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 96.0;
            let (dd, dr) = (u * t.cos() * ca - v * t.sin() * sa, u * t.cos() * sa + v * t.sin() * ca);
            format!("{:.2},{:.2}", x(md + dd), y(mr + dr))
        })
        .collect();
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="none" stroke="#2e7d32" stroke-width="1.5" stroke-dasharray="5 3"/>"##,
        outline.join(" ")
    );
    let _ = writeln!(s, r##"<text x="{lo}" y="46" fill="#cc0000">paper's ellipse {:.0} m²</text>"##, d.area_m2);
    let _ = writeln!(
        s,
        r##"<text x="{hi}" y="46" text-anchor="end" fill="#2e7d32">calibrated 95 % ellipse {:.0} m²</text>"##,
        d.ellipse95_area_m2
    );
    s.push_str("</svg>\n");
    s
}
