//! Piecewise-linear interpolation in a sorted table.

/// Linear interpolation in a sorted table, constant outside its range.
///
/// `xs` is strictly increasing and as long as `ys` (a validated design's tables are); an empty
/// table has no value and gives NaN rather than a panic.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len().min(ys.len());
    if n == 0 {
        return f64::NAN;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs[..n].partition_point(|&v| v <= x) - 1;
    let w = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + w * (ys[i + 1] - ys[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_inside_and_holds_outside() {
        let (xs, ys) = ([0.0, 1.0, 3.0], [2.0, 4.0, 0.0]);
        assert_eq!(interpolate(&xs, &ys, 0.5), 3.0);
        assert_eq!(interpolate(&xs, &ys, 2.0), 2.0);
        assert_eq!(interpolate(&xs, &ys, -1.0), 2.0);
        assert_eq!(interpolate(&xs, &ys, 7.0), 0.0);
        assert_eq!(interpolate(&xs, &ys, 1.0), 4.0);
        assert!(interpolate(&[], &[], 1.0).is_nan());
    }
}
