"""The error of a representative sun instead of the hour's exact sun, at a workstation view.

Usage: python benchmarks/bench_sun_map.py [--hours 12] [--view 1]

For sunny analysis hours spread over the year, the view's Ev and DGP are
computed twice from the same sky lightfield: with the sun lightfield of the
hour's representative view sun (6 deg spacing, what the workflow uses) and
with a sun lightfield sampled for the hour's exact sun direction; both with
the hour's own sun disc for the direct view (as the workflow integrates), so
the difference is the representative sun's reflected and scattered light.
Prints the per-hour values and the mean and largest differences.
"""

from __future__ import annotations

import argparse

import numpy as np


from default_study import DefaultStudy

from rtvcore.metrics.annual_glare import hourly_view_metrics
from rtvcore.engine import make_engine
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.sampling.lightfield import make_point_lightfield
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.sampling.samplers import sample_sky, sample_sun
from rtvcore.settings.presets import PRESETS
from rtvcore.sky.annual import view_suns



def metrics(lf, key, sky, h, vd, vu, disc):
    """Ev and DGP at hour h with sun field ``key`` for the reflected sun and the hour's own
    disc (transmittance, visible share) for the direct view, as the workflow integrates."""
    d, om, coef, sval = lf.view_sphere(key, direct=False)
    lum = coef @ sky.patch_luminance[h].astype(np.float64) + sval * sky.direct_normal[h]
    t, vis = disc
    hour_disc = (sky.sun_direction[h][None], np.array([vis * SUN_SOLID_ANGLE]),
                 np.array([sky.direct_normal[h] * t / SUN_SOLID_ANGLE]))
    m = hourly_view_metrics(d, om, lum[:, None], vd, vu, disc=hour_disc)
    return m["ev"][0], m["dgp"][0]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=int, default=12)
    ap.add_argument("--view", type=int, default=1)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, scene, sky = study.cfg, study.scene, study.sky
    suns = view_suns(sky, PRESETS["default"].view_sun_spacing)
    eng = make_engine("embree", scene, engine_settings(cfg))
    ls = lightfield_settings(cfg)
    views = study.views
    i = args.view
    point, vu = views.positions[i], views.up[i]
    lf = make_point_lightfield("v", point, sample_sky(eng, point, ls))
    sunny = np.flatnonzero(sky.analysis & (sky.direct_normal > 20000))
    hours = sunny[np.linspace(0, len(sunny) - 1, args.hours).astype(int)]
    rows = []
    for h in hours:
        rep = int(suns.hour_sun[h])
        lf.suns = {0: sample_sun(eng, point, suns.directions[rep], lf.sky, ls),
                   1: sample_sun(eng, point, sky.sun_direction[h], lf.sky, ls)}
        t, vis = eng.disc_view(point, sky.sun_direction[h][None])
        for vd in views.directions[views.direction_view == i]:
            (ev_r, dgp_r), (ev_e, dgp_e) = (metrics(lf, 0, sky, h, vd, vu, (t[0], vis[0])),
                                            metrics(lf, 1, sky, h, vd, vu, (t[0], vis[0])))
            rows.append((h, suns.hour_error[h], ev_r, ev_e, dgp_r, dgp_e))
    r = np.array(rows)
    print(f"view {views.names[i]}: representative (6 deg) against exact sun, {len(hours)} sunny hours")
    print(f"{'hour':>5} {'map err [deg]':>13} {'Ev rep':>9} {'Ev exact':>9} {'DGP rep':>8} {'DGP exact':>9}")
    for h, e, a, b, c, d in rows:
        print(f"{int(h):>5} {e:>13.2f} {a:>9.0f} {b:>9.0f} {c:>8.3f} {d:>9.3f}")
    rel = np.abs(r[:, 2] / r[:, 3] - 1)
    dd = np.abs(r[:, 4] - r[:, 5])
    print(f"Ev relative difference: mean {100 * rel.mean():.1f} %, max {100 * rel.max():.1f} %; "
          f"DGP difference: mean {dd.mean():.3f}, max {dd.max():.3f}")


if __name__ == "__main__":
    main()
