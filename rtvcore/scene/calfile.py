"""Radiance's function-file language (``.cal``), parsed and evaluated over arrays of rays.

A function file is a list of definitions ``name = expr;`` (or ``name : expr;``, a constant)
and ``name(a, b) = expr;``, with ``{ nested comments }``.  Expressions have ``+ - * / ^``
(``^`` right-associative and below unary minus, as ``calcomp`` parses it), parentheses,
numbers and calls; a function's parameter may name another function (``v1(2)`` calls what
the caller passed as ``v1``).  What the language's library and Radiance's ``rayinit.cal``
provide is built in: ``if`` (true where the condition is > 0), ``select``, ``floor``,
``ceil``, ``sqrt``, ``exp``, ``log``, ``log10``, the trigonometric functions, ``rand``,
``erf``, ``erfc``, ``hermite``, ``arg(n)`` and ``A1`` .. ``A10``, ``abs``, ``sgn``, ``sq``,
``max``, ``min``, ``bound``, ``clip``, ``noneg``, ``and``, ``or``, ``not``, ``inside``,
``frac``, ``mod``, ``tri``, ``linterp``, ``dot``, ``cross``, ``D(i)``, ``N(i)``, ``P(i)``,
``PI``, ``DEGREE``, ``FTINY`` and the robust ``Acos`` ``Asin`` ``Atan2`` ``Exp`` ``Sqrt``.
The noise functions are not (a material that uses them is refused, naming it).

Every value is an array over the rays a material is evaluated for: ``if`` evaluates both
branches and picks per ray; as in ``calcomp``, a library function's domain error and a
division by zero give 0.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from rtvcore.errors import InputError

_TOKEN = re.compile(r"""
    (?P<num>(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_.`]*)
  | (?P<op>[-+*/^(),=:;])
  | (?P<space>\s+)
""", re.VERBOSE)

#: the library functions and their argument counts (-1: any)
_LIBRARY = {
    "if": 3, "select": -1, "floor": 1, "ceil": 1, "sqrt": 1, "exp": 1, "log": 1, "log10": 1,
    "sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2, "rand": 1,
    "erf": 1, "erfc": 1, "hermite": 5, "arg": 1,
    "abs": 1, "sgn": 1, "sq": 1, "max": 2, "min": 2, "bound": 3, "clip": 1, "noneg": 1,
    "and": 2, "or": 2, "not": 1, "inside": 3, "frac": 1, "mod": 2, "tri": 2, "linterp": 3,
    "Acos": 1, "Asin": 1, "Atan2": 2, "Exp": 1, "Sqrt": 1, "noop": 1,
}
_UNSUPPORTED = ("noise3", "noise3a", "noise3b", "noise3c", "fnoise3", "turbulence",
                "turbulencea", "turbulenceb", "turbulencec", "nrand", "unif2norm")
#: definitions of rayinit.cal that take function arguments or name the ray's vectors
_PRELUDE = """
D(i) = select(i, Dx, Dy, Dz); N(i) = select(i, Nx, Ny, Nz); P(i) = select(i, Px, Py, Pz);
dot(a, b) = a(1)*b(1) + a(2)*b(2) + a(3)*b(3);
cross(i, a, b) = select(i, a(2)*b(3) - a(3)*b(2), a(3)*b(1) - a(1)*b(3), a(1)*b(2) - a(2)*b(1));
PI : 3.14159265358979323846; DEGREE : PI/180; FTINY : 1e-7;
AC = arg(0); A1 = arg(1); A2 = arg(2); A3 = arg(3); A4 = arg(4); A5 = arg(5);
A6 = arg(6); A7 = arg(7); A8 = arg(8); A9 = arg(9); A10 = arg(10);
"""
#: how deep definitions may refer to each other (a recursive definition is refused past it)
MAX_DEPTH = 200


@dataclass(frozen=True)
class Definition:
    """``name(params) = expr``; ``params`` is None for a variable."""

    params: tuple[str, ...] | None
    expr: tuple
    where: str


def _tokens(text: str, where: str) -> list[tuple[str, str, int]]:
    """(kind, text, line) of each token, comments ``{ }`` (nested) dropped."""
    out, depth, line, i = [], 0, 1, 0
    while i < len(text):
        c = text[i]
        if c == "{":
            depth += 1
            i += 1
            continue
        if c == "}":
            depth = max(0, depth - 1)
            i += 1
            continue
        if depth:
            line += c == "\n"
            i += 1
            continue
        m = _TOKEN.match(text, i)
        if m is None:
            raise InputError(f"function file: unexpected character {c!r}", where, line)
        kind = m.lastgroup
        if kind != "space":
            out.append((kind, m.group(), line))
        line += m.group().count("\n")
        i = m.end()
    return out


class _Parser:
    def __init__(self, tokens, where: str):
        self.t, self.i, self.where = tokens, 0, where

    def peek(self, k: int = 0):
        j = self.i + k
        return self.t[j] if j < len(self.t) else ("end", "", self.t[-1][2] if self.t else 1)

    def take(self, text: str | None = None):
        tok = self.peek()
        if text is not None and tok[1] != text:
            raise InputError(f"function file: expected '{text}', found '{tok[1] or 'the end'}'",
                             self.where, tok[2])
        self.i += 1
        return tok

    def definitions(self) -> dict[str, Definition]:
        defs = {}
        while self.peek()[0] != "end":
            if self.peek()[1] == ";":
                self.take()
                continue
            kind, name, line = self.take()
            if kind != "name":
                raise InputError(f"function file: a definition starts with a name, found '{name}'",
                                 self.where, line)
            params = None
            if self.peek()[1] == "(":
                self.take()
                params = []
                while True:
                    k, p, ln = self.take()
                    if k != "name":
                        raise InputError(f"function file: '{name}' has a parameter '{p}' that "
                                         "is not a name", self.where, ln)
                    params.append(p)
                    if self.take()[1] == ")":
                        break
                    self.i -= 1
                    self.take(",")
                params = tuple(params)
            op = self.take()
            if op[1] not in ("=", ":"):
                raise InputError(f"function file: expected '=' or ':' after '{name}', found "
                                 f"'{op[1] or 'the end'}'", self.where, op[2])
            defs[name] = Definition(params, self.expression(), f"{self.where}:{line}")
            if self.peek()[0] != "end":
                self.take(";")
        return defs

    def _left(self, ops: tuple[str, ...], operand):
        """Left-associative ``operand (op operand)*`` for the operators ``ops``."""
        node = operand()
        while self.peek()[1] in ops:
            op = self.take()[1]
            node = ("bin", op, node, operand())
        return node

    def expression(self):
        return self._left(("+", "-"), self.term)

    def term(self):
        return self._left(("*", "/"), self.power)

    def power(self):
        base = self.unary()
        if self.peek()[1] == "^":
            self.take()
            return ("bin", "^", base, self.power())
        return base

    def unary(self):
        if self.peek()[1] in ("-", "+"):
            op = self.take()[1]
            inner = self.unary()
            return ("neg", inner) if op == "-" else inner
        return self.atom()

    def atom(self):
        kind, text, line = self.take()
        if kind == "num":
            return ("num", float(text))
        if text == "(":
            node = self.expression()
            self.take(")")
            return node
        if kind == "name":
            if text in _UNSUPPORTED:
                raise InputError(f"function file: '{text}' (Radiance's noise functions) is not "
                                 "supported by the Embree engine; with engine: radiance, "
                                 "Radiance evaluates it", self.where, line)
            if self.peek()[1] == "(":
                self.take()
                args = []
                if self.peek()[1] != ")":
                    args.append(self.expression())
                    while self.peek()[1] == ",":
                        self.take()
                        args.append(self.expression())
                self.take(")")
                return ("call", text, tuple(args), line)
            return ("var", text, line)
        raise InputError(f"function file: unexpected '{text or 'end of text'}'", self.where, line)


def parse(text: str, where: str = "<expression>") -> dict[str, Definition]:
    """The definitions of function-file ``text``; ``where`` names it in errors."""
    return _Parser(_tokens(text, where), where).definitions()


def parse_expression(text: str, where: str = "<expression>") -> tuple:
    """One expression (a material's string argument such as ``RTAU*tR_clear``)."""
    p = _Parser(_tokens(text, where), where)
    node = p.expression()
    if p.peek()[0] != "end":
        raise InputError(f"expression '{text}': unexpected '{p.peek()[1]}'", where)
    return node


_PRELUDE_DEFS = parse(_PRELUDE, "<rayinit>")


def _safe(values) -> np.ndarray:
    """calcomp's rule: a domain or range error gives 0."""
    v = np.asarray(values, dtype=np.float64)
    return np.where(np.isfinite(v), v, 0.0)


class Evaluator:
    """Evaluates definitions over n rays.

    Parameters
    ----------
    definitions : dict of Definition, the function files' (later files override earlier)
    variables : dict of name -> (n,) float or float, what Radiance provides (Dx, Rdot, ...)
    args : sequence of float, the material's real arguments (``arg(n)``)
    n : int, the number of rays
    """

    def __init__(self, definitions: dict[str, Definition], variables: dict, args, n: int):
        self.defs = {**_PRELUDE_DEFS, **definitions}
        self.vars = {k: np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)) for k, v in variables.items()}
        self.args = np.asarray([float(len(args)), *args], dtype=np.float64)
        self.n = n
        self._cache: dict[str, np.ndarray] = {}
        self._depth = 0

    def value(self, name: str) -> np.ndarray:
        """The variable ``name``, (n,) float64."""
        return self._variable(name, "<material>", None)

    def call(self, name: str, *values) -> np.ndarray:
        """Function ``name`` called with array arguments (a BRTD function of (x, y, z, omega))."""
        thunks = tuple((("val", np.broadcast_to(np.asarray(v, dtype=np.float64), (self.n,))), None)
                       for v in values)
        return self._call(name, thunks)

    def expression(self, node: tuple) -> np.ndarray:
        """An expression parsed by :func:`parse_expression`, (n,) float64."""
        return np.broadcast_to(self._eval(node, None), (self.n,))

    # ---- evaluation ----------------------------------------------------------
    def _variable(self, name: str, where, line, frame=None) -> np.ndarray:
        if frame is not None and name in frame:
            node, caller = frame[name]
            return self._eval(node, caller)
        if name in self.vars:
            return self.vars[name]
        if name in self._cache:
            return self._cache[name]
        d = self.defs.get(name)
        if d is None or d.params is not None:
            what = "a function used as a variable" if d is not None else "not defined"
            raise InputError(f"function file: '{name}' is {what} (defined: "
                             f"{', '.join(sorted(k for k in self.defs if k not in _PRELUDE_DEFS)) or 'none'}; "
                             f"ray variables: {', '.join(sorted(self.vars))})", where, line)
        self._enter(name)
        out = np.broadcast_to(self._eval(d.expr, None), (self.n,))
        self._depth -= 1
        self._cache[name] = out
        return out

    def _enter(self, name: str) -> None:
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise InputError(f"function file: '{name}' refers to itself past {MAX_DEPTH} levels "
                             "(recursive definitions are not supported by the Embree engine)")

    def _eval(self, node: tuple, frame):
        kind = node[0]
        if kind == "num":
            return node[1]
        if kind == "val":
            return node[1]
        if kind == "var":
            return self._variable(node[1], "<expression>", node[2], frame)
        if kind == "neg":
            return -np.asarray(self._eval(node[1], frame))
        if kind == "bin":
            a = np.asarray(self._eval(node[2], frame), dtype=np.float64)
            b = np.asarray(self._eval(node[3], frame), dtype=np.float64)
            op = node[1]
            with np.errstate(all="ignore"):
                if op == "+":
                    return a + b
                if op == "-":
                    return a - b
                if op == "*":
                    return a * b
                if op == "/":
                    return _safe(np.where(b == 0, 0.0, a / np.where(b == 0, 1.0, b)))
                return _safe(np.power(a, b))
        # a call: a parameter naming a function, a definition or the library
        name, args, line = node[1], node[2], node[3]
        if frame is not None and name in frame:
            target, caller = frame[name]
            if target[0] != "var":
                raise InputError(f"function file: '{name}' is called but was passed a value, "
                                 "not a function name", "<expression>", line)
            name = target[1]
        return self._call(name, tuple((a, frame) for a in args), line)

    def _call(self, name: str, thunks: tuple, line=None):
        d = self.defs.get(name)
        if d is not None and d.params is not None:
            frame = {}
            for i, p in enumerate(d.params):
                if i < len(thunks):
                    frame[p] = thunks[i]
                else:
                    raise InputError(f"function file: '{name}' needs {len(d.params)} arguments, "
                                     f"got {len(thunks)}", d.where)
            self._enter(name)
            out = self._eval(d.expr, frame)
            self._depth -= 1
            return out
        if name not in _LIBRARY:
            raise InputError(f"function file: '{name}' is not a defined function (library: "
                             f"{', '.join(sorted(_LIBRARY))})", "<expression>", line)
        want = _LIBRARY[name]
        if want >= 0 and len(thunks) != want:
            raise InputError(f"function file: '{name}' takes {want} arguments, got {len(thunks)}",
                             "<expression>", line)

        def arg(i):
            node, frame = thunks[i]
            return np.asarray(self._eval(node, frame), dtype=np.float64)
        return _library(self, name, arg, len(thunks))


def _library(ev: Evaluator, name: str, arg, nargs: int):
    """The library function ``name`` of arguments ``arg(i)``."""
    with np.errstate(all="ignore"):
        if name == "if":
            return np.where(arg(0) > 0, arg(1), arg(2))
        if name == "select":
            k = np.rint(arg(0)).astype(np.int64)
            choices = [np.broadcast_to(arg(i), (ev.n,)) for i in range(1, nargs)]
            out = np.zeros(np.broadcast(k, np.zeros(ev.n)).shape)
            for i, c in enumerate(choices, start=1):
                out = np.where(k == i, c, out)
            return np.where(k == 0, float(nargs - 1), out)
        if name == "arg":
            k = np.rint(arg(0)).astype(np.int64)
            return np.where((k >= 0) & (k < len(ev.args)), ev.args[np.clip(k, 0, len(ev.args) - 1)], 0.0)
        one = {"floor": np.floor, "ceil": np.ceil, "sqrt": np.sqrt, "exp": np.exp, "log": np.log,
               "log10": np.log10, "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin,
               "acos": np.arccos, "atan": np.arctan, "abs": np.abs, "sgn": np.sign,
               "noop": lambda x: x}
        if name in one:
            return _safe(one[name](arg(0)))
        if name == "atan2":
            return _safe(np.arctan2(arg(0), arg(1)))
        if name in ("erf", "erfc"):
            f = np.frompyfunc(getattr(math, name), 1, 1)
            return f(arg(0)).astype(np.float64)
        if name == "rand":
            x = arg(0)
            x = x * (1.0 / (1.0 + x * x) + 2.71828182845904)
            x = x + 0.785398163397447 - np.floor(x)
            x = _safe(1e5 / x)
            return x - np.floor(x)
        if name == "hermite":
            p0, p1, r0, r1, t = (arg(i) for i in range(5))
            return p0 * ((2 * t - 3) * t * t + 1) + p1 * (-2 * t + 3) * t * t \
                + r0 * ((t - 2) * t + 1) * t + r1 * (t - 1) * t * t
        if name == "sq":
            a = arg(0)
            return a * a
        if name == "max":
            a, b = arg(0), arg(1)
            return np.where(a - b > 0, a, b)
        if name == "min":
            a, b = arg(0), arg(1)
            return np.where(a - b > 0, b, a)
        if name in ("bound", "clip"):
            lo, x, hi = (arg(0), arg(1), arg(2)) if name == "bound" else (0.0, arg(0), 1.0)
            return np.where(lo - x > 0, lo, np.where(x - hi > 0, hi, x))
        if name == "noneg":
            a = arg(0)
            return np.where(a > 0, a, 0.0)
        if name == "and":
            a = arg(0)
            return np.where(a > 0, arg(1), a)
        if name == "or":
            a = arg(0)
            return np.where(a > 0, a, arg(1))
        if name == "not":
            return np.where(arg(0) > 0, -1.0, 1.0)
        if name == "inside":
            a, x, b = arg(0), arg(1), arg(2)
            lo = x - a
            return np.where(lo > 0, b - x, lo)
        if name == "frac":
            a = arg(0)
            return a - np.floor(a)
        if name == "mod":
            a, d = arg(0), arg(1)
            return _safe(a - np.floor(a / d) * d)
        if name == "tri":
            a, d = arg(0), arg(1)
            m = _safe((a - d) - np.floor((a - d) / (2 * d)) * 2 * d)
            return np.abs(d - m)
        if name == "linterp":
            t, p0, p1 = arg(0), arg(1), arg(2)
            return (1 - t) * p0 + t * p1
        if name in ("Acos", "Asin"):
            x = np.clip(arg(0), -1, 1)
            return np.arccos(x) if name == "Acos" else np.arcsin(x)
        if name == "Atan2":
            y, x = arg(0), arg(1)
            return np.where(x * x + y * y > 0, np.arctan2(y, x), 0.0)
        if name == "Exp":
            x = arg(0)
            return np.where(-x - 100 > 0, 0.0, _safe(np.exp(x)))
        if name == "Sqrt":
            x = arg(0)
            return np.where(x > 0, np.sqrt(np.maximum(x, 0)), 0.0)
    raise AssertionError(name)   # every _LIBRARY name is handled above
