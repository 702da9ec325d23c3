"""Numbers written for people: the campaign report's probabilities."""

from __future__ import annotations

import math

#: below this a probability is written "< 1e-12" (FLOOR's text): a normal tail of 7e-139 says only
#: "far beyond the data", which the bound says without claiming 139 orders of magnitude
FLOOR = 1e-12


def probability(p) -> str:
    """0 -> "0"; 0.0123 -> "0.0123"; 7.17e-5 -> "7.2e-5"; 7.17e-139 -> "< 1e-12"; None/NaN -> "n/a"."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "n/a"
    p = float(p)
    if p == 0:
        return "0"
    if p < FLOOR:
        return "< 1e-12"
    if p >= 1e-3:
        return f"{p:.3g}"
    mantissa, exponent = f"{p:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"
