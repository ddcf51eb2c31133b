from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED = REPO.parent / "shared"
EPW_TMY3 = REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"
EPW_PVGIS = REPO / "config" / "weather" / "pvgis_tmy_45.000_8.000_2005_2016.epw"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def office_scene():
    from rtvcore.scene.model import compile_scene

    return compile_scene([str(REPO / "config" / "scene" / "office.rad")])


def three_skies(sky):
    """Patch luminances (p, 3) of a clear (June, strongest beam), an intermediate (about half
    the year's largest beam, bright diffuse) and an overcast hour (no beam, brightest diffuse)."""
    import numpy as np
    clear = int(np.argmax(sky.direct_normal * (sky.month == 6)))
    overcast = int(np.argmax(sky.diffuse_horizontal * (sky.direct_normal == 0)))
    mid = int(np.argmin(np.abs(sky.direct_normal - 0.5 * sky.direct_normal.max())
                        + 1e9 * (sky.diffuse_horizontal < 20000)))
    return sky.patch_luminance[[clear, mid, overcast]].astype(np.float64).T


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


BOX_ROOM = """
void plastic white
0
0
5 0.5 0.5 0.5 0 0
void glass clear
0
0
3 0.96 0.96 0.96
white polygon floor
0
0
12 0 0 0  0 4 0  4 4 0  4 0 0
"""
