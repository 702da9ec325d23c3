"""Random streams and the constant errors drawn at initialization.

One integer ``seed`` gives five independent numpy Generators, one per error source,
spawned from ``numpy.random.SeedSequence(seed)`` in the fixed order of STREAMS. Each
source draws from its own stream only, and always the same number of values per
sample (a channel whose sigma is 0 still draws and multiplies by 0), so switching one
source off or changing one sigma never changes what another source or channel gets.
"""

from __future__ import annotations

import math

import numpy as np

STREAMS = ("noise", "bias", "jitter", "misalignment", "scale")

#: channels drawing white noise every sample, in drawing order
NOISE_CHANNELS = ("phi", "theta", "psi", "p", "q", "r", "fx", "fy", "fz",
                  "mls_azimuth", "mls_elevation", "mls_range",
                  "radar_altitude", "baro_altitude", "baro_sink_rate", "airspeed")
#: channels with a constant bias drawn at initialization, in drawing order
BIAS_CHANNELS = ("phi", "theta", "psi", "fx", "fy", "fz",
                 "mls_azimuth", "mls_elevation", "mls_range",
                 "radar_altitude", "baro_altitude", "baro_sink_rate")
#: channels with a timing jitter, in drawing order
JITTER_CHANNELS = ("mls_azimuth", "mls_elevation")


def error_streams(seed: int) -> dict[str, np.random.Generator]:
    """The five Generators of one seed, by source name."""
    children = np.random.SeedSequence(int(seed)).spawn(len(STREAMS))
    return {name: np.random.Generator(np.random.PCG64(ss)) for name, ss in zip(STREAMS, children)}


class BlockDraws:
    """One Generator's draws, ``per_sample`` values a sample, read from blocks of ``samples``
    samples: value for value the sequence that one call a sample gives (a Generator fills an
    array from its stream in order), without numpy's cost of a call every sample. ``draw``
    names the Generator's method ("standard_normal" or "random"), so that the object is data
    an FMU state can hold."""

    def __init__(self, rng: np.random.Generator, draw: str, per_sample: int, samples: int = 128):
        self.rng = rng
        self.draw = draw
        self.per_sample = int(per_sample)
        self.block = self.per_sample * int(samples)
        self._values: list[float] = []
        self._next = 0

    def take(self) -> list[float]:
        """The next sample's values."""
        i = self._next
        if i >= len(self._values):
            self._values = getattr(self.rng, self.draw)(self.block).tolist()
            i = 0
        j = i + self.per_sample
        self._next = j
        return self._values[i:j]


def draw_biases(rng: np.random.Generator, values, sigmas) -> tuple[float, ...]:
    """bias_i = value_i + sigma_i * z_i, z ~ N(0, 1) from the bias stream (one z per channel).

    An explicit bias is value_i with sigma_i = 0; a bias drawn from Table 1 is value_i = 0
    with sigma_i from the table.
    """
    z = rng.standard_normal(len(BIAS_CHANNELS)).tolist()
    return tuple(float(v) + float(s) * zi for v, s, zi in zip(values, sigmas, z))


def misalignment_matrix(rng: np.random.Generator, angle: float) -> tuple[tuple[float, ...], ...]:
    """L_AB of eq 72: rows are the accelerometers' sensitive axes in body axes.

    Each sensitive axis a_i is its body axis e_i rotated by ``angle`` about a fixed axis
    n_i perpendicular to e_i, whose direction in the plane normal to e_i is drawn
    uniformly (one uniform per axis, from the misalignment stream):

        d_i = cos(phi_i) e_j + sin(phi_i) e_k,   (i, j, k) cyclic,
        a_i = cos(angle) e_i + sin(angle) d_i,   n_i = e_i x d_i.

    Every a_i is a unit vector exactly ``angle`` away from e_i (a non-orthogonal triad,
    as three separately mounted accelerometers are).
    """
    phis = rng.random(3).tolist()
    c, s = math.cos(angle), math.sin(angle)
    rows = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        ph = 2.0 * math.pi * phis[i]
        row = [0.0, 0.0, 0.0]
        row[i] = c
        row[j] = s * math.cos(ph)
        row[k] = s * math.sin(ph)
        rows.append(tuple(row))
    return tuple(rows)


def scale_factors(rng: np.random.Generator, values, sigma: float) -> tuple[float, float, float]:
    """Scale-factor errors s_i = value_i + sigma * z_i (reading = (1 + s_i) * ...)."""
    z = rng.standard_normal(3).tolist()
    return tuple(float(v) + float(sigma) * zi for v, zi in zip(values, z))
