"""Exact Wasserstein-1 distance between policy and reference style features (POT's EMD).

Single frames are normalised by the reference statistics (mean, std with a floor), then the
earth mover's distance with Euclidean ground cost is solved exactly on subsamples; repeated
with new subsamples for a mean and spread. This distance does not come from the trained critic.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.obs_terms import style_spec

Array = NDArray[np.float64]

#: Floor of the reference std used to normalise a feature (raw units: m, m/s, rad, rad/s).
STD_FLOOR = 1e-2


def style_groups(num_joints: int) -> dict[str, slice]:
    """Slices of the style feature by group (its ObservationSpec), for n actuated joints."""
    return style_spec(num_joints).slices()


def w1_exact(a: Array, b: Array) -> float:
    """Exact W-1 between two point clouds with uniform weights, Euclidean cost."""
    import ot

    a2, b2 = np.atleast_2d(a.T).T, np.atleast_2d(b.T).T
    cost = ot.dist(a2, b2, metric="euclidean")
    wa, wb = np.full(len(a2), 1.0 / len(a2)), np.full(len(b2), 1.0 / len(b2))
    return float(ot.emd2(wa, wb, cost, numItermax=1_000_000))


def normaliser(reference: Array) -> tuple[Array, Array]:
    return reference.mean(axis=0), np.maximum(reference.std(axis=0), STD_FLOOR)


def _subsample(x: Array, n: int, rng: np.random.Generator) -> Array:
    return x[rng.choice(len(x), size=n, replace=False)] if len(x) > n else x


def w1_report(samples: Array, reference: Array, groups: dict[str, slice], n: int = 1000,
              repeats: int = 5, seed: int = 0, stats_from: Array | None = None
              ) -> dict[str, dict[str, float]]:
    """{group or 'all': {mean, std}} of W-1 between normalised samples and reference."""
    mu, sd = normaliser(reference if stats_from is None else stats_from)
    a, b = (samples - mu) / sd, (reference - mu) / sd
    rng = np.random.default_rng(seed)
    vals: dict[str, list[float]] = {g: [] for g in ["all", *groups]}
    for _ in range(repeats):
        sa, sb = _subsample(a, n, rng), _subsample(b, n, rng)
        vals["all"].append(w1_exact(sa, sb))
        for g, sl in groups.items():
            vals[g].append(w1_exact(sa[:, sl], sb[:, sl]))
    return {g: {"mean": float(np.mean(v)), "std": float(np.std(v))} for g, v in vals.items()}


def split_halves(clips: list[Array]) -> tuple[Array, Array]:
    """Two disjoint halves of a reference: the first and second half in time of every clip
    (consecutive frames are correlated, so a random frame split would understate the floor)."""
    first = [c[: len(c) // 2] for c in clips]
    second = [c[len(c) // 2:] for c in clips]
    return np.concatenate(first), np.concatenate(second)


def w1_floor(clips: list[Array], groups: dict[str, slice], n: int = 1000, repeats: int = 5,
             seed: int = 0) -> dict[str, dict[str, float]]:
    """The same procedure between the two halves of the reference (normalised by all of it)."""
    a, b = split_halves(clips)
    return w1_report(a, b, groups, n, repeats, seed, stats_from=np.concatenate(clips))


def distance_table(policy: dict[str, Array], reference: dict[str, Array],
                   labels: dict[str, str], num_joints: int, n: int = 1000, repeats: int = 5,
                   seed: int = 0) -> list[dict[str, object]]:
    """Rows per clip and per label (clips pooled): W-1 of policy vs reference, its floor
    (the reference's halves), overall and per feature group, mean and std."""
    groups = style_groups(num_joints)
    sets = {name: ([policy[name]], [reference[name]]) for name in policy}
    for lbl in sorted(set(labels.values())):
        names = [k for k in policy if labels[k] == lbl]
        if len(names) > 1:
            sets[f"label:{lbl}"] = ([policy[k] for k in names], [reference[k] for k in names])
    rows: list[dict[str, object]] = []
    for key, (pol, ref) in sets.items():
        if sum(len(p) for p in pol) == 0:
            continue
        d = w1_report(np.concatenate(pol), np.concatenate(ref), groups, n, repeats, seed)
        f = w1_floor(ref, groups, n, repeats, seed)
        for g in d:
            rows.append({"reference": key, "group": g, "w1_mean": d[g]["mean"],
                         "w1_std": d[g]["std"], "floor_mean": f[g]["mean"],
                         "floor_std": f[g]["std"], "excess": d[g]["mean"] - f[g]["mean"]})
    return rows
