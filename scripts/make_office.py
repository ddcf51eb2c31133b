"""Write the embedded default study's scene, config/scene/office.rad.

A 12 m x 8 m x 3 m open-plan office (x east, y north, origin at the south
west corner, floor at z = 0): a ribbon window on the south facade with
mullions and exterior horizontal louvers, a window on the west facade
without shading, a translucent (trans) skylight in a well, a polished metal
column, desks and fabric partitions.  Walls and ceiling are Radiance
polygons with their openings as holes joined by seams.

Run ``python scripts/make_office.py`` to regenerate the file.
"""

from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent.parent / "config" / "scene" / "office.rad"

MATERIALS = """\
# ---- materials (reflectances typical of an office, glazing Tn = 0.88)
void plastic floor_mat
0
0
5 0.20 0.20 0.20 0 0

void plastic wall_mat
0
0
5 0.55 0.55 0.55 0 0

void plastic ceiling_mat
0
0
5 0.80 0.80 0.80 0 0

void plastic desk_mat
0
0
5 0.45 0.40 0.35 0.02 0.05

void plastic partition_mat
0
0
5 0.35 0.35 0.38 0 0

void plastic frame_mat
0
0
5 0.30 0.30 0.30 0 0

void plastic louver_mat
0
0
5 0.60 0.60 0.60 0.03 0.10

# polished metal cladding: a specular reflector of the sun
void metal column_metal
0
0
5 0.85 0.85 0.85 0.95 0.0

# clear double glazing, normal transmittance 0.88 (transmissivity 0.96)
void glass glass_south
0
0
3 0.96 0.96 0.96

void alias glass_west glass_south

# translucent skylight panel: 60 % diffuse transmission
void trans skylight_trans
0
0
7 0.85 0.85 0.85 0 0 0.6 0
"""


def poly(mod, name, pts):
    pts = np.asarray(pts, dtype=float)
    body = "\n".join("  " + " ".join(f"{v:.4f}" for v in p) for p in pts)
    return f"{mod} polygon {name}\n0\n0\n{3 * len(pts)}\n{body}\n"


def newell(pts):
    pts = np.asarray(pts, float)
    return np.cross(pts, np.roll(pts, -1, 0)).sum(0)


def oriented(pts, normal):
    pts = [list(p) for p in pts]
    return pts if newell(pts) @ np.asarray(normal, float) > 0 else pts[::-1]


def with_hole(outer, hole, normal):
    """Outline and a hole joined by a seam, front side facing ``normal``."""
    o = oriented(outer, normal)
    h = oriented(hole, -np.asarray(normal, float))
    return o + [o[0], h[0]] + h[1:] + [h[0]]


def box(mod, name, lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    faces = {
        "bottom": ([[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]]),
        "top": ([[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]),
        "south": ([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]]),
        "north": ([[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]]),
        "west": ([[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]]),
        "east": ([[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]]),
    }
    return "".join(poly(mod, f"{name}.{k}", v) for k, v in faces.items())


def main():
    W, D, H = 12.0, 8.0, 3.0
    parts = [MATERIALS, "\n# ---- room\n"]
    parts.append(poly("floor_mat", "floor", oriented([[0, 0, 0], [W, 0, 0], [W, D, 0], [0, D, 0]], [0, 0, 1])))
    sky = [[5, 5, H], [7, 5, H], [7, 7, H], [5, 7, H]]
    parts.append(poly("ceiling_mat", "ceiling",
                      with_hole([[0, 0, H], [W, 0, H], [W, D, H], [0, D, H]], sky, [0, 0, -1])))
    # south wall: ribbon window x 0.5..11.5, z 0.9..2.6
    south_win = [[0.5, 0, 0.9], [11.5, 0, 0.9], [11.5, 0, 2.6], [0.5, 0, 2.6]]
    parts.append(poly("wall_mat", "wall_south",
                      with_hole([[0, 0, 0], [W, 0, 0], [W, 0, H], [0, 0, H]], south_win, [0, 1, 0])))
    parts.append(poly("glass_south", "window_south", oriented(south_win, [0, 1, 0])))
    # west wall: window y 2..6, z 0.9..2.4
    west_win = [[0, 2, 0.9], [0, 6, 0.9], [0, 6, 2.4], [0, 2, 2.4]]
    parts.append(poly("wall_mat", "wall_west",
                      with_hole([[0, 0, 0], [0, D, 0], [0, D, H], [0, 0, H]], west_win, [1, 0, 0])))
    parts.append(poly("glass_west", "window_west", oriented(west_win, [1, 0, 0])))
    parts.append(poly("wall_mat", "wall_north", oriented([[0, D, 0], [W, D, 0], [W, D, H], [0, D, H]], [0, -1, 0])))
    parts.append(poly("wall_mat", "wall_east", oriented([[W, 0, 0], [W, D, 0], [W, D, H], [W, 0, H]], [-1, 0, 0])))
    # skylight well (0.5 m deep) and its translucent panel
    parts.append("\n# ---- skylight\n")
    top = H + 0.5
    for i, (a, b) in enumerate(zip(sky, sky[1:] + sky[:1])):
        a_up, b_up = [a[0], a[1], top], [b[0], b[1], top]
        centre = np.array([6.0, 6.0])
        mid = (np.array(a[:2]) + np.array(b[:2])) / 2
        inward = np.r_[centre - mid, 0]
        parts.append(poly("wall_mat", f"skylight_well.{i}", oriented([a, b, b_up, a_up], inward)))
    parts.append(poly("skylight_trans", "skylight", oriented([[5, 5, top], [7, 5, top], [7, 7, top], [5, 7, top]], [0, 0, -1])))
    # mullions of the south window
    parts.append("\n# ---- mullions and louvers (south)\n")
    for k, x in enumerate(np.arange(2.5, 11.0, 2.0)):
        parts.append(box("frame_mat", f"mullion.{k}", [x - 0.03, -0.05, 0.9], [x + 0.03, 0.05, 2.6]))
    # exterior horizontal louvers: 0.30 m deep, every 0.35 m
    for k, z in enumerate(np.arange(1.05, 2.61, 0.35)):
        parts.append(box("louver_mat", f"louver.{k}", [0.3, -0.45, z - 0.01], [11.7, -0.15, z + 0.01]))
    # furniture
    parts.append("\n# ---- desks, partitions, metal column\n")
    k = 0
    for x0 in (1.5, 4.5, 8.5):
        for y0 in (1.5, 4.6):
            parts.append(box("desk_mat", f"desk.{k}", [x0, y0, 0.70], [x0 + 1.6, y0 + 0.8, 0.73]))
            parts.append(box("partition_mat", f"partition.{k}", [x0, y0 + 0.8, 0.0],
                             [x0 + 1.6, y0 + 0.83, 1.2]))
            k += 1
    parts.append("column_metal cylinder column\n0\n0\n7 10.5 6.5 0 10.5 6.5 3.0 0.2\n")
    OUT.write_text("# Embedded default study: open-plan office, written by scripts/make_office.py\n"
                   + "".join(parts))


if __name__ == "__main__":
    main()
