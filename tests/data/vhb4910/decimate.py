"""How the files here were made from the public VHB 4910 dataset
(github.com/Chongran-Zhao/VHB4910_data, commit a23efd8): run with the path of
a checkout of that commit. The selected lines are copied byte for byte, the
header lines included, so that the files keep the formats the tester's
software wrote: most have quoted numbers under a GB 18030 header, some bare
numbers under a UTF-8 one, with CRLF line ends.

single-step-relaxation/original_data/*.csv (8 tests, 0.02 s samples over
about 1800 s): every line of the 20 mm/s ramp at 0.1 s, then the hold at 60
lines per decade of the time since the ramp ended.
uniaxial-loading-unloading/original_data/ (6 of the 16 tests: constant
displacement rate up to the peak and back, at 0.01, 0.03 and 0.05 1/s to
stretches 2 and 3): a line every 0.5 s, and the peak."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

RELAXATION = ("1d5", "2d0", "2d5", "3d0", "3d5", "4d0", "5d0", "6d0")
LOADING = ("0d01_2d0", "0d01_3d0", "0d03_2d0_1", "0d03_3d0", "0d05_2d0", "0d05_3d0")
RAMP_STEP = 0.1      # s between kept lines during the ramp
PER_DECADE = 60      # kept lines per decade of the hold
STEP_LOADING = 0.5   # s between kept lines of a loading-unloading test


def split(raw: bytes) -> tuple[list[bytes], list[bytes], np.ndarray]:
    lines = raw.splitlines(keepends=True)
    def is_data(ln: bytes) -> bool:
        return ln[:1] in b'"-.0123456789' and ln.strip() != b""
    header = [ln for ln in lines if not is_data(ln)]
    data = [ln for ln in lines if is_data(ln)]
    values = np.array([[float(f.strip(b'"')) for f in ln.strip().split(b",")[:3]] for ln in data])
    return header, data, values


def relaxation_rows(values: np.ndarray) -> list[int]:
    t, d = values[:, 0], values[:, 1]
    end = int(np.argmax(d >= d.max() - 0.01 * (d.max() - d.min())))  # the ramp's end
    keep = {0, end, len(t) - 1}
    last = -1e9
    for k in range(end + 1):
        if t[k] - last >= RAMP_STEP - 1e-9:
            keep.add(k)
            last = t[k]
    since = t[end:] - t[end]
    marks = np.log10(np.maximum(since, 1e-3)) * PER_DECADE
    last_mark = -1e9
    for j in range(1, len(since)):
        if marks[j] - last_mark >= 1.0:
            keep.add(end + j)
            last_mark = marks[j]
    return sorted(keep)


def loading_rows(values: np.ndarray) -> list[int]:
    t = values[:, 0]
    keep = {0, len(t) - 1, int(np.argmax(values[:, 1]))}
    last = -1e9
    for k in range(len(t)):
        if t[k] - last >= STEP_LOADING - 1e-9:
            keep.add(k)
            last = t[k]
    return sorted(keep)


def main(source: Path) -> None:
    here = Path(__file__).parent
    for folder, names, rows_of in (("single-step-relaxation", RELAXATION, relaxation_rows),
                                   ("uniaxial-loading-unloading", LOADING, loading_rows)):
        out_dir = here / folder
        out_dir.mkdir(exist_ok=True)
        for name in names:
            header, data, values = split((source / folder / "original_data" / f"{name}.csv").read_bytes())
            kept = rows_of(values)
            (out_dir / f"{name}.csv").write_bytes(b"".join(header + [data[k] for k in kept]))
            print(f"{folder}/{name}.csv: {len(kept)} of {len(data)} lines")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
