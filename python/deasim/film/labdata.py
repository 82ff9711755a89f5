"""Test files as materials labs write them: time [s], displacement [mm] and
force [N] as the first three numeric columns, after any header lines (in
any language), with quoted numbers, comma, semicolon, tab or blank
separators (a decimal comma where the separator is not a comma), in UTF-8,
UTF-16 or a legacy 8-bit or CJK encoding."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SEPARATORS = (",", ";", "\t", " ")
# header text in the usual legacy encodings of lab software; the numbers are
# ASCII in all of them, so the choice only affects the header's display
LEGACY_ENCODINGS = ("gb18030", "shift_jis", "cp1252")


@dataclass
class LabTest:
    """One test: SI arrays (s, m, N) and what the file said before its data."""

    name: str
    t: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    header: list[str] = field(default_factory=list)
    encoding: str = "utf-8"

    @property
    def peak_force(self) -> float:
        return float(np.max(np.abs(self.force)))

    def has_unloading(self) -> bool:
        """Whether the displacement comes back from its peak (a loading-
        unloading test) by more than 5 % of its range."""
        d = self.displacement
        span = float(d.max() - d.min())
        return span > 0 and float(d.max() - d[int(np.argmax(d)):].min()) > 0.05 * span


def decode(raw: bytes) -> tuple[str, str]:
    """The text of a file and the encoding it was read in."""
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        return raw.decode("utf-16"), "utf-16"
    if raw.startswith(b"\xef\xbb\xbf"):
        return raw[3:].decode("utf-8", errors="replace"), "utf-8-sig"
    if raw[:200].count(b"\x00") > 20:  # UTF-16 without a byte-order mark
        enc = "utf-16-le" if raw[1:2] == b"\x00" else "utf-16-be"
        return raw.decode(enc, errors="replace"), enc
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        pass
    for enc in LEGACY_ENCODINGS:
        try:
            return raw.decode(enc), enc
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1"), "latin-1"


def _number(text: str, decimal_comma: bool) -> float | None:
    s = text.strip().strip('"').strip("'").strip()
    if decimal_comma:
        s = s.replace(",", ".")
    try:
        v = float(s)
    except ValueError:
        return None
    return v


def _fields(line: str, sep: str) -> list[str]:
    if sep == " ":
        return line.split()
    return next(csv.reader(io.StringIO(line), delimiter=sep, quotechar='"'), [])


def _numeric_prefix(line: str, sep: str) -> list[float] | None:
    """The first three fields as numbers, or None if the line is not data."""
    fields = _fields(line, sep)
    if len(fields) < 3:
        return None
    values = [_number(f, decimal_comma=sep != ",") for f in fields[:3]]
    if any(v is None for v in values):
        return None
    return [float(v) for v in values]  # type: ignore[arg-type]


def _separator(lines: list[str]) -> str:
    """The separator that makes the most of the last lines data."""
    tail = [ln for ln in lines if ln.strip()][-50:]
    best, best_count = ",", -1
    for sep in SEPARATORS:
        count = sum(_numeric_prefix(ln, sep) is not None for ln in tail)
        if count > best_count:
            best, best_count = sep, count
    return best


def read_test(path: str | Path) -> LabTest:
    """A test file: its data rows (the lines whose first three fields are
    numbers) in SI units; header lines are kept as text. Raises ValueError
    naming the file and the line for what cannot be used."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read: {exc.strerror or exc}") from None
    text, encoding = decode(raw)
    lines = text.splitlines()
    sep = _separator(lines)
    header: list[str] = []
    rows: list[list[float]] = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        values = _numeric_prefix(line, sep)
        if values is None:
            if rows:
                raise ValueError(f"{path}:{number}: a line among the data is not three numbers: {line.strip()[:80]!r}")
            header.append(line.strip())
            continue
        rows.append(values)
    if len(rows) < 10:
        raise ValueError(f"{path}: {len(rows)} data rows (time, displacement, force) found; at least 10 are needed")
    data = np.asarray(rows, dtype=np.float64)
    if not np.all(np.isfinite(data)):
        bad = int(np.argwhere(~np.isfinite(data))[0][0])
        raise ValueError(f"{path}: data row {bad + 1} holds a value that is not finite")
    t = data[:, 0]
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0)) + 1
        raise ValueError(f"{path}: data row {k + 1}: time {t[k]:g} s does not increase (previous {t[k - 1]:g} s)")
    # time [s], displacement [mm] -> [m], force [N]
    return LabTest(path.stem, t, data[:, 1] * 1e-3, data[:, 2], header, encoding)
