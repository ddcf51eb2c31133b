"""Output file formats named by their extensions: a file's name never lies about its content.

The ``rtv`` commands write two kinds of file: HDF5 (``.h5``, ``.hdf5``) and
Radiance matrices (``.smx``, ``.mtx``, ``.dmx``, ``.vmx``, read by
``dctimestep`` and ``rmtxop``).  A command that can write either takes the
format from the extension unless ``--format`` says it; a name that claims
the other format (or any other known format) is refused before any work.
"""

from __future__ import annotations

import os
from pathlib import Path

from rtvcore.errors import InputError

HDF5 = (".h5", ".hdf5")
MATRIX = (".smx", ".mtx", ".dmx", ".vmx")
#: extensions of the other files a study reads or writes, with what they are
OTHER = {".rad": "a Radiance scene", ".oct": "an octree", ".pts": "a Radiance points file",
         ".csv": "a CSV table", ".json": "JSON", ".yaml": "YAML", ".yml": "YAML",
         ".epw": "an EPW weather file", ".wea": "a Radiance weather file",
         ".hdr": "a Radiance picture", ".pic": "a Radiance picture", ".png": "a PNG picture",
         ".obj": "an OBJ mesh", ".ply": "a PLY mesh"}
_NAMES = {"h5": ("HDF5", HDF5), "smx": ("a Radiance matrix", MATRIX)}


def _what(ext: str) -> str:
    for name, exts in _NAMES.values():
        if ext in exts:
            return name
    return OTHER.get(ext, "")


def output_format(path: str | os.PathLike, given: str | None, option: str = "--format",
                  command: str = "rtv") -> str:
    """The format ``h5`` or ``smx`` to write ``path`` in.

    Parameters
    ----------
    path : path
        The output file.
    given : {'h5', 'smx'} or None
        The format asked for; None: take it from the extension.
    option, command : str
        Named in the message.

    Raises
    ------
    InputError
        The extension names no format and none is given, or names a format
        other than ``given``.
    """
    ext = Path(path).suffix.lower()
    by_ext = {e: f for f, (_, exts) in _NAMES.items() for e in exts}
    allowed = "; ".join(f"{' '.join(exts)} for {name} ({option} {f})" for f, (name, exts) in _NAMES.items())
    if given is None:
        if ext in by_ext:
            return by_ext[ext]
        what = f" ({_what(ext)})" if _what(ext) else ""
        raise InputError(f"{command}: cannot tell the output format from the extension "
                         f"'{ext or '(none)'}'{what}; allowed: {allowed}", str(path))
    if given not in _NAMES:
        raise InputError(f"{command}: {option} {given!r} is not a format; allowed: {', '.join(_NAMES)}")
    if (ext in by_ext and by_ext[ext] != given) or ext in OTHER:
        raise InputError(f"{command}: {option} {given} writes {_NAMES[given][0]}, but the name says "
                         f"'{ext}' ({_what(ext)}); name it *{_NAMES[given][1][0]} or drop {option}",
                         str(path))
    return given


def check_extension(path: str | os.PathLike, fmt: str, command: str = "rtv") -> None:
    """Refuse an output name whose extension claims a format other than ``fmt`` ('h5' or 'smx').

    Names without an extension, or with one no format claims, are allowed.

    Raises
    ------
    InputError
        Naming the file, what it would hold and the extensions that fit.
    """
    ext = Path(path).suffix.lower()
    name, exts = _NAMES[fmt]
    if ext and ext not in exts and _what(ext):
        raise InputError(f"{command} writes {name}, but the name says '{ext}' ({_what(ext)}); "
                         f"allowed: {', '.join(exts)}", str(path))
