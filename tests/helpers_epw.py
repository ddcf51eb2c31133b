"""Synthetic EPW files made from the shipped TMY3 file, for edge cases."""

from pathlib import Path

from conftest import EPW_TMY3


def epw_lines():
    return EPW_TMY3.read_text().splitlines()


def write_epw(path: Path, lines) -> Path:
    path.write_text("\n".join(lines) + "\n")
    return path


def set_field(line: str, index: int, value) -> str:
    f = line.split(",")
    f[index] = str(value)
    return ",".join(f)


def set_location(lines, lat, lon, tz, elev=10.0):
    loc = lines[0].split(",")
    loc[6], loc[7], loc[8], loc[9] = str(lat), str(lon), str(tz), str(elev)
    return [",".join(loc)] + lines[1:]


# EPW field numbers (0-based)
DNI, DHI, DEW = 14, 15, 7
