"""The seed's work cycle with a real film: identify the film from the public
VHB 4910 relaxation tests (tests/data/vhb4910) and run the seed's 6 kV work
cycle with it and with the defaults, the frame unchanged.

    .venv/bin/python examples/vhb4910_actuator.py [--out docs/figures/vhb4910-work-cycle.png]

It prints the fitted constants and the thrust's range over the stroke, and
draws F_f and F_a against the platform's position for both films."""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from deasim import Actuator  # noqa: E402
from deasim.experiments.scenarios import MM, work_cycle_profiles  # noqa: E402
from deasim.film.identify import SpecimenTest, identify  # noqa: E402
from deasim.film.labdata import read_test  # noqa: E402
from deasim.film.library import Geometry  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "vhb4910" / "single-step-relaxation"
VHB = Geometry("uniaxial", 0.080, 22e-6)  # the dataset's L0 = 80 mm and 22 mm^2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("docs/figures/vhb4910-work-cycle.png"))
    args = ap.parse_args()
    tests = [SpecimenTest(read_test(p), VHB) for p in sorted(DATA.glob("*.csv"))]
    fit = identify(tests, ogden=2, prony=2)
    values = fit.law.parameters()
    print("VHB 4910 (p = 2, r = 2):", ", ".join(f"{k} = {v:.4g}" for k, v in values.items()))
    motion, volts, t_open = work_cycle_profiles()
    t = np.arange(0.0, motion.end_time, 0.01)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for label, params in (("defaults (substitutes for the seed's Table 1)", {}), ("VHB 4910, identified", values)):
        with Actuator(None, **params) as act:
            res = act.run(motion, volts, grid=t, outputs=["F_f", "F_a"])
        x = np.array([motion.state(float(tt))[0] for tt in t])
        opening = t <= t_open
        for ax, name in zip(axes, ("F_f", "F_a")):
            ax.plot(x[opening] / MM, res[name][opening], label=f"{label}, opening at 6 kV")
            ax.plot(x[~opening] / MM, res[name][~opening], "--", label=f"{label}, closing at 0 V")
        stroke = opening & (x >= 16 * MM) & (x <= 34 * MM)
        print(f"{label}: F_a over the opening stroke 16-34 mm from {res['F_a'][stroke].min():.3g} "
              f"to {res['F_a'][stroke].max():.3g} N, F_f up to {res['F_f'].max():.3g} N")
    for ax, name in zip(axes, ("film force F_f [N]", "thrust F_a = F_f + F_s [N]")):
        ax.set_xlabel("platform position x [mm]")
        ax.set_ylabel(name)
        ax.set_yscale("symlog", linthresh=1.0)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("The seed's 6 kV work cycle (0.8 mm/s), the frame designed for the defaults")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
