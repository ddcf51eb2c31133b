"""Quasi-Monte Carlo numbers for the paths of a sensor (or of a ray).

A sensor's k paths are k points of one scrambled Sobol' sequence (SciPy's
:class:`scipy.stats.qmc.Sobol`) in 2 + 2 x bounces dimensions: the first two
place the sensor's hemisphere direction on the Shirley-Chiu square, the next
two the direction of the path's first diffuse bounce, and so on (a ray's
paths use the bounce dimensions only).  For k a power of two the k points
are a (t, m, s)-net, so not only the first directions are
stratified (as with a jittered grid) but every pair of bounce directions
jointly, which lowers the noise of the interreflected light at the same
number of paths.  Each sensor's points get their own random digital shift
(an XOR of the bits), which keeps the net structure and makes every point
uniformly distributed, so the estimate stays unbiased and sensors'
errors are independent.
"""

from __future__ import annotations

import numpy as np

_SCALE = 2.0 ** -32


class PathSequence:
    """Sobol' numbers for ``k`` paths of each of ``n_sensors`` sensors.

    Parameters
    ----------
    k : int
        Paths per sensor.
    dims : int
        Dimensions per path.
    n_sensors : int
    rng : numpy.random.Generator
        Source of the scrambling and of the per-sensor shifts.
    """

    def __init__(self, k: int, dims: int, n_sensors: int, rng: np.random.Generator):
        from scipy.stats import qmc   # about 1 s to import: only the jobs that trace sensors

        m = max(0, int(np.ceil(np.log2(max(k, 1)))))
        sob = qmc.Sobol(d=dims, scramble=True, bits=32, seed=rng)
        points = sob.random_base2(m)[:k]
        # (k dims,) uint32: the points' binary fractions, row-major
        self._table = np.floor(points * 2.0 ** 32).astype(np.uint32).ravel()
        # (n_sensors dims,) uint32: each sensor's digital shift
        self._shift = rng.integers(0, 2 ** 32, size=n_sensors * dims, dtype=np.uint32)
        self.dims = dims

    def uniform(self, path: np.ndarray, sensor: np.ndarray, dim, count: int = 1) -> np.ndarray:
        """Numbers in [0, 1) for paths ``path`` (index within its sensor) of sensors ``sensor``
        in dimensions ``dim`` to ``dim + count - 1`` (``dim`` a scalar or per path), (count, n)."""
        t = path.astype(np.int64) * self.dims + dim
        s = sensor.astype(np.int64) * self.dims + dim
        out = np.empty((count, len(t)))
        for j in range(count):
            np.multiply(self._table.take(t + j) ^ self._shift.take(s + j), _SCALE, out=out[j])
        return out
