"""MLS geometry and preprocessing, shared by the sensors FMU and the autopilot FMU.

Standard library only (``math``), scalar math: the autopilot FMU vendors this module
and calls :func:`mls_position` once per sample, where numpy's per-call overhead would
dominate.

Frames (docs/sensors.md derives them):

* runway frame: origin at the GPIP on the centerline, x along the centerline in the
  landing direction (toward the stop end and the azimuth antenna), y right, z down;
* MLS frame (paper, before eq 69): origin at the azimuth antenna phase centre,
  x along the centerline positive toward the runway (back toward the approach),
  z up, right-handed, so y = z x x points the same way as the runway y (right)::

      x0 = x_az - x,   y0 = y,   z0 = -z - h_az

  (x_az: runway-frame x of the azimuth phase centre, h_az its height above the runway).

Signals (paper eqs 69-71, generalised to an offset DME and an elevation phase centre
at a height of its own; with the defaults, a co-located DME and z_e = 0, they are the
paper's equations exactly)::

    R  = |p - d|                               (69)   d: DME phase centre, MLS frame
    Az = asin(-y0 / |p|)                         (70)   conical azimuth, + left of centerline
    El = atan((z0 - z_e) / sqrt((x0 - x_e)^2 + (y0 - y_e)^2))   (71)

Preprocessing (eqs 76-79, the inverse) is closed-form for the paper's geometry and is
refined by Newton's method on eqs 69-71 when the DME is offset or z_e != 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["MlsGeometry", "runway_to_mls", "mls_to_runway", "velocity_runway_to_mls",
           "mls_signals", "mls_signal_rates", "mls_position", "mls_position_runway",
           "mls_coverage", "DEFAULTS"]

#: documented defaults of the geometry (docs/sensors.md, "Geometry defaults")
DEFAULTS = {
    "runway_length": 2743.2,             # m, 9,000 ft: a representative air-carrier runway
    "gpip_from_threshold": 304.8,        # m, 1,000 ft: usual glidepath-intercept / elevation siting
    "az_antenna_beyond_stop_end": 304.8,  # m, 1,000 ft beyond the stop end
    "az_antenna_height": 0.0,            # m, phase centre above the runway (paper: z0 = height)
    "el_antenna_x": 0.0,                 # m, runway x of the elevation antenna (at the GPIP)
    "el_antenna_y": 120.0,               # m, lateral offset (right of the centerline)
    "el_antenna_height": 0.0,            # m, phase centre above the runway
    "dme_offset_x": 0.0,                 # m, DME phase centre in the MLS frame (co-located)
    "dme_offset_y": 0.0,
    "dme_offset_z": 0.0,
}


@dataclass(frozen=True)
class MlsGeometry:
    """Antenna phase centres.

    x_az, h_az: azimuth antenna, runway-frame x (beyond the stop end) and height;
    x_el, y_el, h_el: elevation antenna, runway frame x, y and height;
    dme_x, dme_y, dme_z: DME phase centre relative to the azimuth one, MLS frame.
    """

    x_az: float
    h_az: float = 0.0
    x_el: float = 0.0
    y_el: float = 120.0
    h_el: float = 0.0
    dme_x: float = 0.0
    dme_y: float = 0.0
    dme_z: float = 0.0

    @classmethod
    def from_runway(cls, runway_length: float = DEFAULTS["runway_length"],
                    gpip_from_threshold: float = DEFAULTS["gpip_from_threshold"],
                    az_antenna_beyond_stop_end: float = DEFAULTS["az_antenna_beyond_stop_end"],
                    az_antenna_height: float = 0.0, el_antenna_x: float = 0.0,
                    el_antenna_y: float = DEFAULTS["el_antenna_y"], el_antenna_height: float = 0.0,
                    dme_offset_x: float = 0.0, dme_offset_y: float = 0.0,
                    dme_offset_z: float = 0.0) -> "MlsGeometry":
        """The geometry from the FMU's parameters (same names, same defaults)."""
        x_az = runway_length - gpip_from_threshold + az_antenna_beyond_stop_end
        return cls(x_az, az_antenna_height, el_antenna_x, el_antenna_y, el_antenna_height,
                   dme_offset_x, dme_offset_y, dme_offset_z)

    # elevation phase centre in the MLS frame: the paper's x_e, y_e (and z_e, 0 in the paper),
    # plain attributes made once: every signal, rate and coverage call reads them
    xe: float = field(init=False, repr=False, compare=False)
    ye: float = field(init=False, repr=False, compare=False)
    ze: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "xe", self.x_az - self.x_el)
        object.__setattr__(self, "ye", self.y_el)
        object.__setattr__(self, "ze", self.h_el - self.h_az)

    @property
    def paper_form(self) -> bool:
        """True when eqs 76-79 are exact: DME co-located and z_e = 0."""
        return self.dme_x == 0.0 and self.dme_y == 0.0 and self.dme_z == 0.0 and self.ze == 0.0


def runway_to_mls(x: float, y: float, z: float, g: MlsGeometry) -> tuple[float, float, float]:
    """Runway-frame position (z down) -> MLS frame (x0, y0, z0)."""
    return g.x_az - x, y, -z - g.h_az


def mls_to_runway(x0: float, y0: float, z0: float, g: MlsGeometry) -> tuple[float, float, float]:
    """MLS frame (x0, y0, z0) -> runway-frame position (z down)."""
    return g.x_az - x0, y0, -z0 - g.h_az


def velocity_runway_to_mls(vx: float, vy: float, vz: float) -> tuple[float, float, float]:
    return -vx, vy, -vz


def mls_signals(x0: float, y0: float, z0: float, g: MlsGeometry) -> tuple[float, float, float]:
    """True range (m), azimuth (rad) and elevation (rad) of a point in the MLS frame."""
    dx, dy, dz = x0 - g.dme_x, y0 - g.dme_y, z0 - g.dme_z
    rng = math.sqrt(dx * dx + dy * dy + dz * dz)
    rho = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
    az = math.asin(-y0 / rho) if rho > 0.0 else 0.0
    hx, hy = x0 - g.xe, y0 - g.ye
    el = math.atan2(z0 - g.ze, math.sqrt(hx * hx + hy * hy))
    return rng, az, el


def mls_signal_rates(x0: float, y0: float, z0: float, vx0: float, vy0: float, vz0: float,
                     g: MlsGeometry) -> tuple[float, float, float]:
    """Time derivatives of (R, Az, El) for a velocity (vx0, vy0, vz0) in the MLS frame."""
    dx, dy, dz = x0 - g.dme_x, y0 - g.dme_y, z0 - g.dme_z
    rng = math.sqrt(dx * dx + dy * dy + dz * dz)
    rdot = (dx * vx0 + dy * vy0 + dz * vz0) / rng if rng > 0.0 else 0.0
    rho2 = x0 * x0 + y0 * y0 + z0 * z0
    xz = math.sqrt(x0 * x0 + z0 * z0)
    if rho2 > 0.0 and xz > 0.0:
        azdot = (-vy0 * rho2 + y0 * (x0 * vx0 + y0 * vy0 + z0 * vz0)) / (rho2 * xz)
    else:
        azdot = 0.0
    hx, hy, u = x0 - g.xe, y0 - g.ye, z0 - g.ze
    h = math.sqrt(hx * hx + hy * hy)
    if h > 0.0:
        hdot = (hx * vx0 + hy * vy0) / h
        eldot = (h * vz0 - u * hdot) / (h * h + u * u)
    else:
        eldot = 0.0
    return rdot, azdot, eldot


def _closed_form(rng: float, az: float, el: float, xe: float, ye: float) -> tuple[float, float, float]:
    """Eqs 76-79 (DME co-located with the azimuth antenna, z_e = 0)."""
    y0 = -rng * math.sin(az)                                           # (76)
    s, c = math.sin(el), math.cos(el)
    s2 = s * s
    g2 = (rng * rng - y0 * y0) * c * c - ((y0 - ye) ** 2 + xe * xe) * s2  # (79)
    disc = xe * xe * s2 * s2 + g2
    x0 = xe * s2 + math.sqrt(disc if disc > 0.0 else 0.0)             # (77)
    z0 = math.tan(el) * math.hypot(x0 - xe, y0 - ye)                   # (78)
    return x0, y0, z0


def mls_position(rng: float, az: float, el: float, g: MlsGeometry, *, tol: float = 1e-10,
                 max_iter: int = 20) -> tuple[float, float, float]:
    """Preprocessing (paper eqs 76-79): measured R, Az, El -> MLS-frame (x0, y0, z0).

    Eq 77 takes the + root of the quadratic in x0: the other root is x0 <= 0 (behind the
    azimuth antenna) whenever g^2 of eq 79 is >= 0, i.e. wherever the elevation signal is
    valid (x0 > x_e and El < 45 deg). A negative discriminant (possible only with noisy
    data far outside the coverage) is clamped to 0.

    With an offset DME or an elevation phase centre off the azimuth one's height
    (z_e != 0) the closed form is the first guess of Newton's method on eqs 69-71
    (quadratic convergence, typically 2-3 iterations to ``tol`` metres).
    """
    xe, ye = g.xe, g.ye
    x0, y0, z0 = _closed_form(rng, az, el, xe, ye)
    if g.paper_form:
        return x0, y0, z0
    ze, ddx, ddy, ddz = g.ze, g.dme_x, g.dme_y, g.dme_z
    for _ in range(max_iter):
        # residuals of eqs 69-71 and their Jacobian
        dx, dy, dz = x0 - ddx, y0 - ddy, z0 - ddz
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        rho2 = x0 * x0 + y0 * y0 + z0 * z0
        rho = math.sqrt(rho2)
        xz = math.sqrt(x0 * x0 + z0 * z0)
        hx, hy, u = x0 - xe, y0 - ye, z0 - ze
        h2 = hx * hx + hy * hy
        h = math.sqrt(h2)
        f1 = r - rng
        f2 = math.asin(-y0 / rho) - az
        f3 = math.atan2(u, h) - el
        # d(asin(-y/rho)) = (-e_y/rho + y p/rho^3) / cos(Az),  cos(Az) = xz/rho
        k = 1.0 / (rho2 * xz)
        a11, a12, a13 = dx / r, dy / r, dz / r
        a21, a22, a23 = y0 * x0 * k, (y0 * y0 - rho2) * k, y0 * z0 * k
        m = 1.0 / (h2 + u * u)
        a31, a32, a33 = -u * hx / h * m, -u * hy / h * m, h * m
        det = (a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31)
               + a13 * (a21 * a32 - a22 * a31))
        # Cramer's rule for J delta = -f
        b1, b2, b3 = -f1, -f2, -f3
        d1 = (b1 * (a22 * a33 - a23 * a32) - a12 * (b2 * a33 - a23 * b3)
              + a13 * (b2 * a32 - a22 * b3)) / det
        d2 = (a11 * (b2 * a33 - a23 * b3) - b1 * (a21 * a33 - a23 * a31)
              + a13 * (a21 * b3 - b2 * a31)) / det
        d3 = (a11 * (a22 * b3 - b2 * a32) - a12 * (a21 * b3 - b2 * a31)
              + b1 * (a21 * a32 - a22 * a31)) / det
        x0, y0, z0 = x0 + d1, y0 + d2, z0 + d3
        if abs(d1) + abs(d2) + abs(d3) < tol:
            break
    return x0, y0, z0


def mls_position_runway(rng: float, az: float, el: float, g: MlsGeometry) -> tuple[float, float, float]:
    """Preprocessing straight to the runway frame: (x, y, z), z down."""
    return mls_to_runway(*mls_position(rng, az, el, g), g)


def mls_coverage(x0: float, y0: float, z0: float, g: MlsGeometry, *, az_limit: float,
                 el_min: float, el_max: float, range_max: float,
                 signals: tuple[float, float, float] | None = None) -> tuple[bool, bool, bool]:
    """Validity of (range, azimuth, elevation) at a true MLS-frame position.

    range:     DME range <= range_max;
    azimuth:   in front of the azimuth antenna (x0 > 0), |Az| <= az_limit, |p| <= range_max;
    elevation: not yet past the elevation antenna (x0 > x_e, i.e. runway x < x_el),
               el_min <= El <= el_max, distance to the elevation antenna <= range_max.

    `signals`: mls_signals(x0, y0, z0, g) if the caller has them already (the sensors
    model, every sample), so that they are not computed twice.
    """
    rng, az, el = signals if signals is not None else mls_signals(x0, y0, z0, g)
    rho = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
    hx, hy, u = x0 - g.xe, y0 - g.ye, z0 - g.ze
    del_ = math.sqrt(hx * hx + hy * hy + u * u)
    return (rng <= range_max,
            x0 > 0.0 and abs(az) <= az_limit and rho <= range_max,
            x0 > g.xe and el_min <= el <= el_max and del_ <= range_max)
