"""MLS geometry (eqs 69-71), preprocessing (eqs 76-79) and coverage: steepland.runtime.mls."""

from __future__ import annotations

import math

import numpy as np
import pytest

from steepland.runtime.mls import (
    MlsGeometry,
    mls_coverage,
    mls_position,
    mls_position_runway,
    mls_signal_rates,
    mls_signals,
    mls_to_runway,
    runway_to_mls,
    velocity_runway_to_mls,
)

DEG = math.pi / 180.0
PAPER = MlsGeometry.from_runway()
# offset DME, phase centres above the runway, elevation antenna off the GPIP: Newton path
OFFSET = MlsGeometry.from_runway(runway_length=2500.0, gpip_from_threshold=250.0,
                                 az_antenna_beyond_stop_end=400.0, az_antenna_height=2.5,
                                 el_antenna_x=30.0, el_antenna_y=-150.0, el_antenna_height=4.0,
                                 dme_offset_x=-20.0, dme_offset_y=60.0, dme_offset_z=1.0)
COVER = dict(az_limit=60 * DEG, el_min=0.0, el_max=20 * DEG, range_max=37040.0)


def approach_grid(g: MlsGeometry):
    """Runway-frame points covering the approach volume: 20 km out to the elevation
    antenna, +-2.5 km laterally, 0.5 m to 2.5 km high, kept where all three signals are
    valid (the preprocessing needs all three)."""
    pts = []
    for x in np.concatenate([np.linspace(-20000.0, -500.0, 50), np.linspace(-500.0, g.x_el - 0.5, 25)]):
        for y in np.linspace(-2500.0, 2500.0, 21):
            for h in (0.5, 2.0, 5.0, 15.0, 30.0, 60.0, 120.0, 250.0, 500.0, 1000.0, 1800.0, 2500.0):
                x0, y0, z0 = runway_to_mls(x, y, -h, g)
                if all(mls_coverage(x0, y0, z0, g, **COVER)):
                    pts.append((float(x), float(y), -h))
    return pts


@pytest.mark.parametrize("g", [PAPER, OFFSET], ids=["paper-geometry", "offset-dme-and-heights"])
def test_preprocessing_recovers_position_over_the_approach_volume(g):
    pts = approach_grid(g)
    assert len(pts) > 8000
    worst = 0.0
    for x, y, z in pts:
        rng, az, el = mls_signals(*runway_to_mls(x, y, z, g), g)
        xr, yr, zr = mls_position_runway(rng, az, el, g)
        worst = max(worst, abs(xr - x), abs(yr - y), abs(zr - z))
    print(f"{len(pts)} points, max position error {worst:.3e} m")
    assert worst < 1e-6


def test_closed_form_is_the_papers_eq_76_to_79():
    """The library's closed form against eqs 76-79 typed in literally."""
    g = PAPER
    xe, ye = g.xe, g.ye
    for x, y, h in ((-5000.0, 120.0, 525.0), (-800.0, -40.0, 84.0), (-20.0, 3.0, 2.0)):
        x0, y0, z0 = runway_to_mls(x, y, -h, g)
        R, Az, El = mls_signals(x0, y0, z0, g)
        assert R == pytest.approx(math.sqrt(x0 ** 2 + y0 ** 2 + z0 ** 2), rel=1e-15)       # (69)
        assert Az == pytest.approx(math.asin(-y0 / R), abs=1e-15)                           # (70)
        assert El == pytest.approx(math.atan(z0 / math.hypot(x0 - xe, y0 - ye)), abs=1e-15)  # (71)
        yy = -R * math.sin(Az)                                                               # (76)
        G2 = (R ** 2 - yy ** 2) * math.cos(El) ** 2 - ((yy - ye) ** 2 + xe ** 2) * math.sin(El) ** 2  # (79)
        xx = xe * math.sin(El) ** 2 + math.sqrt(xe ** 2 * math.sin(El) ** 4 + G2)           # (77)
        zz = math.tan(El) * math.sqrt((xx - xe) ** 2 + (yy - ye) ** 2)                      # (78)
        got = mls_position(R, Az, El, g)
        assert got == pytest.approx((xx, yy, zz), abs=1e-9)
        assert got == pytest.approx((x0, y0, z0), abs=1e-9)


def test_frames():
    """MLS frame: origin at the azimuth phase centre, x toward the approach, z up, y right."""
    g = PAPER
    assert g.x_az == pytest.approx(2743.2 - 304.8 + 304.8)
    assert runway_to_mls(g.x_az, 0.0, -g.h_az, g) == (0.0, 0.0, 0.0)
    x0, y0, z0 = runway_to_mls(-1000.0, -50.0, -100.0, g)   # on approach, left, 100 m up
    assert (x0, y0, z0) == (g.x_az + 1000.0, -50.0, 100.0)
    assert mls_to_runway(x0, y0, z0, g) == (-1000.0, -50.0, -100.0)
    # right-handed: x_mls = -x_rwy, z_mls = -z_rwy  =>  y_mls = z_mls x x_mls = +y_rwy
    ex, ez = np.array([-1.0, 0, 0]), np.array([0, 0, -1.0])
    assert np.allclose(np.cross(ez, ex), [0, 1.0, 0])
    # eq 70: left of the centerline is positive azimuth
    assert mls_signals(x0, y0, z0, g)[1] > 0.0
    # the elevation antenna is at the GPIP: x_e = x_az, y_e = its lateral offset
    assert (g.xe, g.ye, g.ze) == (g.x_az, 120.0, 0.0)
    assert velocity_runway_to_mls(60.0, 1.0, 6.0) == (-60.0, 1.0, -6.0)


@pytest.mark.parametrize("g", [PAPER, OFFSET], ids=["paper-geometry", "offset-dme-and-heights"])
def test_signal_rates_match_finite_differences(g):
    p = runway_to_mls(-3000.0, 40.0, -300.0, g)
    v = velocity_runway_to_mls(61.4, 2.0, 6.45)
    h = 1e-4
    a = mls_signals(*(pi - h * vi for pi, vi in zip(p, v)), g)
    b = mls_signals(*(pi + h * vi for pi, vi in zip(p, v)), g)
    fd = [(bi - ai) / (2 * h) for ai, bi in zip(a, b)]
    got = mls_signal_rates(*p, *v, g)
    for f, r in zip(fd, got):
        assert r == pytest.approx(f, rel=1e-6, abs=1e-12)


def _flags(g, x, y, h, **kw):
    return mls_coverage(*runway_to_mls(x, y, -h, g), g, **{**COVER, **kw})


@pytest.mark.parametrize("g", [PAPER, OFFSET], ids=["paper-geometry", "offset-dme-and-heights"])
def test_elevation_lost_once_past_the_elevation_antenna(g):
    for h in (4.5, 10.0, 30.0):    # above both phase centres (el_min = 0)
        assert _flags(g, g.x_el - 1e-6, 0.0, h)[2]
        assert not _flags(g, g.x_el + 1e-6, 0.0, h)[2]
        assert _flags(g, g.x_el + 1e-6, 0.0, h)[:2] == (True, True)   # range, azimuth stay


def test_elevation_upper_and_lower_limits():
    g = PAPER
    x, y = -1000.0, 0.0
    d = math.hypot(x - g.x_el, y - g.y_el)
    assert _flags(g, x, y, d * math.tan(20 * DEG - 1e-9))[2]
    assert not _flags(g, x, y, d * math.tan(20 * DEG + 1e-9))[2]
    assert _flags(g, x, y, d * math.tan(1 * DEG + 1e-9), el_min=1 * DEG)[2]
    assert not _flags(g, x, y, d * math.tan(1 * DEG - 1e-9), el_min=1 * DEG)[2]


def test_azimuth_limits_and_behind_the_antenna():
    g = PAPER
    x, h = -4000.0, 300.0
    x0, z0 = g.x_az - x, h
    for sign in (1.0, -1.0):
        for da, expect in ((-1e-9, True), (1e-9, False)):
            a = 60 * DEG + da
            # |Az| = a  <=>  y0^2 = sin^2(a) (x0^2 + y0^2 + z0^2)
            y0 = sign * math.sin(a) * math.sqrt((x0 ** 2 + z0 ** 2) / (1 - math.sin(a) ** 2))
            assert abs(mls_signals(x0, y0, z0, g)[1]) == pytest.approx(a, abs=1e-12)
            assert _flags(g, x, y0, h)[1] is expect
    assert _flags(g, g.x_az - 1.0, 0.0, 1.0)[1]
    assert not _flags(g, g.x_az + 1.0, 0.0, 1.0)[1]


def test_range_limit():
    g = PAPER
    rmax = COVER["range_max"]
    x_in = g.x_az - math.sqrt((rmax - 1e-6) ** 2 - 100.0 ** 2)
    x_out = g.x_az - math.sqrt((rmax + 1e-6) ** 2 - 100.0 ** 2)
    assert _flags(g, x_in, 0.0, 100.0) == (True, True, True)
    assert _flags(g, x_out, 0.0, 100.0) == (False, False, True)  # elevation antenna is closer
    d_el = math.hypot(x_out - g.x_el, g.y_el)
    x_el_in = g.x_el - math.sqrt((rmax - 1e-6) ** 2 - 100.0 ** 2 - g.y_el ** 2)
    x_el_out = g.x_el - math.sqrt((rmax + 1e-6) ** 2 - 100.0 ** 2 - g.y_el ** 2)
    assert d_el < rmax
    assert _flags(g, x_el_in, 0.0, 100.0)[2] and not _flags(g, x_el_out, 0.0, 100.0)[2]


def test_noisy_inputs_do_not_break_the_preprocessing():
    """Noise of Table 1 size keeps the solution finite and close (no clamping needed)."""
    g = PAPER
    rng = np.random.default_rng(7)
    x0, y0, z0 = runway_to_mls(-300.0, 10.0, -31.0, g)
    R, Az, El = mls_signals(x0, y0, z0, g)
    for _ in range(200):
        p = mls_position(R + 2.29 * rng.standard_normal(), Az + 0.01 * DEG * rng.standard_normal(),
                         El + 0.01 * DEG * rng.standard_normal(), g)
        assert all(math.isfinite(c) for c in p)
        assert abs(p[0] - x0) < 30.0 and abs(p[1] - y0) < 5.0 and abs(p[2] - z0) < 5.0


@pytest.mark.parametrize("g", [PAPER, OFFSET], ids=["paper-geometry", "offset-dme-and-heights"])
def test_coverage_from_the_callers_signals_is_the_same(g):
    """The sensors pass the signals they computed (signals=): the flags are those computed
    from the position alone, at points inside and outside every limit. The signals passed
    are used: a range beyond range_max turns the range flag off."""
    n = 0
    for x in np.linspace(-40000.0, g.x_el + 200.0, 31):
        for y in (-30000.0, -2000.0, 0.0, 500.0):
            for h in (-1.0, 0.5, 30.0, 900.0, 9000.0):
                p = runway_to_mls(x, y, -h, g)
                own = mls_coverage(*p, g, **COVER)
                assert mls_coverage(*p, g, signals=mls_signals(*p, g), **COVER) == own
                n += not all(own)
    assert n > 50                        # limits crossed, not only the covered volume
    p = runway_to_mls(-1000.0, 0.0, -30.0, g)
    _, az, el = mls_signals(*p, g)
    assert not mls_coverage(*p, g, signals=(COVER["range_max"] + 1.0, az, el), **COVER)[0]
