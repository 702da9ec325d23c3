"""The campaign report: touchdown records, statistics, touchdown-box risk, plots.

    steepland campaign report results/campaigns/paper [--out DIR]

Touchdown box (FAA AC 120-28D style; limits in [report] of the campaign file):

* long landing: the touching main gear more than 823 m (2,700 ft) past the threshold;
* short landing: less than 60 m (200 ft) past the threshold;
* lateral: a main gear more than 21.3 m (70 ft) from the centerline;
* sink rate above 3.05 m/s (10 ft/s) (the aircraft FMU's CG sink rate at touchdown);
* bank at touchdown beyond the wingtip strike angle (`strike_bank_angle`);
* pitch at touchdown beyond the tail-strike pitch attitude (TAIL_STRIKE_PITCH_DEG).

The report also lists the landings closest to a box edge (`worst_landings`) with the
parameters their run drew.

The runway frame's origin is the GPIP; the threshold lies `gpip_from_threshold` before it
(the sensor FMU's parameter, 304.8 m = 1,000 ft by default), so a distance past the
threshold is x_rwy + gpip_from_threshold. Each probability is estimated three ways:

* normal: a normal fit of the variable (mean, sample std), the tail beyond the limit;
  its normality is checked (Shapiro-Wilk for n <= 5000, D'Agostino-Pearson above);
* kde: a Gaussian kernel density estimate (Silverman's bandwidth), the alternative
  used where the normality check fails (mixtures of conditions, skewed sink rates);
* empirical: the observed frequency, with its exact Clopper-Pearson interval.

The normal and kde intervals are percentile bootstraps over the runs (the fit redone
on each resample). The "estimate" column takes the normal fit where every variable of
the criterion passes its normality check at the 5 % level, else the kde.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy import stats

from steepland_aircraft.vehicle import CONTACT_AIRFRAME, CONTACT_MAIN_GEAR, CONTACT_NOSE_GEAR

from . import weighted_risk
from .spec import CampaignError
from .store import read_manifest, read_runs

FT = 0.3048
#: Tail-strike pitch attitude, deg: Boeing's 737 Flight Crew Training Manual table of tail-strike
#: pitch attitudes (main gear on the runway, struts extended) gives 13.4 deg for the 737-300 and
#: 14.7 deg for the shorter -500; the 737-100/200 has no entry, so the -300's (longer fuselage,
#: lower angle) is used: conservative for the shorter -200.
TAIL_STRIKE_PITCH_DEG = 13.4
DEFAULTS = {"gpip_from_threshold": None, "long_m": 823.0, "short_m": 60.0, "lateral_m": 21.3,
            "sink_rate_max": 3.05, "aircraft": None, "bank_limit_deg": None, "pitch_limit_deg": None,
            "alpha": 0.05, "bootstrap": 1000, "worst": 10}
GPIP_FROM_THRESHOLD = 304.8       # m, the sensor FMU's default (1,000 ft)
#: B-737-100/200 wing dihedral, deg (published Boeing 737 figure; the data set has no wing height)
WING_DIHEDRAL_DEG = 6.0
#: Each airframe's tail-strike attitude and wing dihedral (deg) by data set name (`steepland
#: aircraft`); a data file of another name takes the B-737's. The MD-11's (docs/md11-data.md):
#: * tail strike 12.0 deg: NTSB LAX96FA206 (Korean Air MD-11F HL7373, Los Angeles, 25 May
#:   1996): the flight data recorder had the aircraft 12 deg nose up when the tail contacted
#:   the runway together with the main gear's touchdown (struts extended); in NTSB's report
#:   of FedEx flight 859 (N601FE, Memphis, 19 Sep 2004) the rear fuselage met the runway when
#:   the crew rotated to about 12 deg on the main gear. Recorded contacts, so an upper bound
#:   of the first-contact attitude (McDonnell Douglas' ground-clearance figure in its
#:   airport-planning document was not read here);
#: * dihedral 6.4 deg: FlightGear's YASim MD-11 (github.com/juse1235/md-11, MD-11.xml,
#:   <wing ... dihedral="6.4">), a simulator model, not manufacturer data; JSBSim's MD11.xml,
#:   the data set's source, gives no wing geometry beyond span, area and chord.
AIRFRAME_LIMITS = {
    "b737": {"tail_strike_pitch_deg": TAIL_STRIKE_PITCH_DEG, "wing_dihedral_deg": WING_DIHEDRAL_DEG},
    "md11": {"tail_strike_pitch_deg": 12.0, "wing_dihedral_deg": 6.4},
}
SEED = 20240611                   # the bootstrap's own seed: the same results give the same report


# ---- geometry --------------------------------------------------------------------------------

def _default_data() -> dict:
    from ..runtime.aircraft_data import load
    return load()


def strike_bank_angle(data: dict | None = None, dihedral_deg: float = WING_DIHEDRAL_DEG) -> tuple[float, str]:
    """Bank angle (rad) at which the wingtip reaches the runway with the lower main gear on it.

    From the data set (steepland/data/b737_landing.toml): main-gear tyre contact at
    (y, z) = (+-y_main_gear, z_main_gear) below the CG, half-span b/2, thrust line z_thrust.
    The data set has no wing height: the wing's reference plane is taken at the height of
    the thrust line at the gear station and rising with the wing's dihedral (`dihedral_deg`;
    the B-737's published 6 deg by default, AIRFRAME_LIMITS per airframe). The
    tip is then h_tip = (z_main_gear - z_thrust) + (b/2 - y_main_gear) tan(dihedral) above the
    tyre contact and touches at phi = atan(h_tip / (b/2 - y_main_gear)). The real wing lies
    above the engine's thrust line, so this tip is low and the angle conservative; pitch
    (a swept tip lies aft of the gear and drops with nose-up pitch) and the nacelle (no
    height in the data set) are not included."""
    if data is None:
        data = _default_data()
    half_span = data["b"] / 2.0
    arm = half_span - data["y_main_gear"]
    h_root = data["z_main_gear"] - data["z_thrust"]
    h_tip = h_root + arm * math.tan(math.radians(dihedral_deg))
    phi = math.atan2(h_tip, arm)
    text = (f"wingtip strike: b/2 = {half_span:.2f} m, gear y = {data['y_main_gear']:.2f} m, wing plane "
            f"{h_root:.2f} m above the tyre contact at the gear (thrust line) rising at "
            f"{dihedral_deg:g} deg dihedral: tip {h_tip:.2f} m up, {arm:.2f} m out -> "
            f"{math.degrees(phi):.1f} deg")
    return phi, text


def gear_positions(td: dict, data: dict | None = None) -> dict:
    """Runway-frame positions of both main-gear tyres at touchdown (body 3-2-1 Euler angles)."""
    if data is None:
        data = _default_data()
    phi, theta, psi = td["td_phi"], td["td_theta"], td["td_psi"]
    cf, sf, ct, st_, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    out = {}
    for side, y in (("left", -data["y_main_gear"]), ("right", data["y_main_gear"])):
        x, z = data["x_main_gear"], data["z_main_gear"]
        # body -> runway: R = Rz(psi) Ry(theta) Rx(phi)
        dx = ct * cp * x + (sf * st_ * cp - cf * sp) * y + (cf * st_ * cp + sf * sp) * z
        dy = ct * sp * x + (sf * st_ * sp + cf * cp) * y + (cf * st_ * sp - sf * cp) * z
        dz = -st_ * x + sf * ct * y + cf * ct * z
        out[side] = (td["td_x_rwy"] + dx, td["td_y_rwy"] + dy, dz)
    lower_right = out["right"][2] >= out["left"][2]    # z down: the lower tyre touched
    x_contact = np.where(lower_right, out["right"][0], out["left"][0])
    return {"x_contact": x_contact, "y_left": out["left"][1], "y_right": out["right"][1]}


# ---- statistics ------------------------------------------------------------------------------

def normality(x: np.ndarray) -> tuple[str, float]:
    x = x[np.isfinite(x)]
    if len(x) < 3 or np.ptp(x) == 0:
        return "n/a", math.nan
    if len(x) <= 5000:
        return "Shapiro-Wilk", float(stats.shapiro(x).pvalue)
    return "D'Agostino-Pearson", float(stats.normaltest(x).pvalue)


def _tail(z_upper: np.ndarray, side: str) -> np.ndarray:
    """P(X > L) for side 'upper' given z = (L - mu)/sigma; P(X < L) for 'lower'."""
    return stats.norm.sf(z_upper) if side == "upper" else stats.norm.cdf(z_upper)


def _p_normal(samples: list[np.ndarray], sides) -> np.ndarray:
    """samples: per side an array (..., n); returns p over the leading axes."""
    p = 0.0
    for x, (side, limit) in zip(samples, sides):
        mu, sd = x.mean(axis=-1), x.std(axis=-1, ddof=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            z = (limit - mu) / sd
        deg = sd == 0
        tail = _tail(np.where(deg, 0.0, z), side)
        hit = (mu > limit) if side == "upper" else (mu < limit)
        p = p + np.where(deg, hit.astype(float), tail)
    return np.asarray(p)


def _bandwidth(x: np.ndarray) -> np.ndarray:
    n = x.shape[-1]
    sd = x.std(axis=-1, ddof=1)
    q75, q25 = np.percentile(x, [75, 25], axis=-1)
    spread = np.minimum(sd, (q75 - q25) / 1.349)
    spread = np.where(spread > 0, spread, sd)
    return 0.9 * spread * n ** -0.2


def _p_kde(samples, sides) -> np.ndarray:
    p = 0.0
    for x, (side, limit) in zip(samples, sides):
        h = _bandwidth(x)[..., None]
        hit = (x > limit) if side == "upper" else (x < limit)
        safe = np.where(h > 0, h, 1.0)
        tail = _tail((limit - x) / safe, side)
        p = p + np.where(h > 0, tail, hit.astype(float)).mean(axis=-1)
    return np.asarray(p)


def clopper_pearson(k: int, n: int, alpha: float = 0.05) -> tuple[float, float]:
    if n == 0:
        return (math.nan, math.nan)
    lo = 0.0 if k == 0 else float(stats.beta.ppf(alpha / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1 - alpha / 2, k + 1, n - k))
    return lo, hi


def estimate(variables: list[np.ndarray], sides: list[tuple[str, float]], events: np.ndarray,
             alpha: float = 0.05, n_boot: int = 1000, rng=None) -> dict:
    """Tail probability of an event defined by one or more (variable, side, limit)."""
    rng = rng if rng is not None else np.random.default_rng(SEED)
    n = len(events)
    k = int(events.sum())
    out = {"n": n, "events": k, "empirical": k / n if n else math.nan,
           "empirical_ci": clopper_pearson(k, n, alpha)}
    checks = [normality(v) for v in variables]
    out["normality"] = [{"test": t, "p": p} for t, p in checks]
    normal_ok = all(t != "n/a" and p >= 0.05 for t, p in checks)
    if n < 3:
        out.update(normal=math.nan, normal_ci=(math.nan, math.nan), kde=math.nan, kde_ci=(math.nan, math.nan),
                   method="n/a", estimate=math.nan, estimate_ci=(math.nan, math.nan))
        return out
    out["normal"] = float(_p_normal(variables, sides))
    out["kde"] = float(_p_kde(variables, sides))
    boots_n, boots_k = [], []
    chunk = max(1, int(2e6 // n))
    for start in range(0, n_boot, chunk):
        b = min(chunk, n_boot - start)
        idx = rng.integers(0, n, size=(b, n))
        res = [v[idx] for v in variables]
        boots_n.append(_p_normal(res, sides))
        boots_k.append(_p_kde(res, sides))
    bn, bk = np.concatenate(boots_n), np.concatenate(boots_k)
    q = [100 * alpha / 2, 100 * (1 - alpha / 2)]
    out["normal_ci"] = tuple(float(v) for v in np.percentile(bn, q))
    out["kde_ci"] = tuple(float(v) for v in np.percentile(bk, q))
    # kde beyond the data is only the kernels' own tail: say so
    beyond = []
    for v, (side, limit) in zip(variables, sides):
        h = float(_bandwidth(v))
        beyond.append((limit - v.max()) > 2 * h if side == "upper" else (v.min() - limit) > 2 * h)
    out["kde_extrapolated"] = bool(all(beyond))
    out["method"] = "normal" if normal_ok else "kde"
    out["estimate"] = out[out["method"]]
    out["estimate_ci"] = out[f"{out['method']}_ci"]
    return out


# ---- the report --------------------------------------------------------------------------------

def _limits(manifest: dict, overrides: dict | None) -> dict:
    lim = dict(DEFAULTS)
    lim.update({k: v for k, v in (manifest.get("report") or {}).items() if v is not None})
    lim.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return lim


def campaign_airframe(lim: dict) -> tuple[dict | None, dict]:
    """The data set `[report] aircraft` names (None: the B-737's, loaded where needed) and that
    airframe's AIRFRAME_LIMITS; sets lim["pitch_limit_deg"] to its tail-strike attitude
    unless the campaign gives one."""
    data, airframe = None, AIRFRAME_LIMITS["b737"]
    if lim.get("aircraft") is not None:
        from ..runtime import aircraft_data
        try:
            path = aircraft_data.resolve(lim["aircraft"])
            data = aircraft_data.load(path)
        except ValueError as exc:
            raise CampaignError(f"[report] aircraft = {lim['aircraft']!r}: {exc}") from None
        airframe = AIRFRAME_LIMITS.get(path.name[: -len(aircraft_data.SUFFIX)], airframe)
    if lim.get("pitch_limit_deg") is None:
        lim["pitch_limit_deg"] = airframe["tail_strike_pitch_deg"]
    return data, airframe


def _gpip(params_json: list[str], explicit) -> tuple[np.ndarray, str]:
    if explicit is not None:
        return np.full(len(params_json), float(explicit)), f"{float(explicit):g} m (campaign [report])"
    vals, source = [], None
    for s in params_json:
        d = json.loads(s)
        v = next((d[k] for k in d if k.endswith(".gpip_from_threshold")), None)
        if v is not None:
            source = "each run's sensors parameter"
        vals.append(GPIP_FROM_THRESHOLD if v is None else float(v))
    arr = np.asarray(vals, float)
    if source is None:
        source = f"{GPIP_FROM_THRESHOLD:g} m (the sensor FMU's default, 1,000 ft)"
    return arr, source


def analyse(out: str | Path, limits: dict | None = None) -> dict:
    """Everything the report shows, as a dict (also written as summary.json)."""
    manifest = read_manifest(out)
    table = read_runs(out)
    if table is None:
        raise CampaignError(f"{out}: no runs stored yet")
    lim = _limits(manifest, limits)
    cols = {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names
            if name.startswith("td_") or name in ("run", "case", "landed", "stopped_at", "wall_s")}
    status = np.asarray(table.column("status").to_pylist())
    landed = cols["landed"].astype(bool) & (status == "ok")
    td = {k: v[landed].astype(float) for k, v in cols.items() if k.startswith("td_")}
    # the gear tyres and the wingtip of the campaign's airframe (default: the B-737's data set)
    data, airframe = campaign_airframe(lim)
    if data is None:                   # loaded once: the gear, the wingtip and the plot use it
        data = _default_data()
    gear = gear_positions(td, data)
    gpip, gpip_source = _gpip([s for s, ok in zip(table.column("parameters").to_pylist(), landed) if ok],
                              lim["gpip_from_threshold"])
    x_thr = gear["x_contact"] + gpip
    y_hi = np.maximum(gear["y_left"], gear["y_right"])
    y_lo = np.minimum(gear["y_left"], gear["y_right"])
    if lim["bank_limit_deg"] is not None:
        bank = math.radians(float(lim["bank_limit_deg"]))
        bank_text = f"{float(lim['bank_limit_deg']):g} deg (campaign [report])"
    else:
        bank, bank_text = strike_bank_angle(data, airframe["wing_dihedral_deg"])
    L = float(lim["lateral_m"])
    crit = {
        "long": ([x_thr], [("upper", float(lim["long_m"]))], x_thr > float(lim["long_m"]),
                 f"touchdown beyond {lim['long_m']:g} m past the threshold"),
        "short": ([x_thr], [("lower", float(lim["short_m"]))], x_thr < float(lim["short_m"]),
                  f"touchdown before {lim['short_m']:g} m past the threshold"),
        "lateral": ([y_hi, y_lo], [("upper", L), ("lower", -L)], (y_hi > L) | (y_lo < -L),
                    f"a main gear beyond {L:g} m from the centerline"),
        "sink_rate": ([td["td_sink_rate"]], [("upper", float(lim["sink_rate_max"]))],
                      td["td_sink_rate"] > float(lim["sink_rate_max"]),
                      f"sink rate above {lim['sink_rate_max']:g} m/s"),
        "bank": ([td["td_phi"], td["td_phi"]], [("upper", bank), ("lower", -bank)], np.abs(td["td_phi"]) > bank,
                 f"bank beyond +-{math.degrees(bank):.1f} deg"),
        "pitch": ([np.degrees(td["td_theta"])], [("upper", float(lim["pitch_limit_deg"]))],
                  np.degrees(td["td_theta"]) > float(lim["pitch_limit_deg"]),
                  f"pitch above the tail-strike attitude {float(lim['pitch_limit_deg']):g} deg"),
    }
    rng = np.random.default_rng(SEED)
    risks = {}
    for name, (variables, sides, events, text) in crit.items():
        r = estimate(variables, sides, events, float(lim["alpha"]), int(lim["bootstrap"]), rng)
        r["event"] = text
        risks[name] = r
    weighted = _weighted_risks(table, landed, crit, lim)
    metrics = {
        "x_from_threshold_m": x_thr, "x_cg_from_gpip_m": td["td_x_rwy"], "y_cg_m": td["td_y_rwy"],
        "y_outer_gear_m": np.maximum(np.abs(y_hi), np.abs(y_lo)), "sink_rate_mps": td["td_sink_rate"],
        "phi_deg": np.degrees(td["td_phi"]), "theta_deg": np.degrees(td["td_theta"]),
        "psi_deg": np.degrees(td["td_psi"]), "time_s": td["td_time"]}
    summary = {}
    for name, v in metrics.items():
        if len(v) == 0:
            summary[name] = {"n": 0}
            continue
        summary[name] = {"n": int(len(v)), "mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1
                         else math.nan, "min": float(v.min()), "p05": float(np.percentile(v, 5)),
                         "median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "max": float(v.max())}
    failed = [(int(r), e) for r, s, e in zip(cols["run"], status, table.column("error").to_pylist()) if s != "ok"]
    cases = []
    labels = manifest.get("case_labels") or []
    if labels:
        from ..ssp.scenarios import TABLE2_PAPER, TABLE2_PAPER_SUMMARY
        case_of = cols["case"][landed]
        for i, label in enumerate(labels):
            sel = case_of == i
            row = {"case": label, "runs": int((cols["case"] == i).sum()), "landed": int(sel.sum()),
                   "x_cg_from_gpip_mean": float(td["td_x_rwy"][sel].mean()) if sel.any() else math.nan,
                   "sink_rate_mean": float(td["td_sink_rate"][sel].mean()) if sel.any() else math.nan}
            if label.startswith("table2_") and label[7:].isdigit() and 1 <= int(label[7:]) <= len(TABLE2_PAPER):
                sink, dev = TABLE2_PAPER[int(label[7:]) - 1]
                row["paper_sink_rate"] = sink
                row["paper_x_from_gpip"] = TABLE2_PAPER_SUMMARY["touchdown_mean"] + dev
            cases.append(row)
    params = [p for p, ok in zip(table.column("parameters").to_pylist(), landed) if ok]
    worst = worst_landings(crit, cols["run"][landed], params, int(lim["worst"]))
    impacts = ground_impacts(cols["run"][landed], td, x_thr)
    return {"campaign": manifest.get("name"), "out": str(out), "runs_planned": manifest.get("runs"),
            "runs_stored": int(table.num_rows), "ok": int((status == "ok").sum()), "failed": len(failed),
            "landed": int(landed.sum()), "no_touchdown": int(((status == "ok") & ~cols["landed"].astype(bool)).sum()),
            "limits": {**lim, "bank_limit_rad": bank}, "bank_limit": bank_text, "gpip_from_threshold": gpip_source,
            "risks": risks, "weighted_risks": weighted, "summary": summary, "cases": cases, "failures": failed[:50], "worst": worst,
            "impacts": impacts,
            "_metrics": metrics, "_table": table, "_landed": landed,
            "_half_track": float(data["y_main_gear"])}


def _weighted_risks(table, landed: np.ndarray, crit: dict, lim: dict) -> dict | None:
    """The box risks weighted by turbulence level (weighted_risk.py), where the campaign varies
    the level over at least two of them; None otherwise."""
    if weighted_risk.LEVEL_COLUMN not in table.column_names:
        return None
    levels = table.column(weighted_risk.LEVEL_COLUMN).to_numpy(zero_copy_only=False).astype(float)[landed]
    if len(set(levels.tolist())) < 2:
        return None
    try:
        weights = weighted_risk.weights_for(levels)
    except ValueError as exc:       # a level without a weight (explicit sigmas)
        return {"weights": {}, "risks": {}, "note": f"not estimated: {exc}"}
    rng = np.random.default_rng(SEED + 1)
    try:
        risks = {name: weighted_risk.weighted_estimate(variables, sides, events, levels, weights, _p_kde,
                                                       clopper_pearson, float(lim["alpha"]), int(lim["bootstrap"]),
                                                       rng)
                 for name, (variables, sides, events, _) in crit.items()}
    except ValueError as exc:       # a level with too few landings (a small campaign)
        return {"weights": weights, "risks": {}, "note": f"not estimated: {exc}"}
    return {"weights": weights, "risks": risks}


def worst_landings(crit: dict, runs: np.ndarray, params_json: list[str], count: int) -> list[dict]:
    """The `count` landings closest to a box edge. Each criterion's margin (limit minus value,
    on the side of the limit) is measured in standard deviations of its variable over the
    campaign, so that metres, m/s and degrees compare; a landing's score is its smallest
    margin (negative: outside the box). Each entry lists the run's touchdown margins and
    the parameters that differ between runs (the draws)."""
    n = len(runs)
    if n == 0 or count <= 0:
        return []
    margins = {}
    for name, (variables, sides, _, _) in crit.items():
        worst = np.full(n, np.inf)
        for v, (side, limit) in zip(variables, sides):
            sd = float(np.std(v, ddof=1)) if n > 1 else 0.0
            m = (limit - v) if side == "upper" else (v - limit)
            worst = np.minimum(worst, m / sd if sd > 0 else np.where(m >= 0, np.inf, -np.inf))
        margins[name] = worst
    score = np.min(np.vstack(list(margins.values())), axis=0)
    decoded = [json.loads(p) for p in params_json]
    keys = sorted({k for d in decoded for k in d})
    varying = [k for k in keys if len({json.dumps(d.get(k)) for d in decoded}) > 1 and not k.endswith(".seed")]
    out = []
    for i in np.argsort(score, kind="stable")[:count]:
        out.append({"run": int(runs[i]), "score_sd": float(score[i]),
                    "limiting": min(margins, key=lambda c: margins[c][i]),
                    "margins_sd": {c: float(m[i]) for c, m in margins.items()},
                    "draws": {k: decoded[i].get(k) for k in varying}})
    return out


#: the aircraft FMU's td_contact, by name: which part met the runway plane first
CONTACT_NAMES = {CONTACT_MAIN_GEAR: "main gear", CONTACT_NOSE_GEAR: "nose gear", CONTACT_AIRFRAME: "airframe"}


def ground_impacts(runs: np.ndarray, td: dict, x_thr: np.ndarray) -> list[dict] | None:
    """The landings whose first contact was not a main gear (the nose gear first, or the
    airframe: the CG at the runway plane before either gear), each with its figures; None
    for a store from before the contact was recorded (no td_contact column)."""
    if "td_contact" not in td:
        return None
    out = []
    for i in np.flatnonzero(td["td_contact"] != CONTACT_MAIN_GEAR):
        out.append({"run": int(runs[i]), "contact": CONTACT_NAMES.get(int(td["td_contact"][i]), "?"),
                    "time_s": float(td["td_time"][i]), "x_from_threshold_m": float(x_thr[i]),
                    "x_cg_from_gpip_m": float(td["td_x_rwy"][i]), "y_cg_m": float(td["td_y_rwy"][i]),
                    "sink_rate_mps": float(td["td_sink_rate"][i]), "speed_mps": float(td["td_speed"][i]),
                    "theta_deg": math.degrees(td["td_theta"][i]), "phi_deg": math.degrees(td["td_phi"][i])})
    return out


def _impact_count(impacts: list[dict] | None) -> str:
    if impacts is None:
        return "first contact not recorded"
    kinds = [m["contact"] for m in impacts]
    return f"{kinds.count('nose gear')} of them nose gear first, {kinds.count('airframe')} airframe first"


def _impact_markdown(impacts: list[dict] | None) -> list[str]:
    lines = ["", "## Landings not on the main gear first", ""]
    if impacts is None:
        return lines + ["Not recorded: the store predates the aircraft FMU's td_contact."]
    lines.append(f"{len(impacts)} landings met the runway plane (on or off the runway) first with the nose gear "
                 "or the airframe (the CG at the runway plane before either gear: a dive or a steep bank). The "
                 "run ends there, a recorded outcome counted in every criterion above like any landing (its "
                 "gear position, sink rate and attitude at that first contact); the gear past the threshold is "
                 "the lower main gear's position then.")
    if impacts:
        lines += ["", "| run | first contact | time (s) | gear past threshold (m) | CG past GPIP (m) | CG y (m) | "
                  "sink rate (m/s) | speed (m/s) | pitch (deg) | bank (deg) |", "|---|---|---|---|---|---|---|---|---|---|"]
        lines += [f"| {m['run']} | {m['contact']} | {m['time_s']:.2f} | {m['x_from_threshold_m']:.1f} | "
                  f"{m['x_cg_from_gpip_m']:.1f} | {m['y_cg_m']:.2f} | {m['sink_rate_mps']:.2f} | {m['speed_mps']:.1f} | "
                  f"{m['theta_deg']:.1f} | {m['phi_deg']:.1f} |" for m in impacts]
    return lines


def _fmt_p(p) -> str:
    from ..readable import probability  # "< 1e-12", not "7.17e-139"
    return probability(p)


def _ci(ci) -> str:
    return f"[{_fmt_p(ci[0])}, {_fmt_p(ci[1])}]"


def markdown(a: dict) -> str:
    lim = a["limits"]
    lines = [f"# Campaign {a['campaign']}: touchdown report", "",
             f"Runs: {a['runs_stored']} stored of {a['runs_planned']} planned; {a['ok']} ok, {a['failed']} failed, "
             f"{a['landed']} landed ({_impact_count(a.get('impacts'))}), {a['no_touchdown']} without touchdown "
             "before the stop time.", "",
             f"Threshold: {a['gpip_from_threshold']} before the GPIP. Bank limit: {a['bank_limit']}.", "",
             "## Touchdown-box risk", "",
             f"Estimate: the normal fit where its normality check passes (p >= 0.05), else the kernel "
             f"estimate; intervals {100 * (1 - lim['alpha']):g} % (bootstrap, {lim['bootstrap']} resamples; "
             "empirical: Clopper-Pearson).", "",
             "| criterion | event | estimate | interval | method | normal fit | kde | empirical k/n | "
             "Clopper-Pearson | normality p |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in a["risks"].items():
        norm = ", ".join(_fmt_p(c["p"]) if c["test"] != "n/a" else "n/a" for c in r["normality"])
        kde = _fmt_p(r.get("kde")) + (" (extrapolated)" if r.get("kde_extrapolated") else "")
        lines.append(f"| {name} | {r['event']} | {_fmt_p(r['estimate'])} | {_ci(r['estimate_ci'])} | "
                     f"{r['method']} | {_fmt_p(r.get('normal'))} {_ci(r.get('normal_ci', (math.nan,) * 2))} | "
                     f"{kde} {_ci(r.get('kde_ci', (math.nan,) * 2))} | {r['events']}/{r['n']} | "
                     f"{_ci(r['empirical_ci'])} | {norm} |")
    lines += _weighted_markdown(a)
    lines += ["", "## Touchdown statistics", "", "| quantity | n | mean | std | min | 5 % | median | 95 % | max |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name, s in a["summary"].items():
        if s.get("n", 0) == 0:
            lines.append(f"| {name} | 0 | | | | | | | |")
            continue
        lines.append(f"| {name} | {s['n']} | " + " | ".join(f"{s[k]:.4g}" for k in
                     ("mean", "std", "min", "p05", "median", "p95", "max")) + " |")
    if a["cases"]:
        lines += ["", "## Per case", "", "| case | runs | landed | mean x from GPIP (m) | mean sink rate (m/s) | "
                  "paper x (m) | paper sink rate (m/s) |", "|---|---|---|---|---|---|---|"]
        for c in a["cases"]:
            lines.append(f"| {c['case']} | {c['runs']} | {c['landed']} | {c['x_cg_from_gpip_mean']:.1f} | "
                         f"{c['sink_rate_mean']:.3f} | {c.get('paper_x_from_gpip', float('nan')):.1f} | "
                         f"{c.get('paper_sink_rate', float('nan')):.2f} |")
    if a.get("worst"):
        lines += ["", f"## The {len(a['worst'])} landings closest to a box edge", "",
                  "Margin: distance from the nearest limit in standard deviations of that variable over "
                  "the campaign (negative: outside). Draws: the parameters that differ between runs.", "",
                  "| run | margin (sd) | limiting criterion | draws |", "|---|---|---|---|"]
        for w in a["worst"]:
            draws = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                              for k, v in w["draws"].items())
            lines.append(f"| {w['run']} | {w['score_sd']:.2f} | {w['limiting']} | {draws} |")
    lines += _impact_markdown(a.get("impacts"))
    if a["failures"]:
        lines += ["", "## Failed runs", ""] + [f"- run {r}: {e}" for r, e in a["failures"]]
    lines += ["", "Files: touchdowns.csv (every run), summary.json, hist_*.png, scatter_touchdown.png.", ""]
    return "\n".join(lines)


def _weighted_markdown(a: dict) -> list[str]:
    w = a.get("weighted_risks")
    if not w:
        return []
    levels = sorted(w["weights"])
    lines = ["", "## Touchdown-box risk weighted by turbulence level", "",
             "Beside the estimate above (the campaign's own mixture of turbulence levels), each level weighted "
             "by how often its intensity occurs: MIL-F-8785C probability of exceedance light 1e-2, moderate "
             "1e-3, severe 1e-5; a level stands for the intensities up to the next one; the levels below MIL light "
             "(none, the paper's average and high) share the rest (steepland/campaign/weighted_risk.py). Weights (renormalised over the levels "
             "flown): " + ", ".join(f"level {k} {w['weights'][k]:.3g}" for k in levels) + ". kde interval: "
             "stratified bootstrap; empirical: weighted Clopper-Pearson limits (Bonferroni over the levels).", "",
             "| criterion | weighted kde | interval | weighted empirical | interval | " +
             " | ".join(f"level {k}: events/n, kde" for k in levels) + " |",
             "|---|---|---|---|---|" + "---|" * len(levels)]
    if w.get("note"):
        return lines[:-2] + [w["note"]]
    for name, r in w["risks"].items():
        cells = [f"{r['per_level'][k]['events']}/{r['per_level'][k]['n']}, {_fmt_p(r['per_level'][k]['kde'])}"
                 for k in levels]
        lines.append(f"| {name} | {_fmt_p(r['kde'])} | {_ci(r['kde_ci'])} | {_fmt_p(r['empirical'])} | "
                     f"{_ci(r['empirical_ci'])} | " + " | ".join(cells) + " |")
    return lines


def _plots(a: dict, dest: Path) -> list[Path]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    m, lim = a["metrics"] if "metrics" in a else a["_metrics"], a["limits"]
    bank_deg = math.degrees(lim["bank_limit_rad"])
    spec = [("hist_touchdown_x.png", "x_from_threshold_m", "touchdown (gear) past the threshold, m",
             [lim["short_m"], lim["long_m"]]),
            ("hist_lateral.png", "y_cg_m", "touchdown lateral offset of the CG, m",
             [-lim["lateral_m"], lim["lateral_m"]]),
            ("hist_sink_rate.png", "sink_rate_mps", "sink rate at touchdown, m/s", [lim["sink_rate_max"]]),
            ("hist_bank.png", "phi_deg", "bank angle at touchdown, deg", [-bank_deg, bank_deg])]
    paths = []
    for fname, key, label, limits in spec:
        v = m[key]
        fig = Figure(figsize=(6.4, 4.0))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        if len(v):
            ax.hist(v, bins=min(50, max(5, int(math.sqrt(len(v))))), density=True, alpha=0.6, label="runs")
            if len(v) > 2 and v.std() > 0:
                xs = np.linspace(v.min() - 3 * v.std(), v.max() + 3 * v.std(), 300)
                ax.plot(xs, stats.norm.pdf(xs, v.mean(), v.std(ddof=1)), "k-", lw=1, label="normal fit")
        for L in limits:
            ax.axvline(L, color="r", ls="--", lw=1)
        ax.set_xlabel(label + " (red: limits)")
        ax.set_ylabel("density")
        if len(v):
            ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(dest / fname, dpi=110)
        paths.append(dest / fname)
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.scatter(m["x_from_threshold_m"], m["y_cg_m"], s=8, alpha=0.7, label="CG at touchdown")
    yg = a["_half_track"]
    x0, x1, L = lim["short_m"], lim["long_m"], lim["lateral_m"]
    ax.plot([x0, x1, x1, x0, x0], [-L, -L, L, L, -L], "r-", lw=1, label="box (main gear)")
    ax.plot([x0, x1, x1, x0, x0], [-(L - yg), -(L - yg), L - yg, L - yg, -(L - yg)], "r:", lw=1,
            label="box for the CG (gear half-track inside)")
    ax.set_xlabel("touchdown past the threshold, m")
    ax.set_ylabel("lateral offset from the centerline, m")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(dest / "scatter_touchdown.png", dpi=110)
    paths.append(dest / "scatter_touchdown.png")
    return paths


def _write_csv(a: dict, path: Path) -> None:
    import pyarrow.csv as pacsv
    t = a["_table"]
    keep = [c for c in t.column_names if c != "parameters"]
    pacsv.write_csv(t.select(keep), path)
    from ..units import write_csv_metadata_of
    write_csv_metadata_of(path, t.select(keep).schema)   # the units the Parquet fields carry


def make_report(out: str | Path, dest: str | Path | None = None, limits: dict | None = None) -> dict:
    """Write report.md, summary.json, touchdowns.csv and the PNGs to dest (default OUT/report)."""
    out = Path(out)
    dest = Path(dest) if dest is not None else out / "report"
    dest.mkdir(parents=True, exist_ok=True)
    a = analyse(out, limits)
    text = markdown(a)
    (dest / "report.md").write_text(text)
    _write_csv(a, dest / "touchdowns.csv")
    _plots(a, dest)
    public = {k: v for k, v in a.items() if not k.startswith("_")}
    (dest / "summary.json").write_text(json.dumps(public, indent=1, default=float))
    public["text"] = text
    public["dest"] = str(dest)
    return public
