"""The Wilson interval against its defining equation, solved by bisection, and hand values."""
import math

import pytest

from hmimic.eval.stats import Z_95, wilson_interval


def _bisect_bound(k: int, n: int, upper: bool, z: float = Z_95) -> float:
    """The root of (p - k/n)^2 = z^2 p (1 - p) / n on the chosen side of k/n."""
    ph = k / n
    f = lambda p: (p - ph) ** 2 - z * z * p * (1 - p) / n  # noqa: E731
    a, b = (ph, 1.0) if upper else (0.0, ph)
    if f(b if upper else a) < 0:  # no root on this side: the bound is the end of [0, 1]
        return 1.0 if upper else 0.0
    for _ in range(200):
        m = 0.5 * (a + b)
        if (f(m) < 0) == upper:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


@pytest.mark.parametrize("k,n", [(117, 128), (123, 128), (1, 3), (50, 100), (127, 128)])
def test_wilson_matches_its_defining_equation(k: int, n: int) -> None:
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(_bisect_bound(k, n, False), abs=1e-9)
    assert hi == pytest.approx(_bisect_bound(k, n, True), abs=1e-9)
    assert lo < k / n < hi


def test_wilson_at_the_ends_by_hand() -> None:
    z2 = Z_95 ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0))
    assert 0.5 * (1 + math.erf(Z_95 / math.sqrt(2))) == pytest.approx(0.975, abs=1e-12)


@pytest.mark.parametrize("k,n", [(-1, 5), (6, 5), (0, 0)])
def test_wilson_rejects_impossible_counts(k: int, n: int) -> None:
    with pytest.raises(ValueError):
        wilson_interval(k, n)
