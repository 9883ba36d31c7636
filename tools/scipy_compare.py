#!/usr/bin/env python3
"""The benchmark's standard case through SciPy's solve_ivp (Radau), on the project's own
right-hand side, beside the project's solver, in one run on one machine.

The right-hand side (and, with --jac, the project's analytic Jacobian) comes from the model
core through a small C-ABI library, examples/rhs_ffi.rs, loaded with ctypes: SciPy steps the
very equations the project's solver steps, so the comparison measures the integrators. Both
are stepped the same way: 1 s of a 100 Hz sine command at 40 % stroke, 210 bar supply, load
ports at their mean pressure, the inputs held over 1e-4 s communication steps, one
solve_ivp call per communication step, from the state the previous one reached, with the
project's tolerances (rtol and atol_i = rtol * the state's scale). The error is the largest
deviation of x_s at the communication points from the project's tight reference (rtol
1e-10), relative to the sine's amplitude.

Usage (from the repository root; builds the library first):
    python3 tools/scipy_compare.py                   # rtol 1e-4 and 1e-6, 1 s (a few minutes)
    python3 tools/scipy_compare.py --rtols 1e-6 --duration 0.1 --jac

Needs numpy and scipy (tools/requirements.txt).
"""

import argparse
import ctypes
import math
import pathlib
import subprocess
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

ROOT = pathlib.Path(__file__).resolve().parent.parent
H = 1e-4
U_AMP, FREQ = 4.0, 100.0
X_AMP = 0.4 * 4e-4  # 40 % of x_s_max
# layout.scales() of the base model: atol_i = rtol * scale_i.
SCALES = np.array([1e5, 1e5, 1e-3, 1.0, 1e-5, 1e-2, 1e-8])
METHODS = {0: "Rodas4 (default)", 2: "old Rodas4", 1: "ROS34PW2"}


def load_library():
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--example", "rhs_ffi"],
        cwd=ROOT,
        check=True,
    )
    names = ["librhs_ffi.so", "librhs_ffi.dylib", "rhs_ffi.dll"]
    for name in names:
        path = ROOT / "target" / "release" / "examples" / name
        if path.exists():
            lib = ctypes.CDLL(str(path))
            break
    else:
        sys.exit(f"built, but none of {names} found in target/release/examples")
    p = ctypes.POINTER
    lib.sv_new.restype = ctypes.c_void_p
    lib.sv_new.argtypes = [ctypes.c_double]
    lib.sv_free.argtypes = [ctypes.c_void_p]
    lib.sv_dim.restype = ctypes.c_size_t
    lib.sv_dim.argtypes = [ctypes.c_void_p]
    lib.sv_set_inputs.restype = ctypes.c_int
    lib.sv_set_inputs.argtypes = [ctypes.c_void_p, p(ctypes.c_double), ctypes.c_int, p(ctypes.c_double)]
    lib.sv_rhs.restype = ctypes.c_int
    lib.sv_rhs.argtypes = [ctypes.c_void_p, p(ctypes.c_double), p(ctypes.c_double), p(ctypes.c_double)]
    lib.sv_run_sine.restype = ctypes.c_int
    lib.sv_run_sine.argtypes = [
        ctypes.c_int, ctypes.c_double, ctypes.c_size_t, ctypes.c_double,
        ctypes.c_double, ctypes.c_double, p(ctypes.c_double), p(ctypes.c_uint64),
    ]
    return lib


def ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def inputs(t):
    return np.array([U_AMP * math.sin(2.0 * math.pi * FREQ * t), 0.0, 211e5, 1e5, 106e5, 106e5])


def project_run(lib, method, rtol, steps):
    """The project's solver on the standard case: (wall s, x_s per step, work counters)."""
    xs = np.zeros(steps)
    work = (ctypes.c_uint64 * 5)()
    start = time.perf_counter()
    rc = lib.sv_run_sine(method, rtol, steps, H, U_AMP, FREQ, ptr(xs), work)
    wall = time.perf_counter() - start
    if rc != 0:
        sys.exit(f"the project's solver failed (method {method}, rtol {rtol})")
    return wall, xs, list(work)


def scipy_run(lib, rtol, steps, use_jac):
    """SciPy Radau on the same right-hand side, one solve_ivp call per communication step."""
    model = lib.sv_new(rtol)
    if not model:
        sys.exit("sv_new failed")
    try:
        n = lib.sv_dim(model)
        x = np.zeros(n)
        u = inputs(0.0)
        if lib.sv_set_inputs(model, ptr(u), 1, ptr(x)) != 0:
            sys.exit("sv_set_inputs failed")
        dx = np.zeros(n)
        jac = np.zeros((n, n))
        counts = {"rhs": 0, "jac": 0}

        def f(_t, y):
            y = np.ascontiguousarray(y, dtype=float)
            counts["rhs"] += 1
            lib.sv_rhs(model, ptr(y), ptr(dx), None)
            return dx.copy()

        def j(_t, y):
            y = np.ascontiguousarray(y, dtype=float)
            counts["jac"] += 1
            lib.sv_rhs(model, ptr(y), ptr(dx), ptr(jac))
            return jac.copy()

        atol = rtol * SCALES[:n]
        xs = np.zeros(steps)
        nfev = njev = nlu = 0
        start = time.perf_counter()
        for k in range(steps):
            t0 = k * H
            u = inputs(t0)
            lib.sv_set_inputs(model, ptr(u), 0, None)
            sol = solve_ivp(
                f, (t0, t0 + H), x, method="Radau", rtol=rtol, atol=atol,
                jac=j if use_jac else None,
            )
            if sol.status != 0:
                sys.exit(f"solve_ivp failed at t = {t0}: {sol.message}")
            x = sol.y[:, -1]
            xs[k] = x[4]
            nfev += sol.nfev
            njev += sol.njev
            nlu += sol.nlu
        wall = time.perf_counter() - start
        # Every evaluation SciPy asked for, its difference Jacobians' included.
        return wall, xs, counts["rhs"], max(njev, counts["jac"]), nlu
    finally:
        lib.sv_free(model)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rtols", default="1e-4,1e-6", help="comma-separated tolerances")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    ap.add_argument("--jac", action="store_true", help="give Radau the analytic Jacobian")
    args = ap.parse_args()
    rtols = [float(r) for r in args.rtols.split(",")]
    steps = int(round(args.duration / H))
    lib = load_library()
    print(f"scipy {scipy.__version__}, numpy {np.__version__}; {steps} communication steps of {H} s")
    _, reference, _ = project_run(lib, 0, 1e-10, steps)

    def err(xs):
        return float(np.max(np.abs(xs - reference))) / X_AMP

    per_s = 1.0 / args.duration
    print(f"{'solver':>20} {'rtol':>7} {'s per sim. s':>13} {'rhs/step':>9} {'jac':>8} {'LU':>8} {'err/ampl':>9} {'SciPy / this':>13}")
    for rtol in rtols:
        s_wall, s_xs, nfev, njev, nlu = scipy_run(lib, rtol, steps, args.jac)
        name = "SciPy Radau" + (" +jac" if args.jac else "")
        print(f"{name:>20} {rtol:>7.0e} {s_wall * per_s:>13.3f} {nfev / steps:>9.1f} {njev:>8} {nlu:>8} {err(s_xs):>9.1e} {'':>13}")
        for method, label in METHODS.items():
            best = math.inf
            for _ in range(3):
                wall, xs, work = project_run(lib, method, rtol, steps)
                best = min(best, wall)
            print(f"{label:>20} {rtol:>7.0e} {best * per_s:>13.4f} {work[2] / steps:>9.1f} {work[3]:>8} {work[4]:>8} {err(xs):>9.1e} {s_wall / best:>13.0f}")


if __name__ == "__main__":
    main()
