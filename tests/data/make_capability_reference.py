"""Reference values for tolplan's process-capability statistics (src/capability/), computed here
with SciPy and statsmodels, written again from the formulas (not by calling tolplan).

Run: python3 tests/data/make_capability_reference.py > tests/data/capability_reference.json
(needs numpy, scipy, statsmodels: python3 -m pip install scipy statsmodels). The data are drawn with
numpy's seeded default_rng (PCG64), so the file can be re-made anywhere with the same numpy.

What is independent of the Rust code:
* the normal quantiles, χ² quantiles, Φ and ln Γ are SciPy's;
* the Anderson–Darling A² and p-value of the normal are statsmodels' `normal_ad`, which returns
  A² unadjusted (A² = −n − Σ(2i − 1)/n·[ln z₍ᵢ₎ + ln(1 − z₍ₙ₊₁₋ᵢ₎)], z = Φ((x − x̄)/s), s with
  ddof = 1) and the p-value of D'Agostino & Stephens' piecewise formula evaluated at
  A*² = A²(1 + 0.75/n + 2.25/n²); A*² is computed here from that A²;
* the lag-1 covariance of adjacent moving ranges, Cov(|x₂ − x₁|, |x₃ − x₂|)/σ², is integrated
  numerically over the bivariate normal (scipy.integrate.dblquad), not taken from the closed form;
* the run rules (Nelson 1984, tests 1–3) are implemented again below.
"""
import json
import math

import numpy as np
import scipy
import statsmodels
from scipy import integrate, special, stats
from statsmodels.stats.diagnostic import normal_ad

CONFIDENCE = 0.95
Z = stats.norm.ppf(1.0 - (1.0 - CONFIDENCE) / 2.0)


def c4(n):
    return math.sqrt(2.0 / (n - 1.0)) * math.exp(special.gammaln(n / 2.0) - special.gammaln((n - 1.0) / 2.0))


D2 = 2.0 / math.sqrt(math.pi)  # E|x2 - x1| / sigma
D3 = math.sqrt(2.0 - 4.0 / math.pi)
D4 = 1.0 + 3.0 * D3 / D2


def lag1_covariance():
    """Cov(|D1|, |D2|) for D = (x2 - x1, x3 - x2), x i.i.d. N(0, 1): covariance matrix [[2, -1], [-1, 2]]."""
    mvn = stats.multivariate_normal(mean=[0.0, 0.0], cov=[[2.0, -1.0], [-1.0, 2.0]])
    # E|D1 D2| = 4 * integral over the quadrants; by symmetry, 2 * (first + second quadrant) integrals.
    lim = 12.0
    f = lambda y, x: abs(x * y) * mvn.pdf([x, y])
    q1, _ = integrate.dblquad(f, 0.0, lim, 0.0, lim, epsabs=1e-12, epsrel=1e-12)
    q2, _ = integrate.dblquad(f, -lim, 0.0, 0.0, lim, epsabs=1e-12, epsrel=1e-12)
    return 2.0 * (q1 + q2) - D2 ** 2


COV1 = lag1_covariance()
VAR1 = 2.0 - 4.0 / math.pi


def moving_range_df(n):
    m = n - 1.0
    var_mrbar = (m * VAR1 + 2.0 * (m - 1.0) * COV1) / (m * m)
    cv2 = var_mrbar / D2 ** 2
    return 1.0 / (2.0 * cv2)


def chi2_interval(index, df, unbiased):
    """index * k * sqrt(chi2_q(df)/df), k = 1/c4(df+1) for an unbiased sigma estimate."""
    k = 1.0 / c4(df + 1.0) if unbiased else 1.0
    a = 1.0 - CONFIDENCE
    return [index * k * math.sqrt(stats.chi2.ppf(a / 2.0, df) / df), index * k * math.sqrt(stats.chi2.ppf(1.0 - a / 2.0, df) / df)]


def bissell(index, n, df):
    se = math.sqrt(1.0 / (9.0 * n) + index ** 2 / (2.0 * df))
    return [index - Z * se, index + Z * se]


def ppm(mean, sigma, n, df, lsl, usl):
    """1e6 (Phi(a) + Phi(b)), a = (LSL - mean)/sigma, b = (mean - USL)/sigma; interval by the delta
    method on g = Phi^-1(P): Var P = (phi(b) - phi(a))^2/n + (a phi(a) + b phi(b))^2/(2 df)."""
    a = (lsl - mean) / sigma if lsl is not None else None
    b = (mean - usl) / sigma if usl is not None else None
    tails = [t for t in (a, b) if t is not None]
    p = sum(stats.norm.cdf(t) for t in tails)
    g = stats.norm.ppf(p)
    pa = stats.norm.pdf(a) if a is not None else 0.0
    pb = stats.norm.pdf(b) if b is not None else 0.0
    dmu = pb - pa
    dsig = (a * pa if a is not None else 0.0) + (b * pb if b is not None else 0.0)
    se_g = math.sqrt(dmu ** 2 / n + dsig ** 2 / (2.0 * df)) / stats.norm.pdf(g)
    return {"value": 1e6 * p, "interval": [1e6 * stats.norm.cdf(g - Z * se_g), 1e6 * stats.norm.cdf(g + Z * se_g)]}


def indices(mean, sigma, n, df, unbiased, lsl, usl):
    out = {}
    if lsl is not None and usl is not None:
        cp = (usl - lsl) / (6.0 * sigma)
        out["spread"] = {"value": cp, "interval": chi2_interval(cp, df, unbiased)}
    else:
        out["spread"] = None
    sides = []
    if usl is not None:
        cpu = (usl - mean) / (3.0 * sigma)
        out["upper"] = {"value": cpu, "interval": bissell(cpu, n, df)}
        sides.append(cpu)
    else:
        out["upper"] = None
    if lsl is not None:
        cpl = (mean - lsl) / (3.0 * sigma)
        out["lower"] = {"value": cpl, "interval": bissell(cpl, n, df)}
        sides.append(cpl)
    else:
        out["lower"] = None
    k = min(sides)
    out["minimum"] = {"value": k, "interval": bissell(k, n, df)}
    return out


def rules(values, center, lcl, ucl, which):
    """Nelson's tests: 1 beyond the limits; 2 nine in a row on one side (a point on the centre ends
    the run); 3 six in a row strictly rising or falling. Each at the point that completes it."""
    out = []
    side, run, rises, falls = 0, 0, 0, 0
    for i, v in enumerate(values):
        lo = lcl[i] if lcl is not None else None
        if 1 in which and (v > ucl[i] or (lo is not None and v < lo)):
            out.append([i, 1])
        s = 1 if v > center[i] else (-1 if v < center[i] else 0)
        run = run + 1 if (s != 0 and s == side) else (1 if s != 0 else 0)
        side = s
        if 2 in which and run >= 9:
            out.append([i, 2])
        if i > 0:
            rises = rises + 1 if v > values[i - 1] else 0
            falls = falls + 1 if v < values[i - 1] else 0
        if 3 in which and (rises >= 5 or falls >= 5):
            out.append([i, 3])
    return out


def i_mr_charts(x):
    n = len(x)
    mean = float(np.mean(x))
    mr = np.abs(np.diff(x))
    mrbar = float(np.mean(mr))
    sigma = mrbar / D2
    lcl, ucl = mean - 3 * sigma, mean + 3 * sigma
    i_viol = rules(list(x), [mean] * n, [lcl] * n, [ucl] * n, {1, 2, 3})
    # MR point k is at index k + 1 (the later value of the pair).
    mr_viol = [[i + 1, r] for i, r in rules(list(mr), [mrbar] * (n - 1), None, [D4 * mrbar] * (n - 1), {1})]
    return {"i": {"center": mean, "lcl": lcl, "ucl": ucl, "violations": i_viol},
            "mr": {"center": mrbar, "ucl": D4 * mrbar, "violations": mr_viol}}


def xbar_s_charts(x, sizes, sigma):
    groups = np.split(x, np.cumsum(sizes)[:-1])
    grand = float(np.mean(x))
    means = [float(np.mean(g)) for g in groups]
    sds = [float(np.std(g, ddof=1)) for g in groups]
    half = [3 * sigma / math.sqrt(len(g)) for g in groups]
    k = len(groups)
    xv = rules(means, [grand] * k, [grand - h for h in half], [grand + h for h in half], {1, 2, 3})
    cs = [c4(len(g)) * sigma for g in groups]
    sp = [3 * sigma * math.sqrt(1 - c4(len(g)) ** 2) for g in groups]
    slcl = [c - s if c - s > 0 else None for c, s in zip(cs, sp)]
    sv = rules(sds, cs, None if all(l is None for l in slcl) else slcl, [c + s for c, s in zip(cs, sp)], {1})
    return {"xbar": {"center": grand, "lcl": grand - half[0], "ucl": grand + half[0], "violations": xv},
            "s": {"center": cs[0], "lcl": slcl[0], "ucl": cs[0] + sp[0], "violations": sv}}


def normal_case(name, x, sizes, lsl, usl):
    x = np.asarray(x, dtype=float)
    n = len(x)
    mean = float(np.mean(x))
    s = float(np.std(x, ddof=1))
    if sizes is None:
        sigma_w = float(np.mean(np.abs(np.diff(x)))) / D2
        df_w = moving_range_df(n)
        method = "moving_range"
    else:
        groups = np.split(x, np.cumsum(sizes)[:-1])
        ss = sum(float(np.sum((g - np.mean(g)) ** 2)) for g in groups)
        df_w = float(sum(len(g) - 1 for g in groups))
        sigma_w = math.sqrt(ss / df_w) / c4(df_w + 1.0)
        method = "pooled"
    within = indices(mean, sigma_w, n, df_w, True, lsl, usl)
    overall = indices(mean, s, n, n - 1.0, False, lsl, usl)
    a2, p = normal_ad(x)
    a2 = float(a2)
    case = {
        "name": name,
        "data": [float(v) for v in x],
        "subgroup_sizes": sizes,
        "limits": {"lsl": lsl, "usl": usl},
        "confidence": CONFIDENCE,
        "n": n,
        "mean": mean,
        "sigma_within": sigma_w,
        "within_method": method,
        "within_df": df_w,
        "sigma_overall": s,
        "overall_df": n - 1.0,
        "cp": within["spread"],
        "cpu": within["upper"],
        "cpl": within["lower"],
        "cpk": within["minimum"],
        "pp": overall["spread"],
        "ppk": overall["minimum"],
        "ppm_within": ppm(mean, sigma_w, n, df_w, lsl, usl),
        "ppm_overall": ppm(mean, s, n, n - 1.0, lsl, usl),
        "anderson_darling": {"a2": a2, "a2_adjusted": a2 * (1.0 + 0.75 / n + 2.25 / n ** 2), "p_value": float(p)},
    }
    if sizes is None:
        case["charts"] = i_mr_charts(x)
    else:
        case["charts"] = xbar_s_charts(x, sizes, sigma_w)
    return case


def half_normal_case(name, r, usl):
    r = np.asarray(r, dtype=float)
    n = len(r)
    sigma = math.sqrt(float(np.mean(r ** 2)))
    cpu = usl / (3.0 * sigma)
    cpu_int = chi2_interval(cpu, float(n), False)
    ppm_of = lambda k: 2e6 * stats.norm.cdf(-3.0 * k)
    # A^2 against the fitted half-normal, from SciPy's halfnorm log-cdf and log-sf.
    y = np.sort(r)
    i = np.arange(1, n + 1)
    lf = stats.halfnorm.logcdf(y, scale=sigma)
    ls = stats.halfnorm.logsf(y, scale=sigma)
    a2 = float(-n - np.sum((2 * i - 1) / n * (lf + ls[::-1])))
    return {
        "name": name,
        "magnitudes": [float(v) for v in r],
        "usl": usl,
        "confidence": CONFIDENCE,
        "n": n,
        "mean": float(np.mean(r)),
        "sigma": sigma,
        "df": float(n),
        "cpu": {"value": cpu, "interval": cpu_int},
        "ppm": {"value": ppm_of(cpu), "interval": [ppm_of(cpu_int[1]), ppm_of(cpu_int[0])]},
        "anderson_darling_a2": a2,
    }


def datasets():
    cases = []
    rng = np.random.default_rng(20240611)
    cases.append(normal_case("centred_normal_50", rng.normal(10.0, 1.0, 50), None, 6.0, 14.0))
    rng = np.random.default_rng(20240612)
    # 20 subgroups of 5, off-centre, with a little between-subgroup variation (σ_b = 0.15).
    between = np.repeat(rng.normal(0.0, 0.15, 20), 5)
    cases.append(normal_case("off_centre_subgroups_100", 10.8 + between + rng.normal(0.0, 0.5, 100), [5] * 20, 9.0, 12.5))
    rng = np.random.default_rng(20240613)
    cases.append(normal_case("lognormal_60_upper_only", 1.0 + 2.0 * np.exp(rng.normal(0.0, 0.5, 60)), None, None, 9.0))
    rng = np.random.default_rng(20240614)
    shift = np.concatenate([np.zeros(40), np.full(40, 1.5)])
    cases.append(normal_case("mean_shift_80", 10.0 + shift + rng.normal(0.0, 1.0, 80), None, 6.0, 15.0))
    rng = np.random.default_rng(20240615)
    half = half_normal_case("runout_40", np.abs(rng.normal(0.0, 0.03, 40)), 0.1)
    return cases, half


cases, half = datasets()
out = {
    "provenance": (
        f"python3 tests/data/make_capability_reference.py > tests/data/capability_reference.json; "
        f"numpy {np.__version__}, scipy {scipy.__version__}, statsmodels {statsmodels.__version__} "
        f"(normal_ad returns the unadjusted A^2 and the D'Agostino-Stephens p of A*^2)"
    ),
    "constants": {"d2": D2, "d3": D3, "d4": D4, "c4": {str(n): c4(n) for n in [2, 3, 5, 10, 25, 100]},
                  "moving_range_lag1_covariance": COV1,
                  "moving_range_df": {str(n): moving_range_df(n) for n in [2, 3, 10, 50, 1000]}},
    "normal": cases,
    "half_normal": half,
}
print(json.dumps(out, indent=1))
