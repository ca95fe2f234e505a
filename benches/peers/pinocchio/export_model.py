"""Loads a URDF with Pinocchio's Python parser and writes the model's text serialization.

Usage: python export_model.py URDF OUT.txt

The wheel (PyPI's `pin`) ships Pinocchio's Python bindings and headers but not necessarily the
URDF parser's C++ dependencies, so the C++ timer (timer.cpp) loads this file with Pinocchio's
serialization headers instead of parsing the URDF itself. Prints one line about the model: its
joint count, joint types and gravity, for the caller's log.
"""

import sys

import pinocchio as pin


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: export_model.py URDF OUT.txt", file=sys.stderr)
        return 2
    urdf, out = sys.argv[1], sys.argv[2]
    model = pin.buildModelFromUrdf(urdf)
    if model.nq != 7 or model.nv != 7:
        print(
            f"export_model.py: {urdf} has nq = {model.nq}, nv = {model.nv}; the timer expects 7",
            file=sys.stderr,
        )
        return 1
    model.saveToText(out)
    joints = ",".join(j.shortname() for j in list(model.joints)[1:])
    gravity = " ".join(f"{g:g}" for g in model.gravity.linear)
    print(f"pinocchio {pin.__version__}: {urdf} -> {out} (nq {model.nq}; {joints}; gravity {gravity})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
