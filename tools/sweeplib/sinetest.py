"""The sine test of `servovalve bode` (crates/servovalve-bench/src/frf.rs), run on the FMU through fmpy.

The definition is the native one, step for step, so that the two agree to round-off:

- command drive (`drive_mode = 0`), `u_cmd = U sin(2 pi f t)` with `U = amplitude_pct / 100
  * u_fs`, u_fs = 10 V the full-scale command (the declared maximum of u_cmd, from the FMU's
  modelDescription); supply and tank as given (by default the FMU's start values of p_S
  and p_T), both load ports at (p_S + p_T) / 2; `i_in = 0`;
- communication step `h = T / n`, `n = max(4, ceil(T / clamp(T / 200, 1e-5 s, 1e-3 s)))`
  ([`step_for`]); before the step from `k h` the command takes its value at `(k + 1/2) h`
  and is held over the step (the FMU does not interpolate inputs);
- `max(settle_cycles, ceil(settle_time f))` periods are discarded, then `x_s_meas` (the position
  as the bench records it, through the valve's sensor; `x_s` with the ideal sensor) is sampled at
  `k h` (before each step) over `max(fit_cycles, ceil(fit_time f))` periods and fitted with
  `c + a cos(wt) + b sin(wt)` by the same normal equations and pivoting as the Rust
  `sine_fit`;
- `gain_dB = 20 log10(|X_s| / x_ref)` with `x_ref = x_s_max U / u_fs`, `phase_deg` that of
  `x_s` against the command sine; phases are unwrapped along frequency by [`unwrap_deg`].

Step ends are the same floating-point numbers as the native `advance_to((k + 1) h)`: the
step from `t_k = k h` has size `t_{k+1} - t_k`, which is exact (Sterbenz), so the FMU ends
it at exactly `t_{k+1}`.

One [`SineTester`] is one FMU2Slave instance; `run_partition` makes one per partition of
points and calls `fmi2Reset` between points, so every point starts from the FMU's null
equilibrium exactly as a fresh native model does.
"""
from __future__ import annotations

import io
import math
import os
import tempfile
import zipfile
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class TestConfig:
    """How the sine tests are run: absolute pressures (Pa), settle and fit lengths."""
    __test__ = False  # not a pytest class

    p_S: float
    p_T: float
    p_A: float
    p_B: float
    settle_cycles: int = 3
    settle_time: float = 0.03
    fit_cycles: int = 2
    fit_time: float = 0.02

    @staticmethod
    def new(p_S: float, p_T: float) -> "TestConfig":
        """Supply and tank as given (absolute Pa), load ports at their mean."""
        p_L = 0.5 * (p_S + p_T)
        return TestConfig(p_S, p_T, p_L, p_L)

    def as_dict(self) -> dict:
        return asdict(self)


def log_space(f_min: float, f_max: float, n: int) -> list[float]:
    """`n` log-spaced frequencies from f_min to f_max (the CLI's --f-min/--f-max/--points)."""
    if n < 2:
        return [f_min]
    a, b = math.log(f_min), math.log(f_max)
    # The end points exactly as given, as the CLI does (exp(log(x)) need not return x).
    inner = [math.exp(a + (b - a) * k / (n - 1)) for k in range(1, n - 1)]
    return [f_min] + inner + [f_max]


def step_for(f: float) -> tuple[int, float]:
    """Steps per period and the communication step at frequency f."""
    period = 1.0 / f
    target = min(max(period / 200.0, 1e-5), 1e-3)
    n = int(max(math.ceil(period / target), 4.0))
    return n, period / n


def periods(cfg: dict, f: float) -> tuple[int, int]:
    """Settling and fitted periods at frequency f."""
    settle = max(cfg["settle_cycles"], math.ceil(cfg["settle_time"] * f))
    fit = max(cfg["fit_cycles"], math.ceil(cfg["fit_time"] * f))
    return settle, fit


def cost(cfg: dict, f: float) -> int:
    """Communication steps of one sine test (for balancing partitions)."""
    n, _ = step_for(f)
    return sum(periods(cfg, f)) * n


def _solve3(m: list, r: list) -> list | None:
    """Gaussian elimination with partial pivoting (ties: the last row, as Rust's max_by)."""
    scale = max(abs(v) for row in m for v in row)
    for c in range(3):
        p = c
        for i in range(c + 1, 3):
            if abs(m[i][c]) >= abs(m[p][c]):
                p = i
        if abs(m[p][c]) <= 1e-12 * scale:
            return None
        m[c], m[p] = m[p], m[c]
        r[c], r[p] = r[p], r[c]
        for i in range(c + 1, 3):
            g = m[i][c] / m[c][c]
            for j in range(c, 3):
                m[i][j] -= g * m[c][j]
            r[i] -= g * r[c]
    x = [0.0, 0.0, 0.0]
    for i in (2, 1, 0):
        s = 0.0
        for j in range(i + 1, 3):
            s += m[i][j] * x[j]
        x[i] = (r[i] - s) / m[i][i]
    return x


def sine_fit(t: list, y: list, f: float) -> tuple[float, float]:
    """(amplitude, phase in rad) of the least-squares `c + a cos(wt) + b sin(wt)`, written
    as `A sin(wt + phase)`."""
    w = 2.0 * math.pi * f
    m = [[0.0] * 3 for _ in range(3)]
    r = [0.0] * 3
    for tk, yk in zip(t, y):
        phi = (1.0, math.cos(w * tk), math.sin(w * tk))
        for i in range(3):
            r[i] += phi[i] * yk
            mi = m[i]
            for j in range(3):
                mi[j] += phi[i] * phi[j]
    c = _solve3(m, r) if len(t) >= 3 else None
    if c is None:
        raise ValueError(f"sine fit at {f} Hz: {len(t)} samples cannot separate sine from cosine")
    _, a, b = c
    return math.hypot(a, b), math.atan2(a, b)


def unwrap_deg(phase: list) -> list:
    """The phases (deg) with multiples of 360 deg added so that no step exceeds 180 deg."""
    out = list(phase)
    for k in range(1, len(out)):
        # The fewest whole turns in one operation, as the Rust unwrap_deg (a loop of single
        # turns would never end on a huge value).
        d = out[k] - out[k - 1]
        if not math.isfinite(d):
            continue
        if d > 180.0:
            out[k] -= 360.0 * math.ceil((d - 180.0) / 360.0)
        elif d < -180.0:
            out[k] += 360.0 * math.ceil((-180.0 - d) / 360.0)
    return out


class SineTester:
    """One fmpy FMU2Slave instance of the extracted FMU in `unzip_dir` that runs sine tests.

    The FMU's log messages (warnings and worse) are kept, so that a failure can be reported
    with the FMU's own words."""

    def __init__(self, unzip_dir: str, spec: dict, name: str = "sweep"):
        from ctypes import byref
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        self.spec = spec
        self.messages: list[str] = []

        def logger(env, instance, status, category, message):
            if status >= 1:  # fmi2Warning and worse
                self.messages.append(message.decode("utf-8", "replace"))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(cb))
        self._callbacks = (cb, logger)  # kept alive as long as the instance
        self.fmu = FMU2Slave(guid=spec["guid"], unzipDirectory=unzip_dir,
                             modelIdentifier=spec["model_identifier"], instanceName=name)
        self.fmu.instantiate(callbacks=cb)
        self.fresh = True

    def _set(self, name: str, value: float):
        vr = self.spec["vr"][name]
        if self.spec["type"][name] == "Integer":
            self.fmu.setInteger([vr], [int(value)])
        else:
            self.fmu.setReal([vr], [float(value)])

    def run(self, params: dict, amplitude_pct: float, f: float, cfg: dict) -> tuple[float, float]:
        """(gain_dB, phase_deg, not unwrapped) of one sine test with these parameters."""
        from ctypes import c_double, c_uint

        fmu = self.fmu
        if not self.fresh:
            fmu.reset()
        self.fresh = False
        self.messages.clear()
        fmu.setupExperiment(startTime=0.0)  # no tolerance: the FMU keeps its rtol parameter
        fmu.enterInitializationMode()
        for name, value in dict(params, drive_mode=0).items():
            self._set(name, value)
        for name in ("p_S", "p_T", "p_A", "p_B"):
            self._set(name, cfg[name])
        self._set("u_cmd", 0.0)
        self._set("i_in", 0.0)
        fmu.exitInitializationMode()
        x_s_max = fmu.getReal([self.spec["vr"]["x_s_max"]])[0]

        u_fs = self.spec["u_full_scale"]
        u_amp = amplitude_pct / 100.0 * u_fs
        n_per, h = step_for(f)
        n_settle, n_fit = periods(cfg, f)
        n_total = (n_settle + n_fit) * n_per
        first = n_settle * n_per
        w = 2.0 * math.pi * f
        # fmpy's own ctypes entry points with preallocated arguments (status checked by fmpy).
        c = fmu.component
        # The position as the bench records it (through the valve's sensor), as the native test.
        vr_u, vr_x = (c_uint * 1)(self.spec["vr"]["u_cmd"]), (c_uint * 1)(self.spec["vr"]["x_s_meas"])
        u, x = (c_double * 1)(), (c_double * 1)()
        set_real, get_real, do_step = fmu.fmi2SetReal, fmu.fmi2GetReal, fmu.fmi2DoStep
        tf, xf = [], []
        for k in range(n_total):
            t = k * h
            if k >= first:
                get_real(c, vr_x, 1, x)
                tf.append(t)
                xf.append(x[0])
            u[0] = u_amp * math.sin(w * (t + 0.5 * h))
            set_real(c, vr_u, 1, u)
            do_step(c, t, (k + 1) * h - t, 1)
        amplitude, phase = sine_fit(tf, xf, f)
        x_ref = x_s_max * u_amp / u_fs
        return 20.0 * math.log10(amplitude / x_ref), math.degrees(phase)

    def failure(self, e: Exception) -> str:
        """One line: the exception and the FMU's last message."""
        what = str(e).rstrip(".")
        if self.messages:
            what += f"; the FMU said: {self.messages[-1]}"
        return what.replace("\n", " ")

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass  # an instance in the error state cannot terminate; free it all the same
        self.fmu.freeInstance()


def run_partition(fmu, spec: dict, cfg: dict, jobs: list, on_point=None) -> list:
    """Runs `jobs` [(index, params, amplitude_pct, f)] on one FMU instance, reset between
    points. `fmu` is the .fmu's path or its bytes (what a remote worker receives). Returns
    [(index, gain_dB, phase_deg, error)] with error None, up to and including the first
    failed point (whose error is one line); `on_point(done)` is called after each point."""
    out = []
    with tempfile.TemporaryDirectory(prefix="servovalve-sweep-") as d:
        with zipfile.ZipFile(io.BytesIO(fmu) if isinstance(fmu, bytes) else fmu) as z:
            z.extractall(d)
        tester = SineTester(d, spec, name=f"sweep-{os.getpid()}")
        try:
            for index, params, amplitude, f in jobs:
                try:
                    gain, phase = tester.run(params, amplitude, f, cfg)
                except Exception as e:
                    out.append((index, math.nan, math.nan, tester.failure(e)))
                    break
                out.append((index, gain, phase, None))
                if on_point is not None:
                    on_point(len(out))
        finally:
            tester.close()
    return out
