"""95 % intervals for the study's claims: a bootstrap over training seeds and trials.

Each trial of the study carries the policy it ran (`policy`, one per training seed). A
bootstrap replicate draws the policies of each model with replacement, then, for each
drawn policy and target speed, its trials with replacement, and computes the claim from
the replicate. The 2.5 and 97.5 percentiles of the replicates are the interval. With one
policy per model the interval covers trial-to-trial spread only, and says so.

Verdict against the study's direction (its claim lies on one side of "no difference"):
"agrees" when the whole interval lies on the study's side, "disagrees" when it lies on the
other side, "not resolved" when it spans no difference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SPINE, RIGID = "active", "rigid"


@dataclass(frozen=True)
class Claim:
    """One of the study's headline claims: its value, and the value of "no difference"."""

    name: str
    study: float | None  # None: the study makes no claim (the verdict says which side)
    null: float
    unit: str
    text: str


CLAIMS = (
    Claim("cot_ratio_rigid_to_spine", 2.0, 1.0, "", "rigid CoT / spine CoT"),
    Claim("stride_gain_at_1.5_percent", 200.0, 0.0, "%", "stride length with spine at 1.5 m/s"),
    Claim("peak_torque_change_percent", -30.0, 0.0, "%", "peak leg torque with spine"),
    Claim("top_speed_gain_mps", 0.3, 0.0, "m/s",
          "top speed, spine minus rigid (2.1 vs 1.8; per training seed, then the mean)"),
    Claim("rms_torque_change_percent", -30.0, 0.0, "%",
          "RMS leg torque with spine (stands in for the peak, which the 7 N m limit clips)"),
)


def _groups(entry: dict) -> dict[str, list[dict]]:
    """Trials of one (model, speed) by the policy that ran them."""
    out: dict[str, list[dict]] = {}
    for trial in entry["trials"]:
        out.setdefault(str(trial.get("policy", entry.get("controller", ""))), []).append(trial)
    return out


def mean_standing(trials: list[dict], key: str) -> float:
    """Mean of `key` over the trials that did not fall (nan if all fell)."""
    values = [t[key] for t in trials if not t.get("fell") and t.get(key) is not None]
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else np.nan


def resample(results: dict, rng: np.random.Generator) -> dict:
    """One bootstrap replicate of {model: {speed: [trials]}}: policies, then trials.

    The k-th draw's trials are copies whose `policy` is "<policy>#<k>", so a policy drawn
    twice counts as two (what the per-policy top speed needs)."""
    out: dict = {}
    for model, by_speed in results.items():
        policies = sorted({p for entry in by_speed.values() for p in _groups(entry)})
        drawn = rng.choice(policies, size=len(policies), replace=True)
        out[model] = {}
        for speed, entry in by_speed.items():
            groups, trials = _groups(entry), []
            for k, policy in enumerate(drawn):
                pool = groups.get(policy, [])
                if pool:
                    trials += [{**pool[i], "policy": f"{policy}#{k}"}
                               for i in rng.integers(0, len(pool), len(pool))]
            out[model][speed] = trials
    return out


def claims_of(sample: dict, limit_nm: float | None = None) -> dict[str, float]:
    """Each claim's value in a {model: {speed: [trials]}} sample (nan where undefined).

    The peak-torque claim is nan where either model's peak sits at the torque limit
    (`limit_nm`): a clipped peak cannot show a change."""
    speeds = sorted(set(sample.get(SPINE, {})) & set(sample.get(RIGID, {})), key=float)

    def both(key: str) -> list[tuple[float, float]]:
        return [(mean_standing(sample[SPINE][v], key), mean_standing(sample[RIGID][v], key))
                for v in speeds]

    cot = [r / s for s, r in both("cot")]
    peaks = both("peak_leg_torque_nm")
    clipped = limit_nm is not None and any(max(p) >= limit_nm - 1e-6 for p in peaks)
    out = {"cot_ratio_rigid_to_spine": float(np.nanmean(cot)) if cot else np.nan,
           "peak_torque_change_percent": np.nan if clipped or not peaks else float(
               np.nanmean([100.0 * (s / r - 1.0) for s, r in peaks]))}
    key = next((v for v in speeds if abs(float(v) - 1.5) < 1e-9), None)
    out["stride_gain_at_1.5_percent"] = np.nan if key is None else 100.0 * (
        mean_standing(sample[SPINE][key], "stride_length_m")
        / mean_standing(sample[RIGID][key], "stride_length_m") - 1.0)
    out["top_speed_gain_mps"] = top_speed(sample[SPINE]) - top_speed(sample[RIGID])
    rms = both("rms_leg_torque_nm")
    out["rms_torque_change_percent"] = float(np.nanmean(
        [100.0 * (s / r - 1.0) for s, r in rms])) if rms else np.nan
    return out


def top_speed(by_speed: dict) -> float:
    """Top speed of a model: the mean over its policies (training seeds) of each policy's
    own top speed, the study's protocol applied per policy: its fastest mean speed over the
    target speeds at which none of its trials fell. Policies with no such speed are left
    out; nan if none has one, and from a single target speed (no top speed to find).
    (Pooled over the seeds, top_speed_pooled, one fall of any seed removes a speed, so
    the figure would vanish as seeds are added.)"""
    if len(by_speed) < 2:
        return np.nan
    per_policy: dict[str, list[float]] = {}
    for trials in by_speed.values():
        for policy, runs in _groups({"trials": trials}).items():
            clean = per_policy.setdefault(policy, [])
            if not any(t.get("fell") for t in runs):
                clean.append(mean_standing(runs, "mean_speed_mps"))
    tops = [max(v) for v in per_policy.values() if v]
    return float(np.mean(tops)) if tops else np.nan


def top_speed_pooled(by_speed: dict) -> float:
    """Fastest mean speed over the target speeds at which no trial of any policy fell
    (nan from a single target speed)."""
    if len(by_speed) < 2:
        return np.nan
    clean = [mean_standing(trials, "mean_speed_mps") for trials in by_speed.values()
             if trials and not any(t.get("fell") for t in trials)]
    return float(max(clean)) if clean else np.nan


def verdict(low: float, high: float, claim: Claim) -> str:
    """'agrees', 'disagrees' or 'not resolved' (see the module docstring); for a quantity
    the study makes no claim on, 'spine higher', 'spine lower' or 'not resolved'."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return "not measurable"
    if claim.study is None:
        if low > claim.null:
            return "spine higher"
        return "spine lower" if high < claim.null else "not resolved"
    side = np.sign(claim.study - claim.null)
    if side * (low - claim.null) > 0 and side * (high - claim.null) > 0:
        return "agrees"
    if side * (low - claim.null) < 0 and side * (high - claim.null) < 0:
        return "disagrees"
    return "not resolved"


def bootstrap_claims(results: dict, statistic, claims, replicates: int = 2000,
                     seed: int = 0) -> dict[str, dict]:
    """{claim: {value, low, high, study, unit, claim, verdict, policies, replicates}} of
    `statistic` ({model: {speed: [trials]}} -> {claim name: value}) over the bootstrap;
    no interval where over a tenth of the replicates leave a claim undefined."""
    point = statistic({m: {v: e["trials"] for v, e in bs.items()} for m, bs in results.items()})
    rng = np.random.default_rng(seed)
    draws = [statistic(resample(results, rng)) for _ in range(replicates)]
    policies = {m: len({p for e in bs.values() for p in _groups(e)}) for m, bs in results.items()}
    out = {}
    for claim in claims:
        values = np.array([d[claim.name] for d in draws], dtype=float)
        finite = values[np.isfinite(values)]
        low, high = (np.percentile(finite, [2.5, 97.5]) if finite.size >= 0.9 * replicates
                     else (np.nan, np.nan))
        out[claim.name] = {"value": point[claim.name], "low": float(low), "high": float(high),
                           "study": claim.study, "unit": claim.unit, "claim": claim.text,
                           "verdict": verdict(low, high, claim), "policies": policies,
                           "replicates": replicates}
    return out


def intervals(results: dict, replicates: int = 2000, seed: int = 0,
              limit_nm: float | None = None) -> dict[str, dict]:
    """The study's CLAIMS with their intervals and verdicts (see bootstrap_claims)."""
    return bootstrap_claims(results, lambda sample: claims_of(sample, limit_nm), CLAIMS,
                            replicates, seed)


def _poisson_cdf(k: int, mean: float) -> float:
    """P(X <= k) for X ~ Poisson(mean)."""
    term = total = math.exp(-mean)
    for i in range(1, k + 1):
        term *= mean / i
        total += term
    return min(total, 1.0)


def poisson_interval(count: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Garwood) interval of a Poisson mean from `count` events: the means under
    which seeing `count` or more, and `count` or fewer, each has probability
    (1 - confidence) / 2. Multiply by events' exposure to get a rate's interval."""
    if count < 0:
        raise ValueError(f"count must be >= 0, got {count}")
    tail = (1.0 - confidence) / 2.0

    def solve(below) -> float:  # bisection on a function that is True below the root
        lo, hi = 0.0, 10.0 * count + 20.0
        for _ in range(200):
            mid = (lo + hi) / 2.0
            lo, hi = (mid, hi) if below(mid) else (lo, mid)
        return (lo + hi) / 2.0

    lower = 0.0 if count == 0 else solve(lambda m: 1.0 - _poisson_cdf(count - 1, m) < tail)
    upper = solve(lambda m: _poisson_cdf(count, m) > tail)
    return lower, upper


def rate_test(count: int, hours: float, other_count: int, other_hours: float) -> float:
    """One-sided exact p that events happen less often in the first group than in the other:
    given the n = count + other_count events of both, under equal rates the first group's
    count is Binomial(n, hours / (hours + other_hours)), and p = P(X <= count) (the
    conditional test of two Poisson rates). No events at all gives p = 1."""
    for name, value in (("count", count), ("other_count", other_count)):
        if not (isinstance(value, (int, np.integer)) and value >= 0):
            raise ValueError(f"{name} must be a whole number >= 0, got {value!r}")
    for name, value in (("hours", hours), ("other_hours", other_hours)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a number of hours > 0, got {value!r}")
    n, share = count + other_count, hours / (hours + other_hours)
    return float(sum(math.comb(n, k) * share ** k * (1.0 - share) ** (n - k)
                     for k in range(count + 1)))
