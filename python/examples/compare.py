"""The paper's comparison figure from `sac.simulate`: the desired square, and the end-effector
paths of DSAC, the fuzzy controller and DMSAC (docs/model.md §7), as `cargo xtask sim` draws
them in target/sim/paper/.

Run:  pip install matplotlib && python python/examples/compare.py [SCENARIO] [OUT.png]
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sac  # noqa: E402

LABELS = {"dsac": "DSAC", "fuzzy": "Fuzzy", "dmsac": "DMSAC"}


def main(argv: list[str]) -> int:
    path = argv[1] if len(argv) > 1 else "crates/sim/scenarios/paper.toml"
    out = argv[2] if len(argv) > 2 else "compare.png"
    runs = sac.simulate(path)
    fig, (paths, errors) = plt.subplots(1, 2, figsize=(12, 5.5))
    first = next(iter(runs.values())).log
    paths.plot(first["xd"], first["yd"], "k--", lw=1, label="desired")
    for name, run in runs.items():
        log = run.log
        label = f"{LABELS.get(name, name)} (RMS {run.metrics['rms_error_m'] * 1e3:.1f} mm)"
        paths.plot(log["x"], log["y"], lw=1, label=label)
        errors.plot(log["t"], ((log["x"] - log["xd"]) ** 2 + (log["y"] - log["yd"]) ** 2) ** 0.5, lw=0.8, label=LABELS.get(name, name))
    paths.set(xlabel="x [m]", ylabel="y [m]", title="End-effector path", aspect="equal")
    errors.set(xlabel="t [s]", ylabel="|p − p_d| [m]", title="Tracking error", yscale="log", ylim=(1e-5, 1.0))
    paths.legend(loc="center", fontsize=8)
    errors.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
