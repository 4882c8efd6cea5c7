"""The suite's statistics of a time series, in Python: a mirror of
suite/analysis/statistics.cpp, line for line.

The rules `shearbench rheology` applies to a series (reference/PHYSICS.md
section 10): the MSER-5 steady-state cut (steady_state_start), the mean with
its blocking standard error at the Lee-Kent-Towler block length (estimate_mean)
and the integrated autocorrelation time with Sokal's window
(integrated_autocorrelation_time). lammps_observables applies them to both
engines' stress series. The port is checked against the C++ by
tests/scripts/lammps_observables_test.py (the ctest
Scripts.LammpsObservablesFindsAKnownOffsetWithTheSuitesStatistics): on a small
rheology point's stress series it must give that point's summary.json. A change to
statistics.cpp must be made here too, or the test fails.
"""

import math

MSER_BATCH = 5


def _check_samples(series, minimum, what):
    if len(series) < minimum:
        raise ValueError(f"{what} needs at least {minimum} samples; the series has {len(series)}")
    for k, v in enumerate(series):
        if not math.isfinite(v):
            raise ValueError(f"{what}: sample {k} of the series is {v}")


def _mean(values):
    return sum(values) / len(values)


def _unbiased_variance(values, mean):
    return sum((v - mean) * (v - mean) for v in values) / (len(values) - 1)


def integrated_autocorrelation_time(series, window_factor=5.0):
    """tau = 1/2 + sum_{t=1}^{M} rho(t), Sokal's window: the smallest M >= window_factor tau(M)."""
    _check_samples(series, 2, "the autocorrelation time")
    n = len(series)
    mean = _mean(series)
    d = [v - mean for v in series]
    c0 = sum(x * x for x in d) / n
    if c0 == 0.0:
        return 0.5
    tau = 0.5
    for lag in range(1, n):
        tau += sum(d[k] * d[k + lag] for k in range(n - lag)) / n / c0
        if lag >= window_factor * tau:
            break
    return tau


def estimate_mean(series):
    """Mean, blocking scan (1, 2, 4, ... while >= 4 blocks), the smallest block length B
    with B^3 > 2 n (SE(B)/SE(1))^4, and the autocorrelation time."""
    _check_samples(series, 8, "a mean with a standard error")
    n = len(series)
    e = {"samples": n, "mean": _mean(series)}
    e["variance"] = _unbiased_variance(series, e["mean"])
    levels, blocks, length = [], list(series), 1
    while len(blocks) >= 4:
        m = _mean(blocks)
        levels.append((length, len(blocks), math.sqrt(_unbiased_variance(blocks, m) / len(blocks))))
        blocks = [0.5 * (blocks[2 * k] + blocks[2 * k + 1]) for k in range(len(blocks) // 2)]
        length *= 2
    first = levels[0][2]
    converged, block_length, standard_error, largest = False, 0, 0.0, 0.0
    for b, _, se in levels:
        largest = max(largest, se)
        if converged or first == 0.0:
            continue
        ratio = se / first
        if b * b * b > 2.0 * n * ratio ** 4:
            converged, block_length, standard_error = True, b, se
    if first == 0.0:
        converged, block_length = True, 1
    elif not converged:
        standard_error = largest
    e.update(standard_error=standard_error, block_length=block_length, converged=converged,
             autocorrelation_time=integrated_autocorrelation_time(series))
    return e


def steady_state_start(series, batch=MSER_BATCH):
    """MSER: the truncation (a multiple of batch, at most half the batches) minimising
    sum (y - mean)^2 / (n - d)^2 over the remaining batch means y."""
    if batch == 0:
        raise ValueError("the MSER batch length is 0; it must be at least 1")
    _check_samples(series, 4 * batch, "the steady-state cut (MSER)")
    batches = len(series) // batch
    means = [_mean(series[b * batch:(b + 1) * batch]) for b in range(batches)]
    total, squares = [0.0] * (batches + 1), [0.0] * (batches + 1)
    for b in range(batches - 1, -1, -1):
        total[b] = total[b + 1] + means[b]
        squares[b] = squares[b + 1] + means[b] * means[b]
    best, best_value = 0, math.inf
    for d in range(batches // 2 + 1):
        kept = batches - d
        value = max(0.0, squares[d] - total[d] * total[d] / kept) / (kept * kept)
        if value < best_value:
            best, best_value = d, value
    return best * batch
