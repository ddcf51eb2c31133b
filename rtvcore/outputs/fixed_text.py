"""Numbers as fixed-point text, the bytes ``np.savetxt(fmt="%.Nf")`` writes, without its loop.

``np.savetxt`` formats a value at a time in Python (about 1 s per 1000 points x 3650 hours for a
honeybee ``.ill`` file); :func:`fixed_point_text` builds the same characters with array
operations: each value rounded exactly as printf rounds it (integer arithmetic on the double's
mantissa, ties to even) to a count of ``10**-decimals``, its digits taken by division, the
leading zeros and signs masked out.  NaN, inf, values of 1e14 and more (MAX_DIGITS) and more
than 3 decimals go through Python's ``%`` operator, so the bytes equal ``savetxt``'s for every input.
"""

from __future__ import annotations

import numpy as np

#: digits of the integer part handled by the array path (larger values go through Python)
MAX_DIGITS = 15


def fixed_point_text(a: np.ndarray, decimals: int = 2, delimiter: str = " ") -> bytes:
    """The rows of ``a`` as ``"%.{decimals}f"`` text, values joined by ``delimiter``, each row
    ended by a newline: the bytes ``np.savetxt(f, a, fmt=..., delimiter=...)`` writes.

    Parameters
    ----------
    a : (n, m) float array (any float dtype; formatted as float64, as ``savetxt`` does)
    decimals : int, digits after the point (>= 1)
    delimiter : str, between the values of a row (one ASCII character)

    Returns
    -------
    bytes, n lines of m values
    """
    x = np.asarray(a, dtype=np.float64)
    if x.ndim != 2 or decimals < 1 or len(delimiter.encode()) != 1:
        raise ValueError("fixed_point_text: a (n, m) array, decimals >= 1, a one-byte delimiter")
    n, m = x.shape
    if m == 0:
        return b"\n" * n
    ends = np.full(m, ord(delimiter), dtype=np.uint8)
    ends[-1] = ord("\n")
    rows = max(1, BLOCK_VALUES // m)
    return b"".join(_block_text(x[i:i + rows].ravel(), np.tile(ends, len(x[i:i + rows])), decimals)
                    for i in range(0, n, rows))


#: values formatted per block (bounds the temporary arrays to some 100 MB)
BLOCK_VALUES = 1 << 20
#: 10, 100, ...: the integer part's digit count by search
_POWERS = 10 ** np.arange(1, MAX_DIGITS, dtype=np.int64)


def _rounded(flat: np.ndarray, decimals: int) -> np.ndarray:
    """|values| (k,) float64 rounded to integer counts of ``10**-decimals`` as printf rounds
    them: the exact binary value, ties to even; (k,) int64.

    The float product is within half an ulp of the exact value, so ``rint`` of it is right
    except within a few ulps of a half unit.  There, a finite double is ``mant * 2**-shift``
    exactly (``mant`` < 2**53), so ``|x| * 10**d`` is the integer ``mant * 10**d`` (< 2**63 for
    d <= 3) shifted right: its floor and remainder are exact.
    """
    scaled = np.abs(flat) * 10.0 ** decimals
    q = np.rint(scaled).astype(np.int64)
    near = np.flatnonzero(np.abs(scaled - np.floor(scaled) - 0.5) <= 4 * np.finfo(np.float64).eps * scaled)
    if len(near) == 0:
        return q
    mant, exp = np.frexp(np.abs(flat[near]))
    mant = np.ldexp(mant, 53).astype(np.int64) * 10 ** decimals
    shift = 53 - exp.astype(np.int64)      # 1..62 here: |x| * 10**d >= 0.5 and < _POWERS[-1]
    one = np.left_shift(np.int64(1), shift)
    qn = mant >> shift
    rem, half = mant & (one - 1), one >> 1
    q[near] = qn + ((rem > half) | ((rem == half) & ((qn & 1) == 1)))
    return q


def _digits(chars: np.ndarray, a: int, b: int, v: np.ndarray) -> None:
    """Write the decimal digits of ``v`` (k,) into the columns ``a:b`` of ``chars`` (k, w),
    zero-padded on the left."""
    zero = v.dtype.type(ord("0"))
    for j in range(b - 1, a - 1, -1):
        v, d = np.divmod(v, 10)
        chars[:, j] = d + zero


def _block_text(flat: np.ndarray, ends: np.ndarray, decimals: int) -> bytes:
    """Values (k,) float64, each followed by its end byte (k,) uint8, as fixed-point text."""
    if decimals > 3 or not np.isfinite(flat).all() or np.abs(flat).max() >= _POWERS[-1]:
        # outside the exact integer path (or NaN / inf): Python's % operator, value by value
        fmt = f"%.{decimals}f"
        return b"".join((fmt % v).encode() + bytes([e]) for v, e in zip(flat, ends))
    q = _rounded(flat, decimals)
    whole, frac = np.divmod(q, 10 ** decimals)
    n_int = np.searchsorted(_POWERS, whole, side="right") + 1
    w_int = int(n_int.max()) + 1                                # one column for a sign
    width = w_int + 1 + decimals + 1                            # sign, digits, point, fraction, end
    if whole.max() < 2 ** 31:
        whole, frac = whole.astype(np.int32), frac.astype(np.int32)
    chars = np.empty((len(flat), width), dtype=np.uint8)
    _digits(chars, 1, w_int, whole)                             # the integer digits
    chars[:, 0] = ord("-")
    chars[:, w_int] = ord(".")
    _digits(chars, w_int + 1, w_int + 1 + decimals, frac)
    chars[:, -1] = ends
    keep = np.ones((len(flat), width), dtype=bool)
    keep[:, :w_int] = np.arange(w_int)[None, :] >= (w_int - n_int)[:, None]  # digits, not padding
    keep[:, 0] = np.signbit(flat)                               # "-0.00" as printf writes it
    return chars[keep].tobytes()
