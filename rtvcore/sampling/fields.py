"""The sampled lightfield data of one point: the sky field and the sun fields.

The samplers (:mod:`rtvcore.sampling.samplers`) make them and the store
(:mod:`rtvcore.sampling.lightfield`) writes, reads and evaluates them; neither imports the other
for them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rtvcore.sampling import cellmap
from rtvcore.sampling.cellmap import Leaves
from rtvcore.geometry.mapping import sphere_to_square, square_to_sphere

#: kind of a sun-field sample: a view-layer leaf, or a sample of the directly seen disc's cone
KIND_REFLECTED, KIND_DIRECT = 0, 1


@dataclass
class SkyField:
    """Sky lightfield of one point: directions (n, 3), coefficients (n, p) CSR float32, levels (n,)."""

    directions: np.ndarray
    coefficients: np.ndarray
    level: np.ndarray
    rays: int = 0


@dataclass
class SunField:
    """Sun lightfield of one point and one sun, in layers, per unit direct-normal illuminance.

    Attributes
    ----------
    view : Leaves
        The part seen along specular view paths (sunlit surfaces seen directly, through
        glass or in mirrors, and the sun's mirror images): the non-zero leaves of the
        adaptive sampler's cell partition (:mod:`rtvcore.sampling.cellmap`) with ``base`` and
        ``top`` its level-0 resolution and finest level; radiance [1/sr].
    scatter : (2 r, r) float32
        The sun scattered on the way (after a diffuse or rough bounce), on a uniform
        grid of the double square (row-major cells), radiance [1/sr].
    cone_directions : (c, 3) float32, cone_values : (c,) float32, cone_omega : (c,) float32
        The directly seen disc, sampled in a small cone about the sun (only when asked
        for; the workflow uses each hour's own disc instead), radiance and solid angle [sr].
    """

    view: Leaves
    scatter: np.ndarray
    base: int
    top: int
    cone_directions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    cone_values: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    cone_omega: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    rays: int = 0

    @property
    def view_directions(self) -> np.ndarray:
        """Centres of the view leaves, (m, 3) float64."""
        uv = np.zeros((len(self.view.level), 2))
        for lev in np.unique(self.view.level):
            sel = self.view.level == lev
            uv[sel] = cellmap.cell_centres(self.view.index[sel], self.base, int(lev))
        return square_to_sphere(uv) if len(uv) else np.zeros((0, 3))

    @property
    def directions(self) -> np.ndarray:
        """View leaf centres and cone directions, (m + c, 3) float32."""
        return np.concatenate([self.view_directions, self.cone_directions]).astype(np.float32)

    @property
    def values(self) -> np.ndarray:
        """View leaf and cone radiance, (m + c,) float32 (order of :attr:`directions`)."""
        return np.concatenate([self.view.value, self.cone_values]).astype(np.float32)

    @property
    def kind(self) -> np.ndarray:
        """KIND_REFLECTED for view leaves, KIND_DIRECT for cone samples, (m + c,) int8."""
        return np.concatenate([np.full(len(self.view.value), KIND_REFLECTED, np.int8),
                               np.full(len(self.cone_values), KIND_DIRECT, np.int8)])

    def scatter_at(self, directions: np.ndarray) -> np.ndarray:
        """The scattered layer along directions (its grid cell), (n,) float64."""
        return self.scatter.ravel()[cellmap.direction_cells(directions, self.scatter.shape[1])].astype(np.float64)

    def radiance(self, directions: np.ndarray) -> np.ndarray:
        """View and scattered layers along directions (no direct disc), (n,) float64."""
        uv = sphere_to_square(np.asarray(directions, dtype=np.float64))
        return cellmap.lookup(self.view, self.base, self.top, uv) + self.scatter_at(directions)
