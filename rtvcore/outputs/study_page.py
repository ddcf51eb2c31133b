"""One self-contained HTML page per study (``report/index.html``): what a consultant sends.

The summary, compliance and glare tables; the plan, the grid maps, the glare-autonomy maps, the
DGP plots and the fisheye pictures, each with its caption (the captions of
``workflow/report/*.rst``, one home with ``snakemake --report``); and for each lightfield grid a
plan of its points where a click shows that point's annual DGP (day x hour, the largest over its
view directions, banded at the study's DGP thresholds).  Pictures and data are embedded (base64),
so the page opens anywhere, offline.  On load the page checks itself: every picture decoded,
no script error (``<body data-images-ok data-images data-errors>``), and with ``#selftest``
it clicks the first point and checks that the heat map was drawn (``data-selftest``).
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.outputs.report import DARK_COLOUR, DGP_BAND_COLOURS, MONTHS, OFF_SCHEDULE_COLOUR

#: the most hourly DGP values embedded per lightfield grid (point x direction-max x hour, one
#: byte each); a larger grid shows every k-th point and says so
MAX_EMBEDDED_VALUES = 4_000_000
#: DGP stored as a byte: round(DGP x 250), 255 for an hour without a value
DGP_SCALE, NO_VALUE = 250, 255

MONTH_LABELS = "".join(f"<span>{m}</span>" for m in MONTHS)
CAPTIONS = {"plan": "plan.rst", "grid": "grid_plot.rst", "dgp": "dgp_plot.rst",
            "glare_grid": "glare_grid.rst", "images": "images.rst"}

STYLE = """
body{font:14px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1100px;padding:1em 2em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}
p.meta{color:#666;margin-top:0} figure{margin:1.2em 0} figure img{max-width:100%;border:1px solid #ddd}
figcaption{color:#444;font-size:.92em;max-width:900px}
table.rtv{border-collapse:collapse;font-size:13px;margin:.5em 0 1em}
table.rtv th,table.rtv td{border:1px solid #ccc;padding:3px 6px;text-align:right}
table.rtv th{background:#f0f0f0} nav a{margin-right:1em} div.wide{overflow-x:auto}
.explorer{display:flex;gap:1.5em;flex-wrap:wrap;align-items:flex-start}
.explorer svg{border:1px solid #ddd;background:#fafafa} .explorer circle{cursor:pointer}
.explorer circle.sel{stroke:#000;stroke-width:2}
.months{display:flex;width:730px;font-size:11px;color:#555} .months span{flex:1}
.legend span{display:inline-block;width:1em;height:1em;vertical-align:middle;margin:0 .3em 0 1em}
"""

SCRIPT = """
(function(){
  const body = document.body;
  const errors = [];
  window.addEventListener('error', e => { errors.push(String(e.message)); body.dataset.errors = errors.length; });
  function dgpColour(v, bands, thr) {
    for (let i = 0; i < thr.length; i++) if (v < thr[i]) return bands[i];
    return bands[thr.length];
  }
  function draw(grid, k) {
    const g = GRIDS[grid], cv = document.getElementById('heat-' + grid), cx = cv.getContext('2d');
    const raw = atob(g.values[k]);
    cx.fillStyle = OFF; cx.fillRect(0, 0, cv.width, cv.height);
    const w = cv.width / 365, h = cv.height / 24;
    for (let i = 0; i < g.hours.length; i++) {
      const hr = g.hours[i], b = raw.charCodeAt(i);
      cx.fillStyle = b === NO_VALUE ? DARK : dgpColour(b / SCALE, BANDS, g.thresholds);
      cx.fillRect(Math.floor(hr / 24) * w, (hr % 24) * h, Math.ceil(w), Math.ceil(h));
    }
    document.getElementById('label-' + grid).textContent = g.labels[k];
    document.querySelectorAll('#plan-' + grid + ' circle').forEach(
      (c, j) => c.classList.toggle('sel', j === k));
    body.dataset.drawn = (Number(body.dataset.drawn || 0) + 1);
  }
  document.querySelectorAll('svg.points').forEach(svg => {
    const grid = svg.dataset.grid;
    svg.querySelectorAll('circle').forEach((c, j) => c.addEventListener('click', () => draw(grid, j)));
  });
  window.addEventListener('load', () => {
    const imgs = Array.from(document.images);
    body.dataset.images = imgs.length;
    body.dataset.imagesOk = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
    body.dataset.errors = errors.length;
    if (location.hash === '#selftest') {
      const first = document.querySelector('svg.points circle');
      let ok = 'none';
      if (first) {
        first.dispatchEvent(new MouseEvent('click'));
        const cv = document.querySelector('canvas.heat');
        const px = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data;
        const seen = new Set();
        for (let i = 0; i < px.length; i += 4 * 97) seen.add(px[i] + ',' + px[i + 1] + ',' + px[i + 2]);
        ok = seen.size > 1 ? 'ok' : 'blank';
      }
      body.dataset.selftest = ok;
    }
  });
})();
"""


def _caption(captions_dir: Path, key: str) -> str:
    path = captions_dir / CAPTIONS[key]
    if not path.is_file():
        return ""
    return html.escape(" ".join(path.read_text().replace("**", "").replace("``", "").split()))


def _png(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()


def _figure(path: Path, caption: str, title: str) -> str:
    return (f"<figure><img src='{_png(path)}' alt='{html.escape(title)}'>"
            f"<figcaption><b>{html.escape(title)}.</b> {caption}</figcaption></figure>")


def _table(csv: Path, transpose: bool = False) -> str:
    t = pd.read_csv(csv)
    if t.empty:
        return "<p>(none)</p>"
    if transpose:
        key = t.columns[0]
        t = pd.DataFrame({key: list(t.columns[1:]),
                          **{str(r[key]): [r[c] for c in t.columns[1:]] for _, r in t.iterrows()}})
    return "<div class='wide'>" + t.to_html(index=False, float_format=lambda v: f"{v:.2f}",
                                            na_rep="", border=0, classes="rtv") + "</div>"


def _explorer(h5: Path, thresholds: list[float]) -> tuple[str, dict]:
    """The point plan (SVG) and heat-map canvas of one lightfield grid, and its embedded data:
    per point the hourly DGP, the largest over its directions, one byte per hour."""
    import h5py
    with h5py.File(h5, "r") as f:
        dgp = f["dgp"][()]                  # (points, directions, hours)
        hours = f["hours"][()].astype(int)
        pts = f["points"][()]
        grid = str(f.attrs["grid"])
        blinds = str(f.attrs.get("blinds", "open"))
    n = len(pts)
    step = max(1, int(np.ceil(n * len(hours) / MAX_EMBEDDED_VALUES)))
    keep = np.arange(0, n, step)
    worst = np.nanmax(np.where(np.isfinite(dgp[keep]), dgp[keep], -1), axis=1)
    b = np.where(worst < 0, NO_VALUE, np.clip(np.round(worst * DGP_SCALE), 0, NO_VALUE - 1))
    b = b.astype(np.uint8)
    limit = thresholds[len(thresholds) // 2]

    def label(k: int, row: np.ndarray) -> str:
        lit = row[row != NO_VALUE] / DGP_SCALE
        if not len(lit):
            return f"point {k}: no hour with a value"
        return (f"point {k} at ({pts[k, 0]:.2f}, {pts[k, 1]:.2f}, {pts[k, 2]:.2f}) m: "
                f"{100 * np.mean(lit >= limit):.1f} % of its hours with DGP >= {limit:.2f}")
    data = {"hours": hours.tolist(), "thresholds": [float(t) for t in thresholds],
            "values": [base64.b64encode(row.tobytes()).decode() for row in b],
            "labels": [label(int(k), row) for k, row in zip(keep, b)]}
    xy = pts[keep, :2]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    span = max(float((hi - lo).max()), 1e-6)
    size, pad = 360, 14
    sx = (xy - (lo + hi) / 2) / span * (size - 2 * pad) + size / 2    # centred, equal scales
    circles = "".join(f"<circle cx='{x:.1f}' cy='{size - y:.1f}' r='5' fill='#3d6fb4'>"
                      f"<title>point {int(k)}</title></circle>" for (x, y), k in zip(sx, keep))
    note = (f" Every {step}th of its {n} points is shown (the page embeds at most "
            f"{MAX_EMBEDDED_VALUES:,} hourly values per grid)." if step > 1 else "")
    bands = ([f"&lt; {thresholds[0]:.2f}"]
             + [f"{lo_:.2f}-{hi_:.2f}" for lo_, hi_ in zip(thresholds[:-1], thresholds[1:])]
             + [f"&ge; {thresholds[-1]:.2f}"])
    keys = list(zip(DGP_BAND_COLOURS, bands)) + [(DARK_COLOUR, "dark"),
                                                 (OFF_SCHEDULE_COLOUR, "not analysed")]
    legend = "".join(f"<span style='background:{c}'></span>{lab}" for c, lab in keys)
    block = (f"<h3>Lightfield grid {html.escape(grid)}: one point's year</h3>"
             f"<p>Click a point on the plan (x east, y north) for its daylight glare probability by "
             f"day (left to right, January to December) and hour (top to bottom, 0-23 h), the "
             f"largest over its view directions, blinds {html.escape(blinds)}.{note}</p>"
             f"<div class='explorer'><svg class='points' id='plan-{grid}' data-grid='{grid}' "
             f"width='{size}' height='{size}'>{circles}</svg><div><canvas class='heat' "
             f"id='heat-{grid}' width='730' height='240'></canvas><div class='months'>{MONTH_LABELS}</div>"
             f"<p id='label-{grid}'>"
             f"(no point chosen)</p><p class='legend'>{legend}</p></div></div>")
    return block, {grid: data}


def study_page(out_dir: Path, captions_dir: Path, title: str, thresholds: list[float],
               grid_plots=(), dgp_plots=(), glare_grid_plots=(), glare_grid_h5=()) -> str:
    """The page's HTML for the study whose results are in ``out_dir``.

    Parameters
    ----------
    out_dir : the study's results folder (summary.csv, plots/, report/images/, glare_grids/)
    captions_dir : the folder of the figure captions (workflow/report)
    title : the study's name
    thresholds : (k,) the configured DGP thresholds, ascending
    grid_plots, dgp_plots, glare_grid_plots, glare_grid_h5 : the study's files of each kind
        (the workflow's own lists: a file left from a removed grid or view is not shown)
    """
    out = Path(out_dir)
    thresholds = sorted(float(t) for t in thresholds)
    cap = lambda key: _caption(Path(captions_dir), key)  # noqa: E731
    parts, nav = [], []

    def section(anchor: str, heading: str, body: str) -> None:
        if body:
            nav.append(f"<a href='#{anchor}'>{heading}</a>")
            parts.append(f"<h2 id='{anchor}'>{heading}</h2>{body}")

    tables = ""
    for name, heading, transpose in (
            ("summary.csv", "LM-83 summary per grid", False),
            ("compliance.csv", "Compliance per grid: LEED v4.1 EQ Daylight option 1, EN 17037", True),
            ("glare_summary.csv", "Annual glare per view direction", False),
            ("glare_grid_summary.csv", "Glare autonomy per lightfield grid", False)):
        if (out / name).is_file():
            tables += f"<h3>{heading}</h3>{_table(out / name, transpose)}"
    section("tables", "Tables", tables + "<p>Columns: docs/outputs.md.</p>" if tables else "")
    plots = out / "plots"
    if (plots / "plan.png").is_file():
        section("plan", "Plan", _figure(plots / "plan.png", cap("plan"), "Plan"))
    section("grids", "Illuminance grids", "".join(
        _figure(p, cap("grid"), f"Grid {p.stem[5:]}") for p in map(Path, grid_plots)))
    section("glare", "Glare at the views", "".join(
        _figure(p, cap("dgp"), f"View {p.stem[4:]}") for p in map(Path, dgp_plots)))
    data: dict = {}
    glare_grids = "".join(_figure(p, cap("glare_grid"), f"Glare autonomy, grid {p.stem[11:]}")
                          for p in map(Path, glare_grid_plots))
    for h5 in map(Path, glare_grid_h5):
        block, d = _explorer(h5, thresholds)
        glare_grids += block
        data.update(d)
    section("glare-grids", "Lightfield grids", glare_grids)
    pics = sorted((out / "report" / "images").glob("*.png"))
    section("images", "Fisheye pictures", "".join(_figure(p, cap("images"), p.stem) for p in pics))
    consts = (f"const GRIDS = {json.dumps(data)}; const BANDS = {json.dumps(DGP_BAND_COLOURS)}; "
              f"const OFF = '{OFF_SCHEDULE_COLOUR}'; const DARK = '{DARK_COLOUR}'; "
              f"const SCALE = {DGP_SCALE}; const NO_VALUE = {NO_VALUE};")
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}: daylight study</title><style>{STYLE}</style></head>"
            f"<body><h1>{html.escape(title)}</h1><p class='meta'>Daylight study made with rtvcore; "
            f"files and columns: docs/outputs.md.</p><nav>{''.join(nav)}</nav>{''.join(parts)}"
            f"<script>{consts}{SCRIPT}</script></body></html>")
