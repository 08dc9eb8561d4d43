//! The checks that say whether the capability figures can be believed: normality (Anderson–Darling),
//! stability (control charts with run rules) and the amount of data (the width of the Cpk interval).
//!
//! Each check ends in a [`Check`]: a verdict and one plain sentence. [`trusted_for`] turns the
//! three into one sentence on what the figures can be used for. Indices of chart points are 0-based
//! positions: of the value on the I chart, of the later value of the pair on the MR chart, of the
//! subgroup on the X̄ and S charts.

use rand::RngExt;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

use super::stats::{
    D2, Figures, StatsError, c4, check_magnitudes, check_values, d4, half_normal_scale, ln_normal_cdf, mean_and_squares, mean_moving_range,
    pooled_within_sigma, subgroups,
};

/// The resamples of the half-normal test's parametric bootstrap ([`anderson_darling_half_normal`]).
pub const HALF_NORMAL_RESAMPLES: usize = 1000;

/// The normality check fails below this p-value.
pub const NORMALITY_ALPHA: f64 = 0.05;

/// An Anderson–Darling goodness-of-fit test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AndersonDarling {
    /// A² = −n − (1/n)Σ(2i − 1)[ln F(x₍ᵢ₎) + ln(1 − F(x₍ₙ₊₁₋ᵢ₎))] with the fitted F.
    pub a2: f64,
    /// A*² = A²(1 + 0.75/n + 2.25/n²) for the normal; A² itself for the half-normal.
    pub a2_adjusted: f64,
    pub p_value: f64,
}

/// A² from the sorted values' ln F and ln(1 − F) (both ascending in x).
fn anderson_darling_statistic(ln_cdf: &[f64], ln_sf: &[f64]) -> f64 {
    let n = ln_cdf.len();
    let sum: f64 = (0..n).map(|i| (2 * i + 1) as f64 * (ln_cdf[i] + ln_sf[n - 1 - i])).sum();
    -(n as f64) - sum / n as f64
}

/// The p-value of A*² for the normal with estimated mean and variance: D'Agostino & Stephens' (1986,
/// "Goodness-of-Fit Techniques", ch. 4) piecewise exponential formula, the one Minitab and
/// statsmodels' `normal_ad` use. Beyond A*² = 13 (p < 5e-31) it is 0, as in statsmodels (the
/// fitted exponential turns upward there).
pub fn normal_ad_p_value(a2_adjusted: f64) -> f64 {
    let a = a2_adjusted;
    let p = if a < 0.2 {
        1.0 - (-13.436 + 101.14 * a - 223.73 * a * a).exp()
    } else if a < 0.34 {
        1.0 - (-8.318 + 42.796 * a - 59.938 * a * a).exp()
    } else if a < 0.6 {
        (0.9177 - 4.279 * a - 1.38 * a * a).exp()
    } else if a <= 13.0 {
        (1.2937 - 5.709 * a + 0.0186 * a * a).exp()
    } else {
        0.0
    };
    p.clamp(0.0, 1.0)
}

/// The Anderson–Darling test of normality with the mean and s (n − 1 divisor) estimated from the
/// data (both parameters unknown, D'Agostino & Stephens 1986, ch. 4): A², the modified
/// A*² = A²(1 + 0.75/n + 2.25/n²) and the p-value of [`normal_ad_p_value`]. The p formula is fitted for n ≥ 8; below it is rough. Errors
/// for fewer than 2 values, a non-finite value or all values equal.
pub fn anderson_darling_normal(values: &[f64]) -> Result<AndersonDarling, StatsError> {
    check_values(values)?;
    let n = values.len();
    let (mean, squares) = mean_and_squares(values);
    let s = (squares / (n - 1) as f64).sqrt();
    if !(mean.is_finite() && s.is_finite()) {
        return Err(StatsError::Overflow);
    }
    if s <= 0.0 {
        return Err(StatsError::ZeroSpread { value: mean });
    }
    let mut z: Vec<f64> = values.iter().map(|x| (x - mean) / s).collect();
    z.sort_by(f64::total_cmp);
    let ln_cdf: Vec<f64> = z.iter().map(|&t| ln_normal_cdf(t)).collect();
    let ln_sf: Vec<f64> = z.iter().map(|&t| ln_normal_cdf(-t)).collect();
    let a2 = anderson_darling_statistic(&ln_cdf, &ln_sf);
    let nf = n as f64;
    let a2_adjusted = a2 * (1.0 + 0.75 / nf + 2.25 / (nf * nf));
    Ok(AndersonDarling { a2, a2_adjusted, p_value: normal_ad_p_value(a2_adjusted) })
}

/// A² of magnitudes against the half-normal fitted by σ̂ = √(Σr²/n): F(r) = 2Φ(r/σ̂) − 1 =
/// erf(r/(σ̂√2)), 1 − F(r) = 2Φ(−r/σ̂). ln F uses erf directly below u = 1 (where it is accurate
/// relative to itself) and ln(1 − erfc) above. A magnitude of exactly 0 has F = 0 and ln F = −∞;
/// it is counted at F = 2.2e-308 (f64::MIN_POSITIVE) so that A² stays finite — it is then large,
/// and the test fails: magnitudes recorded at a resolution near σ̂ are not half-normal.
fn half_normal_statistic(magnitudes: &mut [f64]) -> f64 {
    magnitudes.sort_by(f64::total_cmp);
    let sigma = half_normal_scale(magnitudes);
    let x = |r: f64| r / sigma / std::f64::consts::SQRT_2;
    let ln_cdf: Vec<f64> = magnitudes
        .iter()
        .map(|&r| {
            let t = x(r);
            if t < 1.0 { libm::erf(t).max(f64::MIN_POSITIVE).ln() } else { (-libm::erfc(t)).ln_1p() }
        })
        .collect();
    let ln_sf: Vec<f64> = magnitudes.iter().map(|&r| std::f64::consts::LN_2 + ln_normal_cdf(-r / sigma)).collect();
    anderson_darling_statistic(&ln_cdf, &ln_sf)
}

/// The Anderson–Darling test of magnitudes (runout, ≥ 0) against the half-normal with fitted scale.
///
/// A² against F(r) = 2Φ(r/σ̂) − 1 with σ̂ = √(Σr²/n) (`half_normal_statistic`; a magnitude of
/// exactly 0 is counted at F = 2.2e-308, which fails the test); `a2_adjusted` = `a2` (no tabled
/// modification exists). The p-value is a seeded parametric bootstrap: [`HALF_NORMAL_RESAMPLES`] samples of n half-normal
/// magnitudes (ChaCha8 on `seed`), each with its own refitted σ̂, and p = (1 + #{A²* ≥ A²})/(B + 1).
/// The half-normal is a scale family and σ̂ is scale-equivariant, so A²'s null distribution does
/// not depend on σ: resampling at σ = 1 is exact, and the test's level is exact up to the Monte
/// Carlo error of p (√(p(1 − p)/B) ≈ 0.007 at p = 0.05). Deterministic for a seed. Errors as
/// [`super::stats::half_normal_figures`]'s.
pub fn anderson_darling_half_normal(magnitudes: &[f64], seed: u64) -> Result<AndersonDarling, StatsError> {
    check_magnitudes(magnitudes)?;
    let n = magnitudes.len();
    let a2 = half_normal_statistic(&mut magnitudes.to_vec());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resample = vec![0.0; n];
    let mut exceed = 0usize;
    for _ in 0..HALF_NORMAL_RESAMPLES {
        for r in resample.iter_mut() {
            *r = rng.sample::<f64, _>(StandardNormal).abs();
        }
        if half_normal_statistic(&mut resample) >= a2 {
            exceed += 1;
        }
    }
    let p_value = (1 + exceed) as f64 / (HALF_NORMAL_RESAMPLES + 1) as f64;
    Ok(AndersonDarling { a2, a2_adjusted: a2, p_value })
}

/// One plotted point of a control chart. `lcl` is `None` where the lower limit is 0 or below (the
/// MR chart, the S chart of subgroups of 5 or fewer).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChartPoint {
    pub index: usize,
    pub value: f64,
    pub lcl: Option<f64>,
    pub center: f64,
    pub ucl: f64,
}

/// A run-rule violation, at the index of the point that completes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    pub index: usize,
    /// 1, 2 or 3 (Nelson 1984; Minitab's tests 1–3), see [`run_rules`].
    pub rule: u8,
    pub text: String,
}

/// A control chart: "I", "MR", "Xbar" or "S".
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chart {
    pub name: String,
    pub points: Vec<ChartPoint>,
    pub violations: Vec<Violation>,
}

/// The run rules, numbered as Nelson (1984, J. Quality Technology 16:237) and Minitab's tests:
///
/// 1. a point beyond the 3σ control limits (strictly above the UCL or below the LCL);
/// 2. nine points in a row on the same side of the centre line (a point on the line ends a run;
///    Western Electric's handbook uses eight);
/// 3. six points in a row steadily increasing or steadily decreasing (five strict rises or falls;
///    a tie ends the trend).
///
/// Each violation is reported at the point that completes it, so a run of 11 on one side gives
/// three rule-2 violations (at its 9th, 10th and 11th points), as Minitab marks them.
pub fn run_rules(points: &[ChartPoint], rules: &[u8]) -> Vec<Violation> {
    let mut out = Vec::new();
    let (mut side, mut side_run) = (0i8, 0usize);
    let (mut rises, mut falls) = (0usize, 0usize);
    for (k, p) in points.iter().enumerate() {
        if rules.contains(&1) {
            if p.value > p.ucl {
                out.push(violation(p.index, 1, format!("point {} ({}) is above the UCL {}", p.index, num(p.value), num(p.ucl))));
            } else if let Some(lcl) = p.lcl.filter(|&l| p.value < l) {
                out.push(violation(p.index, 1, format!("point {} ({}) is below the LCL {}", p.index, num(p.value), num(lcl))));
            }
        }
        let s = if p.value > p.center {
            1
        } else if p.value < p.center {
            -1
        } else {
            0
        };
        side_run = if s != 0 && s == side { side_run + 1 } else { usize::from(s != 0) };
        side = s;
        if rules.contains(&2) && side_run >= 9 {
            let where_ = if side > 0 { "above" } else { "below" };
            out.push(violation(p.index, 2, format!("point {} ends {side_run} points in a row {where_} the centre line", p.index)));
        }
        if k > 0 {
            let prev = points[k - 1].value;
            rises = if p.value > prev { rises + 1 } else { 0 };
            falls = if p.value < prev { falls + 1 } else { 0 };
        }
        if rules.contains(&3) && (rises >= 5 || falls >= 5) {
            let (count, dir) = if rises >= 5 { (rises + 1, "increasing") } else { (falls + 1, "decreasing") };
            out.push(violation(p.index, 3, format!("point {} ends {count} points in a row steadily {dir}", p.index)));
        }
    }
    out
}

fn violation(index: usize, rule: u8, text: String) -> Violation {
    Violation { index, rule, text }
}

/// A number for a sentence: 4 significant digits.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

fn chart(name: &str, points: Vec<ChartPoint>, rules: &[u8]) -> Chart {
    let violations = run_rules(&points, rules);
    Chart { name: name.to_string(), points, violations }
}

fn empty_charts(a: &str, b: &str) -> (Chart, Chart) {
    (chart(a, Vec::new(), &[]), chart(b, Vec::new(), &[]))
}

/// The individuals and moving-range charts (Montgomery, ch. 6).
///
/// I chart: the values, centre x̄, limits x̄ ± 3·MR̄/d₂; rules 1–3. MR chart: |xᵢ − xᵢ₋₁| at index
/// i ≥ 1, centre MR̄, UCL D₄·MR̄ (D₄ = 1 + 3d₃/d₂ ≈ 3.267, [`d4`]), no LCL (D₃ = 0); rule 1.
/// Fewer than 2 values or a non-finite one give charts without points (the data layer reports
/// them); all values equal give limits on the centre line and no violation.
pub fn individuals_moving_range(values: &[f64]) -> (Chart, Chart) {
    if values.len() < 2 || values.iter().any(|v| !v.is_finite()) {
        return empty_charts("I", "MR");
    }
    let (mean, _) = mean_and_squares(values);
    let mr_bar = mean_moving_range(values);
    let sigma = mr_bar / D2;
    let (lcl, ucl) = (mean - 3.0 * sigma, mean + 3.0 * sigma);
    let i_points =
        values.iter().enumerate().map(|(index, &value)| ChartPoint { index, value, lcl: Some(lcl), center: mean, ucl }).collect();
    let mr_ucl = d4() * mr_bar;
    let mr_points = values
        .windows(2)
        .enumerate()
        .map(|(k, w)| ChartPoint { index: k + 1, value: (w[1] - w[0]).abs(), lcl: None, center: mr_bar, ucl: mr_ucl })
        .collect();
    (chart("I", i_points, &[1, 2, 3]), chart("MR", mr_points, &[1]))
}

/// The X̄ and S charts of consecutive subgroups (Montgomery, ch. 6, with the limits for unequal
/// subgroup sizes).
///
/// σ̂ is the pooled within σ s_p/c4(d) of [`super::stats::normal_figures`]. X̄ chart: subgroup
/// means, centre X̿ (the mean of all values), limits X̿ ± 3σ̂/√nᵢ; rules 1–3. S chart: subgroup
/// standard deviations sᵢ (nᵢ − 1 divisor), centre c4(nᵢ)σ̂, limits c4σ̂ ± 3σ̂√(1 − c4²), the LCL
/// `None` where it is ≤ 0 (nᵢ ≤ 5); rule 1. Subgroups of fewer than 2 values, sizes that do not add
/// up to the number of values or a non-finite value give charts without points; subgroups whose
/// values are all equal give σ̂ = 0 and limits on the centre lines.
pub fn xbar_s(values: &[f64], subgroup_sizes: &[usize]) -> (Chart, Chart) {
    let valid = values.iter().all(|v| v.is_finite()) && !subgroup_sizes.is_empty() && subgroup_sizes.iter().all(|&s| s >= 2);
    let groups = match subgroups(values, Some(subgroup_sizes)) {
        Ok(Some(groups)) if valid => groups,
        _ => return empty_charts("Xbar", "S"),
    };
    // The only error left is zero within spread: σ̂ = 0, limits on the centre lines.
    let sigma = pooled_within_sigma(values, subgroup_sizes).unwrap_or(0.0);
    let (grand, _) = mean_and_squares(values);
    let mut xbar_points = Vec::with_capacity(groups.len());
    let mut s_points = Vec::with_capacity(groups.len());
    for (index, g) in groups.iter().enumerate() {
        let ni = g.len() as f64;
        let (mean, squares) = mean_and_squares(g);
        let half = 3.0 * sigma / ni.sqrt();
        xbar_points.push(ChartPoint { index, value: mean, lcl: Some(grand - half), center: grand, ucl: grand + half });
        let c = c4(ni);
        let (center, spread) = (c * sigma, 3.0 * sigma * (1.0 - c * c).sqrt());
        let lcl = Some(center - spread).filter(|&l| l > 0.0);
        s_points.push(ChartPoint { index, value: (squares / (ni - 1.0)).sqrt(), lcl, center, ucl: center + spread });
    }
    (chart("Xbar", xbar_points, &[1, 2, 3]), chart("S", s_points, &[1]))
}

/// The verdict of one check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Warn,
    Fail,
}

/// One check: `kind` is "normality", "stability" or "data".
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    pub kind: String,
    pub verdict: Verdict,
    pub sentence: String,
}

/// The distribution a goodness-of-fit test was against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fitted {
    Normal,
    HalfNormal,
}

impl Fitted {
    fn name(self) -> &'static str {
        match self {
            Fitted::Normal => "normal",
            Fitted::HalfNormal => "half-normal",
        }
    }
}

/// A p-value for a sentence: two decimals from 0.1, three from 0.001, then four, then "< 0.0001".
fn p_text(p: f64) -> String {
    match p {
        p if p >= 0.1 => format!("p = {p:.2}"),
        p if p >= 0.001 => format!("p = {p:.3}"),
        p if p >= 0.0001 => format!("p = {p:.4}"),
        _ => "p < 0.0001".to_string(),
    }
}

/// The normality check: fail when the Anderson–Darling p-value is below [`NORMALITY_ALPHA`].
pub fn normality_check(ad: &AndersonDarling, fitted: Fitted) -> Check {
    let name = fitted.name();
    let stat = format!("Anderson–Darling A² = {:.2}, {}", ad.a2, p_text(ad.p_value));
    let (verdict, sentence) = if ad.p_value < NORMALITY_ALPHA {
        let s = format!(
            "The values do not follow a {name} distribution ({stat}): the expected ppm and the indices' meaning rest on that distribution and may be far off in the tails."
        );
        (Verdict::Fail, s)
    } else {
        (Verdict::Pass, format!("The values are consistent with a {name} distribution ({stat})."))
    };
    Check { kind: "normality".to_string(), verdict, sentence }
}

/// Maximal stretches of consecutive indices in `indices` (sorted): their (first, last).
fn stretches(indices: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for &i in indices {
        match out.last_mut() {
            Some(last) if i == last.1 + 1 => last.1 = i,
            _ => out.push((i, i)),
        }
    }
    out
}

/// The phrase for the points beyond the limits (rule 1), if any: counted per chart, and the charts
/// named unless only the first (the I or X̄ chart) has them.
fn rule_1_phrase(charts: &[Chart]) -> Option<String> {
    let counts: Vec<(&str, usize)> =
        charts.iter().map(|c| (c.name.as_str(), c.violations.iter().filter(|v| v.rule == 1).count())).filter(|&(_, k)| k > 0).collect();
    let points = |k: usize| if k == 1 { "1 point".to_string() } else { format!("{k} points") };
    match counts.as_slice() {
        [] => None,
        [(name, k)] if *name == charts[0].name => Some(format!("{} beyond the control limits (rule 1)", points(*k))),
        [(first, k), rest @ ..] => {
            let mut parts = vec![format!("{} beyond the control limits of the {} chart", points(*k), display(first))];
            parts.extend(rest.iter().map(|(name, k)| format!("{k} of the {} chart", display(name))));
            Some(format!("{} (rule 1)", join_and(&parts)))
        }
    }
}

/// The phrase for the runs (rule 2) or trends (rule 3) over all charts, if any: consecutive
/// violations are one run, of length (last − first) + 9 (or + 6).
fn run_phrase(charts: &[Chart], rule: u8) -> Option<String> {
    let shortest = if rule == 2 { 9 } else { 6 };
    let runs: Vec<usize> = charts
        .iter()
        .flat_map(|c| {
            let idx: Vec<usize> = c.violations.iter().filter(|v| v.rule == rule).map(|v| v.index).collect();
            stretches(&idx).into_iter().map(|(a, b)| b - a + shortest).collect::<Vec<usize>>()
        })
        .collect();
    let longest = runs.iter().copied().max()?;
    Some(match (rule, runs.len()) {
        (2, 1) => format!("a run of {longest} on one side (rule 2)"),
        (2, k) => format!("{k} runs of 9 or more on one side, the longest {longest} (rule 2)"),
        (_, 1) => format!("a trend of {longest} rising or falling (rule 3)"),
        (_, k) => format!("{k} trends of 6 or more rising or falling, the longest {longest} (rule 3)"),
    })
}

/// A chart's name in a sentence ("Xbar" is X̄).
fn display(name: &str) -> &str {
    if name == "Xbar" { "X̄" } else { name }
}

/// "a", "a and b", "a, b and c".
fn join_and(parts: &[String]) -> String {
    match parts {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The stability check: fail if any chart has a violation. The sentence counts the points beyond
/// the limits and the runs, and names the rules; a chart pair without points (too few or invalid
/// values) gives a warning that stability is unknown.
pub fn stability_check(charts: &[Chart]) -> Check {
    let kind = "stability".to_string();
    let names: Vec<String> = charts.iter().map(|c| display(&c.name).to_string()).collect();
    let names = join_and(&names);
    let plotted = charts.first().map_or(0, |c| c.points.len());
    let unit = if charts.first().is_some_and(|c| c.name == "Xbar") { "subgroups" } else { "parts" };
    if plotted == 0 {
        let sentence = "No control chart could be drawn (too few or invalid values), so the process's stability is unknown.".to_string();
        return Check { kind, verdict: Verdict::Warn, sentence };
    }
    let phrases: Vec<String> = [rule_1_phrase(charts), run_phrase(charts, 2), run_phrase(charts, 3)].into_iter().flatten().collect();
    if phrases.is_empty() {
        let sentence = format!(
            "The process was stable: on the {names} charts of {plotted} {unit}, no point is beyond the control limits (rule 1), in a run of 9 on one side (rule 2) or in a trend of 6 (rule 3)."
        );
        Check { kind, verdict: Verdict::Pass, sentence }
    } else if shift_signal(charts) {
        let sentence = format!(
            "The process was not stable: {}; the indices describe these parts, not what the process will make.",
            join_and(&phrases)
        );
        Check { kind, verdict: Verdict::Fail, sentence }
    } else {
        let sentence = format!(
            "The process may not be stable: {}; a stable process gives such a signal now and then, so look at the chart before trusting the indices for future parts.",
            join_and(&phrases)
        );
        Check { kind, verdict: Verdict::Warn, sentence }
    }
}

/// Whether the location chart (I or X̄) shows a point beyond its limits (rule 1) or a run of 9 on
/// one side (rule 2): the signals of a shifted mean, which fail the stability check. A trend of 6
/// (rule 3) or a spread chart's point (MR, S) alone only warns: with all four tests on 50 points a
/// stable normal process shows at least one signal about a third of the time (each test's false
/// alarms: rule 1 on I 0.27 % a point, 13 % over 50; rule 1 on MR about 1 % a point; rules 2 and 3
/// roughly 10–15 % each over 50), so failing on any of them would call most stable processes unstable.
fn shift_signal(charts: &[Chart]) -> bool {
    charts.first().is_some_and(|c| c.violations.iter().any(|v| v.rule == 1 || v.rule == 2))
}

/// The relative half-width of the Cpk interval below which the data check passes.
pub const DATA_PASS: f64 = 0.15;
/// The relative half-width up to which the data check warns (beyond it fails).
pub const DATA_WARN: f64 = 0.30;

/// The amount-of-data check: the Cpk interval's half-width relative to Cpk, pass ≤ 15 % (about
/// 150 individuals), warn ≤ 30 % (about 40: the textbook study of 50 parts warns), fail beyond (or when Cpk ≤ 0, where a relative width means nothing). The width
/// shrinks as 1/√n, so about 4n parts halve it; the sentence says so.
pub fn data_check(figures: &Figures) -> Check {
    let kind = "data".to_string();
    let Some(cpk) = &figures.cpk else {
        let sentence = "No Cpk was computed, so the amount of data cannot be judged.".to_string();
        return Check { kind, verdict: Verdict::Warn, sentence };
    };
    let half = (cpk.interval.high - cpk.interval.low) / 2.0;
    let level = (figures.confidence * 1000.0).round() / 10.0;
    let interval = format!("{level} % interval {:.2} to {:.2}", cpk.interval.low, cpk.interval.high);
    let halve = format!("about {} parts would halve its width", 4 * figures.n);
    let n = figures.n;
    if cpk.value <= 0.0 {
        let sentence = format!(
            "With {n} parts, Cpk = {:.2} ({interval}) is not positive, so its precision cannot be judged relative to it; {halve}.",
            cpk.value
        );
        return Check { kind, verdict: Verdict::Fail, sentence };
    }
    let rel = half / cpk.value;
    let (verdict, judgement) = if rel <= DATA_PASS {
        (Verdict::Pass, "enough data")
    } else if rel <= DATA_WARN {
        (Verdict::Warn, "a rough figure")
    } else {
        (Verdict::Fail, "too few parts for a firm figure")
    };
    let sentence = format!(
        "With {n} parts, Cpk = {:.2} is known to ±{:.2} ({interval}, ±{:.0} %): {judgement}; {halve}.",
        cpk.value,
        half,
        rel * 100.0
    );
    Check { kind, verdict, sentence }
}

/// One sentence on what the figures can be trusted for, given the checks (by their `kind`).
pub fn trusted_for(checks: &[Check]) -> String {
    let verdict = |kind: &str| checks.iter().find(|c| c.kind == kind).map(|c| c.verdict);
    let (stability, normality, data) = (verdict("stability"), verdict("normality"), verdict("data"));
    if [stability, normality, data].iter().all(|v| *v == Some(Verdict::Pass)) {
        return format!(
            "The figures can be trusted to predict what the process will make: it was stable, the values fit the model, and the data pin Cpk down to within {:.0} %.",
            100.0 * DATA_PASS
        );
    }
    let mut sentence = match stability {
        Some(Verdict::Pass) => "The figures predict what the process will make".to_string(),
        Some(Verdict::Fail) => {
            "The figures describe only the parts measured, not what the process will make, because it was not stable".to_string()
        }
        _ => "The figures describe the parts measured and predict the process only if it is stable, which was not shown".to_string(),
    };
    match normality {
        Some(Verdict::Pass) => {}
        Some(Verdict::Fail) => sentence.push_str(
            "; the indices still compare the spread with the tolerance, but the ppm rest on a distribution that does not fit and may be far off",
        ),
        _ => sentence.push_str("; the fit of the distribution behind the ppm was not checked"),
    }
    match data {
        Some(Verdict::Pass) => {}
        Some(Verdict::Warn) => {
            sentence.push_str("; with this much data, rely on the lower end of the Cpk interval rather than on Cpk itself")
        }
        Some(Verdict::Fail) => sentence.push_str("; with this little data only the lower end of the Cpk interval is a safe figure"),
        None => sentence.push_str("; the amount of data was not checked"),
    }
    sentence.push('.');
    sentence
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::stats::{Limits, normal_figures};

    fn violations(c: &Chart) -> Vec<(usize, u8)> {
        c.violations.iter().map(|v| (v.index, v.rule)).collect()
    }

    #[test]
    fn anderson_darling_matches_statsmodels_on_a_small_set() {
        // statsmodels 0.15.0 normal_ad([2.1, 3.4, 1.9, 5.6, 4.4, 3.3, 2.8, 3.9, 4.1, 2.5]) returns
        // A² = 0.1693306479823118 (unadjusted) and p = 0.9062372715483287 from A*² (run once in
        // Python and copied here; the full comparison is tests/numerics/capability_reference.rs).
        let x = [2.1, 3.4, 1.9, 5.6, 4.4, 3.3, 2.8, 3.9, 4.1, 2.5];
        let ad = anderson_darling_normal(&x).unwrap();
        assert!((ad.a2 - A2_SMALL).abs() < 1e-9, "{ad:?}");
        assert!((ad.a2_adjusted - A2_SMALL * (1.0 + 0.075 + 0.0225)).abs() < 1e-12);
        assert!((ad.p_value - P_SMALL).abs() < 1e-9, "{ad:?}");
    }

    const A2_SMALL: f64 = 0.169_330_647_982_311_8;
    const P_SMALL: f64 = 0.906_237_271_548_328_7;

    #[test]
    fn the_p_formula_has_four_pieces() {
        // Each piece at one point, by hand from D'Agostino & Stephens' coefficients.
        assert!((normal_ad_p_value(0.1) - (1.0 - (-13.436 + 10.114 - 2.2373f64).exp())).abs() < 1e-15);
        assert!((normal_ad_p_value(0.3) - (1.0 - (-8.318 + 12.8388 - 5.39442f64).exp())).abs() < 1e-15);
        assert!((normal_ad_p_value(0.5) - (0.9177 - 2.1395 - 0.345f64).exp()).abs() < 1e-15);
        assert!((normal_ad_p_value(1.0) - (1.2937 - 5.709 + 0.0186f64).exp()).abs() < 1e-15);
        assert_eq!(normal_ad_p_value(13.5), 0.0);
        // The classic critical value: A*² = 0.752 at p = 0.05.
        assert!((normal_ad_p_value(0.752) - 0.05).abs() < 0.001);
    }

    #[test]
    fn anderson_darling_errors() {
        assert_eq!(anderson_darling_normal(&[1.0]), Err(StatsError::TooFewValues { n: 1 }));
        assert_eq!(anderson_darling_normal(&[2.0; 5]), Err(StatsError::ZeroSpread { value: 2.0 }));
        assert_eq!(anderson_darling_normal(&[1.0, f64::NAN]), Err(StatsError::NonFinite { index: 1 }));
        assert_eq!(anderson_darling_half_normal(&[1.0], 1), Err(StatsError::TooFewValues { n: 1 }));
        assert_eq!(anderson_darling_half_normal(&[0.0, 0.0], 1), Err(StatsError::ZeroSpread { value: 0.0 }));
        assert_eq!(anderson_darling_half_normal(&[1.0, -1.0], 1), Err(StatsError::NegativeMagnitude { index: 1, value: -1.0 }));
        assert_eq!(anderson_darling_half_normal(&[1.0, f64::INFINITY], 1), Err(StatsError::NonFinite { index: 1 }));
        // A zero magnitude keeps A² finite.
        let ad = anderson_darling_half_normal(&[0.0, 0.5, 1.0, 1.5], 1).unwrap();
        assert!(ad.a2.is_finite() && ad.p_value < 0.05, "{ad:?}");
    }

    fn half_normal_sample(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| 0.02 * rng.sample::<f64, _>(StandardNormal).abs()).collect()
    }

    #[test]
    fn the_half_normal_test_is_seeded_and_tells_rayleigh_from_half_normal() {
        let r = half_normal_sample(200, 5);
        let a = anderson_darling_half_normal(&r, 11).unwrap();
        assert_eq!(a, anderson_darling_half_normal(&r, 11).unwrap());
        let b = anderson_darling_half_normal(&r, 12).unwrap();
        assert_eq!(a.a2, b.a2);
        assert!(a.p_value != b.p_value || a.p_value == 1.0);
        assert_eq!(a.a2, a.a2_adjusted);
        assert!(a.p_value > 0.05, "{a:?}");
        // The magnitude of a 2-D normal vector is Rayleigh, not half-normal: density 0 at 0.
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let rayleigh: Vec<f64> = (0..200)
            .map(|_| {
                let (x, y): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
                x.hypot(y)
            })
            .collect();
        let ray = anderson_darling_half_normal(&rayleigh, 11).unwrap();
        assert!(ray.p_value < 0.01 && ray.a2 > 3.0, "{ray:?}");
        // A scale change leaves A² as it was (σ̂ is refitted).
        let scaled: Vec<f64> = r.iter().map(|v| v * 1000.0).collect();
        assert!((anderson_darling_half_normal(&scaled, 11).unwrap().a2 - a.a2).abs() < 1e-9);
    }

    #[test]
    fn the_half_normal_p_values_are_uniform_under_the_null() {
        // 100 half-normal samples of 20: the p-values' mean is ½ with a standard error of
        // 1/√(12·100) ≈ 0.029, so ±0.09 is 3 standard errors. A bootstrap that did not refit σ̂
        // (A²* against the true σ = 1) would have a stochastically larger A²* and p near 0.7.
        let ps: Vec<f64> = (0..100).map(|k| anderson_darling_half_normal(&half_normal_sample(20, 100 + k), k).unwrap().p_value).collect();
        let mean = ps.iter().sum::<f64>() / ps.len() as f64;
        assert!((mean - 0.5).abs() < 0.09, "{mean}");
        let rejected = ps.iter().filter(|&&p| p < 0.05).count();
        assert!(rejected <= 12, "{rejected}");
    }

    /// A sequence alternating a, b, ..., `count` values.
    fn alternate(a: f64, b: f64, count: usize) -> Vec<f64> {
        (0..count).map(|i| if i % 2 == 0 { a } else { b }).collect()
    }

    #[test]
    fn rule_1_alone() {
        // Alternating ±0.1 with +5 at index 10 and −5 at index 25 (mean 0): MR̄ = (25·0.2 + 4·5)/29
        // ≈ 0.862, σ̂ ≈ 0.764, limits ≈ ±2.29, so only 10 and 25 are beyond; the MR chart
        // (UCL ≈ 2.82) flags the four jumps of 4.9–5.1 at 10, 11, 25, 26. No run, no trend.
        let mut x = alternate(0.1, -0.1, 10);
        x.push(5.0);
        x.extend(alternate(0.1, -0.1, 14));
        x.push(-5.0);
        x.extend(alternate(0.1, -0.1, 4));
        let (i, mr) = individuals_moving_range(&x);
        assert_eq!(violations(&i), vec![(10, 1), (25, 1)]);
        assert_eq!(violations(&mr), vec![(10, 1), (11, 1), (25, 1), (26, 1)]);
        assert_eq!((i.points.len(), mr.points.len()), (30, 29));
        assert!(mr.points.iter().all(|p| p.lcl.is_none() && (p.ucl / p.center - d4()).abs() < 1e-12));
        assert!(i.violations[0].text.contains("above the UCL") && i.violations[1].text.contains("below the LCL"));
    }

    #[test]
    fn rule_2_alone() {
        // Ten values below (−1, −0.6, ...) then ten above (0.6, 1, ...): mean 0, MR̄ = (18·0.4 +
        // 1.2)/19 ≈ 0.442, limits ±1.18 and MR UCL 1.44, no trend. Runs of 10 on each side complete
        // 9 at indices 8 and 18 and go on at 9 and 19.
        let mut x = alternate(-1.0, -0.6, 10);
        x.extend(alternate(0.6, 1.0, 10));
        let (i, mr) = individuals_moving_range(&x);
        assert_eq!(violations(&i), vec![(8, 2), (9, 2), (18, 2), (19, 2)]);
        assert!(mr.violations.is_empty());
        assert!(i.violations[0].text.contains("9 points in a row below"));
        // A point on the centre line ends a run.
        let mut y = alternate(-1.0, -0.6, 8);
        y.push(0.0);
        y.extend(alternate(-1.0, -0.6, 8));
        y.extend(alternate(1.0, 0.6, 8));
        let centre = individuals_moving_range(&y).0.points[0].center;
        assert!(centre < 0.0 && run_rules(&individuals_moving_range(&y).0.points, &[2]).is_empty());
    }

    #[test]
    fn rule_3_alone() {
        // Alternating ±0.5, a steady rise −0.5, −0.3, ..., 0.5 (indices 10–15), alternating again
        // (16–25, ending at 0.5), then 0.5 (a tie) and a steady fall 0.3, ..., −0.7 (27–32): six
        // points 26–31 and seven 26–32. MR̄ = 21.2/32 ≈ 0.66, limits ≈ −0.02 ± 1.76, MR UCL ≈ 2.16,
        // no run of 9.
        let mut x = alternate(0.5, -0.5, 10);
        x.extend([-0.5, -0.3, -0.1, 0.1, 0.3, 0.5]);
        x.extend(alternate(-0.5, 0.5, 10));
        x.extend([0.5, 0.3, 0.1, -0.1, -0.3, -0.5, -0.7]);
        let (i, mr) = individuals_moving_range(&x);
        assert_eq!(violations(&i), vec![(15, 3), (31, 3), (32, 3)]);
        assert!(mr.violations.is_empty());
        assert!(i.violations[0].text.contains("6 points in a row steadily increasing"));
        assert!(i.violations[2].text.contains("7 points in a row steadily decreasing"));
        // Five points rising are not a trend.
        let mut y = alternate(0.5, -0.5, 10);
        y.extend([-0.3, -0.1, 0.1, 0.3]);
        y.extend(alternate(-0.5, 0.5, 10));
        assert!(individuals_moving_range(&y).0.violations.is_empty());
    }

    #[test]
    fn xbar_and_s_limits_and_rule_1() {
        // 12 subgroups of 5 with the same within spread, subgroup 4 shifted by +3 and subgroup 9
        // with three times the spread. σ̂ is the pooled s_p/c4(49).
        let base = [-0.2, -0.1, 0.0, 0.1, 0.2];
        let mut x = Vec::new();
        for g in 0..12 {
            let (shift, scale) = match g {
                4 => (3.0, 1.0),
                9 => (0.0, 3.0),
                _ => (0.0, 1.0),
            };
            x.extend(base.iter().map(|v| shift + scale * v));
        }
        let sizes = [5; 12];
        let (xbar, s) = xbar_s(&x, &sizes);
        let sigma = pooled_within_sigma(&x, &sizes).unwrap();
        let sp = ((11.0 * 0.1 + 0.9) / 48.0f64).sqrt();
        assert!((sigma - sp / c4(49.0)).abs() < 1e-12);
        assert_eq!(violations(&xbar), vec![(4, 1)]);
        assert_eq!(violations(&s), vec![(9, 1)]);
        let sentence = stability_check(&[xbar.clone(), s.clone()]).sentence;
        assert!(sentence.contains(": 1 point beyond the control limits of the X̄ chart and 1 of the S chart (rule 1);"), "{sentence}");
        let p = &s.points[0];
        assert!((p.center - c4(5.0) * sigma).abs() < 1e-12 && p.lcl.is_none());
        assert!((p.ucl - (c4(5.0) + 3.0 * (1.0 - c4(5.0).powi(2)).sqrt()) * sigma).abs() < 1e-12);
        // UCL/σ̂ = B₆ = 1.964 at n = 5 (Montgomery, Appendix VI).
        assert!((p.ucl / sigma - 1.964).abs() < 5e-4);
        let q = &xbar.points[0];
        assert!((q.ucl - q.center - 3.0 * sigma / 5f64.sqrt()).abs() < 1e-12);
        // Subgroups of 6 have a positive S-chart LCL (B₅ = 0.029 at n = 6).
        let (_, s6) = xbar_s(&x[..60], &[6; 10]);
        assert!(s6.points.iter().all(|p| p.lcl.is_some_and(|l| (l / sigma_of(&x[..60], &[6; 10]) - 0.029).abs() < 1e-3)));
        // Invalid subgroups give empty charts, equal values zero-width limits.
        assert!(xbar_s(&x, &[5; 11]).0.points.is_empty());
        assert!(xbar_s(&x[..6], &[1, 5]).1.points.is_empty());
        let (flat, flat_s) = xbar_s(&[1.0; 10], &[5, 5]);
        assert!(flat.violations.is_empty() && flat_s.violations.is_empty() && flat.points[0].ucl == 1.0);
        assert!(individuals_moving_range(&[1.0]).0.points.is_empty());
        assert!(individuals_moving_range(&[1.0, f64::NAN]).1.points.is_empty());
    }

    fn sigma_of(values: &[f64], sizes: &[usize]) -> f64 {
        pooled_within_sigma(values, sizes).unwrap()
    }

    #[test]
    fn the_stability_sentence_counts_points_and_names_rules() {
        // Nine values below the centre (indices 0–8), then alternating ±0.8 with 8, −8, 8 at 15, 25,
        // 35: centre −0.025, MR̄ ≈ 2.38, limits ≈ ±6.3; one run of exactly 9 (completed at 8).
        let mut x = alternate(-1.0, -0.6, 9);
        let mut rest = alternate(0.8, -0.8, 31);
        (rest[6], rest[16], rest[26]) = (8.0, -8.0, 8.0);
        x.extend(rest);
        let (i, mr) = individuals_moving_range(&x);
        assert_eq!(violations(&i), vec![(8, 2), (15, 1), (25, 1), (35, 1)]);
        let check = stability_check(std::slice::from_ref(&i));
        assert_eq!(check.verdict, Verdict::Fail);
        assert_eq!(
            check.sentence,
            "The process was not stable: 3 points beyond the control limits (rule 1) and a run of 9 on one side (rule 2); the indices describe these parts, not what the process will make."
        );
        // With the MR chart too, its points beyond are named with it (the jumps of 8.8 at 15, 16, 35, 36).
        assert_eq!(violations(&mr), vec![(15, 1), (16, 1), (35, 1), (36, 1)]);
        let both = stability_check(&[i, mr]);
        assert!(
            both.sentence.contains("3 points beyond the control limits of the I chart and 4 of the MR chart (rule 1)"),
            "{}",
            both.sentence
        );
        let calm = individuals_moving_range(&alternate(0.5, -0.5, 30));
        let pass = stability_check(&[calm.0, calm.1]);
        assert_eq!(pass.verdict, Verdict::Pass);
        assert!(pass.sentence.starts_with("The process was stable: on the I and MR charts of 30 parts, no point"), "{}", pass.sentence);
        assert_eq!(stability_check(&[]).verdict, Verdict::Warn);
        // A longer run and two trends.
        let mut y = alternate(-1.0, -0.6, 12);
        y.extend(alternate(1.0, 0.6, 12));
        let s = stability_check(&[individuals_moving_range(&y).0]).sentence;
        assert!(s.contains("2 runs of 9 or more on one side, the longest 12 (rule 2)"), "{s}");
    }

    #[test]
    fn the_normality_check_fails_below_five_percent() {
        let ok = normality_check(&AndersonDarling { a2: 0.3, a2_adjusted: 0.31, p_value: 0.57 }, Fitted::Normal);
        assert_eq!((ok.kind.as_str(), ok.verdict), ("normality", Verdict::Pass));
        assert!(
            ok.sentence.contains("consistent with a normal distribution") && ok.sentence.contains("(Anderson–Darling A² = 0.30, p = 0.57)")
        );
        let bad = normality_check(&AndersonDarling { a2: 1.2, a2_adjusted: 1.25, p_value: 0.049 }, Fitted::HalfNormal);
        assert_eq!(bad.verdict, Verdict::Fail);
        assert!(
            bad.sentence.contains("do not follow a half-normal distribution") && bad.sentence.contains("p = 0.049"),
            "{}",
            bad.sentence
        );
        let edge = normality_check(&AndersonDarling { a2: 0.7, a2_adjusted: 0.7, p_value: 0.05 }, Fitted::Normal);
        assert_eq!(edge.verdict, Verdict::Pass);
    }

    /// Normal quantiles at plotting positions (i − ½)/n, a deterministic "perfectly normal" sample.
    fn normal_scores(n: usize, mean: f64, sd: f64) -> Vec<f64> {
        let d = statrs::distribution::Normal::new(0.0, 1.0).unwrap();
        use statrs::distribution::ContinuousCDF;
        // Interleaved so that the moving ranges are those of a shuffled sample, not of a sorted one.
        let mut v: Vec<f64> = (0..n).map(|i| mean + sd * d.inverse_cdf((i as f64 + 0.5) / n as f64)).collect();
        let mut out = Vec::with_capacity(n);
        let mut k = 0;
        while !v.is_empty() {
            k = (k + 7919) % v.len();
            out.push(v.remove(k));
        }
        out
    }

    #[test]
    fn only_a_shift_on_the_location_chart_fails_stability() {
        let chart = |name: &str, rules: &[u8]| Chart {
            name: name.into(),
            points: (0..20).map(|i| ChartPoint { index: i, value: 0.0, lcl: Some(-1.0), center: 0.0, ucl: 1.0 }).collect(),
            violations: rules.iter().map(|r| Violation { index: 5, rule: *r, text: String::new() }).collect(),
        };
        let verdict = |i: &[u8], mr: &[u8]| stability_check(&[chart("I", i), chart("MR", mr)]).verdict;
        assert_eq!(verdict(&[], &[]), Verdict::Pass);
        assert_eq!(verdict(&[1], &[]), Verdict::Fail);
        assert_eq!(verdict(&[2], &[]), Verdict::Fail);
        assert_eq!(verdict(&[3], &[]), Verdict::Warn);
        assert_eq!(verdict(&[], &[1]), Verdict::Warn);
        assert!(stability_check(&[chart("I", &[3]), chart("MR", &[1])]).sentence.starts_with("The process may not be stable"));
    }

    #[test]
    fn the_data_check_follows_the_cpk_interval() {
        let limits = || Limits { lsl: Some(6.0), usl: Some(14.0) };
        let verdict = |n: usize| {
            let f = normal_figures(&normal_scores(n, 10.0, 1.0), None, limits(), 0.95).unwrap();
            let c = data_check(&f);
            let cpk = f.cpk.unwrap();
            let rel = (cpk.interval.high - cpk.interval.low) / 2.0 / cpk.value;
            (c, rel)
        };
        let (c30, r30) = verdict(30);
        assert!(r30 > DATA_WARN && c30.verdict == Verdict::Fail, "{r30}");
        assert!(c30.sentence.contains("With 30 parts") && c30.sentence.contains("about 120 parts would halve"), "{}", c30.sentence);
        assert!(c30.sentence.contains("95 % interval"), "{}", c30.sentence);
        let (c125, r125) = verdict(125);
        assert!(r125 > DATA_PASS && r125 <= DATA_WARN && c125.verdict == Verdict::Warn, "{r125}");
        let (c2000, r2000) = verdict(2000);
        assert!(r2000 <= DATA_PASS && c2000.verdict == Verdict::Pass, "{r2000}");
        // Cpk ≤ 0: fail.
        let f = normal_figures(&normal_scores(50, 14.5, 1.0), None, limits(), 0.95).unwrap();
        assert_eq!(data_check(&f).verdict, Verdict::Fail);
    }

    #[test]
    fn trusted_for_says_what_the_checks_allow() {
        let check = |kind: &str, verdict| Check { kind: kind.to_string(), verdict, sentence: String::new() };
        let all = [check("normality", Verdict::Pass), check("stability", Verdict::Pass), check("data", Verdict::Pass)];
        assert!(trusted_for(&all).starts_with("The figures can be trusted to predict"));
        let unstable = [check("normality", Verdict::Pass), check("stability", Verdict::Fail), check("data", Verdict::Warn)];
        let s = trusted_for(&unstable);
        assert!(s.contains("only the parts measured") && s.contains("lower end of the Cpk interval"), "{s}");
        let skewed = [check("normality", Verdict::Fail), check("stability", Verdict::Pass), check("data", Verdict::Pass)];
        let s = trusted_for(&skewed);
        assert!(s.starts_with("The figures predict") && s.contains("ppm") && s.ends_with('.') && !s.contains("lower end"), "{s}");
        assert!(trusted_for(&[]).contains("not shown"));
    }
}
