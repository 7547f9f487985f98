#!/usr/bin/python3
"""Small statistics helpers for comparing forage runs (scripts/reproduce-paper).

The paper compares MPFA with CPFA by two-sample t-tests on per-trial foraging
rates and fits rate against log2(robots) or log2(targets). The statistics are
computed here in plain Python/numpy so that every number can be checked by
hand; only the tail probability of Student's t distribution comes from scipy.

Degenerate input (documented choice, the same for both t-tests):
  * a sample with fewer than two values: t, df and p are nan;
  * both samples with zero variance: the difference of means is known exactly,
    so equal means give t = 0, p = 1 and different means give t = +-inf, p = 0
    (scipy.stats.ttest_ind returns nan for both). Welch's df is 0/0 there and is
    reported as nan; Student's df is n_a + n_b - 2 as usual.
NaN values in the input are not removed: they propagate into the result.
"""

import math

import numpy as np
from scipy import stats

__all__ = ["welch_t_test", "student_t_test", "loglinear_regression", "percent_improvement"]

NAN = float("nan")


def _sample(values):
    a = np.asarray(values, dtype=float).ravel()
    n = a.size
    mean = float(a.mean()) if n else NAN
    var = float(a.var(ddof=1)) if n >= 2 else NAN  # unbiased sample variance
    return n, mean, var


def _two_sided_p(t, df):
    return float(2.0 * stats.t.sf(abs(t), df))


def _t_test(a, b, pooled):
    n_a, mean_a, var_a = _sample(a)
    n_b, mean_b, var_b = _sample(b)
    out = dict(t=NAN, df=NAN, p=NAN, mean_a=mean_a, mean_b=mean_b, n_a=n_a, n_b=n_b,
               sd_a=math.sqrt(var_a) if var_a == var_a else NAN,
               sd_b=math.sqrt(var_b) if var_b == var_b else NAN)
    if n_a < 2 or n_b < 2:
        return out
    diff = mean_a - mean_b
    if pooled:
        df = n_a + n_b - 2.0
        sp2 = ((n_a - 1) * var_a + (n_b - 1) * var_b) / df
        se2 = sp2 * (1.0 / n_a + 1.0 / n_b)
    else:
        va, vb = var_a / n_a, var_b / n_b
        se2 = va + vb
        # Welch-Satterthwaite; 0/0 when both variances are zero.
        den = va * va / (n_a - 1) + vb * vb / (n_b - 1)
        df = se2 * se2 / den if den > 0 else NAN
    out["df"] = df
    if se2 == 0:  # both samples constant (see the module docstring)
        out["t"] = 0.0 if diff == 0 else math.copysign(math.inf, diff)
        out["p"] = 1.0 if diff == 0 else 0.0
        return out
    t = diff / math.sqrt(se2)
    out["t"] = t
    out["p"] = _two_sided_p(t, df)
    return out


def welch_t_test(a, b):
    """Welch's unequal-variance two-sample t-test, two-sided.

    Returns dict(t, df, p, mean_a, mean_b, n_a, n_b, sd_a, sd_b); t > 0 when
    mean(a) > mean(b); df is the Welch-Satterthwaite value (not an integer).
    """
    return _t_test(a, b, pooled=False)


def student_t_test(a, b):
    """Student's pooled-variance two-sample t-test, two-sided (df = n_a + n_b - 2).

    Returns the same keys as welch_t_test.
    """
    return _t_test(a, b, pooled=True)


def loglinear_regression(x, y, base=2):
    """Ordinary least squares of y on log_base(x).

    Returns dict(slope, intercept, r2, p, n, se, t): y ~ intercept + slope *
    log_base(x); se is the slope's standard error, t = slope / se and p its
    two-sided p-value with n - 2 degrees of freedom. n < 3 gives se, t, p = nan
    (slope and intercept are still fitted when n = 2). An exact line gives
    t = +-inf, p = 0. All x equal: slope nan. All y equal: slope 0, r2 and p nan.
    Raises ValueError for x <= 0, an invalid base or x and y of different lengths.
    """
    xs = np.asarray(x, dtype=float).ravel()
    ys = np.asarray(y, dtype=float).ravel()
    if xs.size != ys.size:
        raise ValueError(f"x has {xs.size} values, y has {ys.size}")
    if np.any(xs <= 0):
        raise ValueError("x must be positive for a log scale")
    if not (base > 0 and base != 1):
        raise ValueError(f"invalid log base {base}")
    n = int(xs.size)
    out = dict(slope=NAN, intercept=NAN, r2=NAN, p=NAN, n=n, se=NAN, t=NAN)
    if n < 2:
        return out
    lx = np.log(xs) / math.log(base)
    mx, my = float(lx.mean()), float(ys.mean())
    dx, dy = lx - mx, ys - my
    sxx, sxy, syy = float(dx @ dx), float(dx @ dy), float(dy @ dy)
    if sxx == 0:
        return out
    slope = sxy / sxx
    out["slope"], out["intercept"] = slope, my - slope * mx
    residuals = dy - slope * dx
    sse = float(residuals @ residuals)
    if syy > 0:
        out["r2"] = 1.0 - sse / syy
    if n < 3 or syy == 0:
        return out
    se = math.sqrt(sse / (n - 2) / sxx)
    out["se"] = se
    if se == 0:
        out["t"], out["p"] = math.copysign(math.inf, slope), 0.0
        return out
    out["t"] = slope / se
    out["p"] = _two_sided_p(out["t"], n - 2)
    return out


def percent_improvement(mpfa, cpfa):
    """100 * (mpfa - cpfa) / cpfa: how much better MPFA is, in percent (nan when cpfa = 0)."""
    if cpfa == 0:
        return NAN
    return 100.0 * (mpfa - cpfa) / cpfa
