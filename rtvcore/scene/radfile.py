"""Reading Radiance scene description files into primitives.

A Radiance scene file is a whitespace separated list of primitives::

    modifier type identifier
    n_strings s1 s2 ...
    n_ints i1 ...
    n_reals r1 r2 ...

with ``#`` comments and ``!command`` lines whose output is read as more
scene text.  ``alias`` is the one primitive without argument lists
(``modifier alias new_id old_id``).  This module only tokenises and groups;
what the primitives mean is decided in :mod:`rtvcore.scene.materials` and
:mod:`rtvcore.scene.tessellate`.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from rtvcore.errors import InputError


@dataclass(frozen=True)
class Primitive:
    """One Radiance primitive with the place it was read from.

    Attributes
    ----------
    modifier, ptype, ident : str
        The three words that start every primitive.
    sargs : tuple of str
        String arguments.
    rargs : tuple of float
        Real arguments.
    path : str
        File (or ``file:line!command``) the primitive came from.
    line : int
        1-based line of the primitive's first word.
    iargs : tuple of int
        Integer arguments (rarely used by the supported types).
    """

    modifier: str
    ptype: str
    ident: str
    sargs: tuple[str, ...]
    rargs: tuple[float, ...]
    path: str
    line: int
    iargs: tuple[int, ...] = field(default=())

    def where(self) -> str:
        return f"{self.path}:{self.line}"


def _tokenise(text: str, path: str) -> list[tuple[str, int, bool]]:
    """Split scene text into (token, line, is_command) triples.

    A command token holds a whole ``!`` line (continuations joined).
    """
    tokens: list[tuple[str, int, bool]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        raw = lines[i]
        lineno = i + 1
        stripped = raw.lstrip()
        if stripped.startswith("!"):
            cmd = stripped[1:]
            while cmd.endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd = cmd[:-1] + " " + lines[i].strip()
            tokens.append((cmd.strip(), lineno, True))
            i += 1
            continue
        body = raw.split("#", 1)[0]
        for tok in body.split():
            tokens.append((tok, lineno, False))
        i += 1
    return tokens


def radiance_bin_env() -> dict[str, str]:
    """Environment with the pyradiance binaries on PATH and RAYPATH set.

    Raises
    ------
    InputError
        If pyradiance is not installed.
    """
    try:
        import pyradiance
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise InputError("Radiance tools need the 'pyradiance' package "
                         "(pip install 'rtvcore[radiance]')") from exc
    base = Path(pyradiance.__file__).parent
    env = dict(os.environ)
    env["PATH"] = str(base / "bin") + os.pathsep + env.get("PATH", "")
    env["RAYPATH"] = os.pathsep.join([".", str(base / "lib")])
    return env


def find_beside(name: str, scene_file: str) -> Path | None:
    """A file a primitive names (a function file, a BSDF's XML), as Radiance finds it: beside
    the scene file ``scene_file``, then in the working folder and Radiance's library folders
    (``RAYPATH``); None when it is nowhere."""
    folders = [Path(scene_file).parent, Path.cwd()]
    try:
        folders += [Path(p) for p in radiance_bin_env()["RAYPATH"].split(os.pathsep) if p]
    except InputError:
        pass
    for folder in folders:
        if (folder / name).is_file():
            return folder / name
    return None


def parse_text(text: str, path: str, allow_commands: bool = False,
               cwd: str | None = None, _depth: int = 0) -> list[Primitive]:
    """Parse Radiance scene text into primitives.

    Parameters
    ----------
    text : str
        Scene description.
    path : str
        Name used in error messages.
    allow_commands : bool
        Run ``!command`` lines (with the pyradiance tools on PATH) and parse
        their output.  When False a command line is an error.
    cwd : str, optional
        Working directory for commands (the scene file's folder).

    Returns
    -------
    list of Primitive
    """
    if _depth > 8:
        raise InputError("commands nested more than 8 deep", path)
    tokens = _tokenise(text, path)
    prims: list[Primitive] = []
    pos = 0
    n = len(tokens)

    def take(what: str, after: tuple[str, int]) -> tuple[str, int]:
        nonlocal pos
        if pos >= n or tokens[pos][2]:
            raise InputError(f"primitive ends early: expected {what} after "
                             f"'{after[0]}'", path, after[1])
        tok = tokens[pos]
        pos += 1
        return tok[0], tok[1]

    def take_count(what: str, after: tuple[str, int]) -> int:
        tok, line = take(f"the number of {what}", after)
        try:
            count = int(tok)
        except ValueError:
            raise InputError(f"expected the number of {what}, got '{tok}'", path, line) from None
        if count < 0:
            raise InputError(f"negative number of {what}: {count}", path, line)
        return count

    while pos < n:
        tok, line, is_cmd = tokens[pos]
        if is_cmd:
            pos += 1
            if not allow_commands:
                raise InputError(
                    f"inline command '!{tok}' is not run: set scene.allow_commands: true "
                    "in the config to run it with the Radiance tools of pyradiance", path, line)
            prims.extend(_run_command(tok, path, line, cwd, _depth))
            continue
        modifier = tok
        pos += 1
        ptype, _ = take("a primitive type", (modifier, line))
        ident, _ = take("an identifier", (ptype, line))
        if ptype == "alias":
            ref, _ = take("the aliased identifier", (ident, line))
            prims.append(Primitive(modifier, ptype, ident, (ref,), (), path, line))
            continue
        nstr = take_count("string arguments", (ident, line))
        sargs = tuple(take("a string argument", (ident, line))[0] for _ in range(nstr))
        nint = take_count("integer arguments", (ident, line))
        iargs = []
        for _ in range(nint):
            t, tl = take("an integer argument", (ident, line))
            try:
                iargs.append(int(t))
            except ValueError:
                raise InputError(f"'{ident}': integer argument '{t}' is not an integer",
                                 path, tl) from None
        nreal = take_count("real arguments", (ident, line))
        rargs = []
        for _ in range(nreal):
            t, tl = take("a real argument", (ident, line))
            try:
                rargs.append(float(t))
            except ValueError:
                raise InputError(f"'{ident}': real argument '{t}' is not a number",
                                 path, tl) from None
        prims.append(Primitive(modifier, ptype, ident, sargs, tuple(rargs), path, line,
                               tuple(iargs)))
    return prims


def _run_command(cmd: str, path: str, line: int, cwd: str | None,
                 depth: int) -> list[Primitive]:
    env = radiance_bin_env()
    proc = subprocess.run(cmd, shell=True, cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)
    if proc.returncode != 0:
        raise InputError(f"command '!{cmd}' failed (exit {proc.returncode}): "
                         f"{proc.stderr.strip()[:400]}", path, line)
    return parse_text(proc.stdout, f"{path}:{line}!{cmd.split()[0]}", True, cwd, depth + 1)


def parse_file(path: str | os.PathLike, allow_commands: bool = False) -> list[Primitive]:
    """Parse one Radiance scene file.

    Raises
    ------
    InputError
        If the file is missing, unreadable or malformed.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError("scene file not found", str(path))
    try:
        text = p.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a text file ({exc.reason} at byte {exc.start})", str(path)) from None
    return parse_text(text, str(path), allow_commands, cwd=str(p.parent.resolve()))
