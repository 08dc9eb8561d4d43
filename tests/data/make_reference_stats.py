"""Reference values for tolplan's statistics, computed with SciPy (an independent implementation).

Run: python3 tests/data/make_reference_stats.py > tests/data/reference_stats.json
The data are deterministic (no random generator), so the file can be re-made anywhere.
"""
import json
import math

import numpy as np
import scipy
from scipy import stats


def dataset(n, kind):
    i = np.arange(1, n + 1)
    if kind == "near_normal":
        # Normal quantiles at plotting positions, perturbed deterministically.
        return stats.norm.ppf((i - 0.375) / (n + 0.25)) * 100.0 + 13700.0 + 3.0 * np.sin(7.0 * i)
    if kind == "mild":
        q = stats.norm.ppf((i - 0.375) / (n + 0.25))
        return q * 100.0 + 4.0 * (q * q - 1.0) + 20.0 * np.sin(5.0 * i)
    if kind == "skewed":
        return np.exp(stats.norm.ppf((i - 0.5) / n) * 0.5) * 50.0
    if kind == "drift":
        return stats.norm.ppf(((i * 7919) % n + 0.5) / n) * 60.0 - 5.0 + 2.0 * np.cos(3.0 * i)
    raise ValueError(kind)


cases = []
for n, kind in [(50, "near_normal"), (1000, "near_normal"), (1000, "mild"), (200, "mild"), (1000, "skewed"), (1000, "drift"), (4000, "skewed")]:
    x = dataset(n, kind)
    w, p = stats.shapiro(x)
    cases.append({
        "name": f"{kind}_{n}",
        "data": [float(v) for v in x],
        "shapiro_w": float(w),
        "shapiro_p": float(p),
        "skewness_adjusted": float(stats.skew(x, bias=False)),
        "excess_kurtosis_adjusted": float(stats.kurtosis(x, bias=False)),
    })

x = dataset(1000, "near_normal")
y = dataset(1000, "drift")
r, rp = stats.pearsonr(x, y)

quantiles = []
for dof in [2, 10, 30, 999, 9999, 99999, 999999]:
    quantiles.append({"dof": dof, "t_0975": float(stats.t.ppf(0.975, dof)),
                      "chi2_0025": float(stats.chi2.ppf(0.025, dof)), "chi2_0975": float(stats.chi2.ppf(0.975, dof))})



def bonett(x, z=stats.norm.ppf(0.975)):
    """Bonett (2006): the interval of a standard deviation, written here from the paper's formula
    with SciPy's trimmed mean, independently of tolplan's code."""
    n = len(x)
    m = stats.trim_mean(x, 1.0 / (2.0 * math.sqrt(n - 4)))
    g4 = n * np.sum((x - m) ** 4) / np.sum((x - np.mean(x)) ** 2) ** 2
    c = n / (n - z)
    se = c * math.sqrt((g4 - (n - 3) / n) / (n - 1))
    s2 = np.var(x, ddof=1)
    return [math.sqrt(math.exp(math.log(c * s2) - z * se)), math.sqrt(math.exp(math.log(c * s2) + z * se))]


sd_intervals = [{"name": c["name"], "bonett_sd_ci95": bonett(np.array(c["data"]))} for c in cases]

print(json.dumps({
    "provenance": f"scipy {scipy.__version__}, numpy {np.__version__}: tests/data/make_reference_stats.py",
    "normality": cases,
    "pearson": {"x": "near_normal_1000", "y": "drift_1000", "r": float(r), "p": float(rp)},
    "quantiles": quantiles,
    "chi2_2_095": float(stats.chi2.ppf(0.95, 2)),
    "sd_intervals": sd_intervals,
}, indent=1))
