"""A co-simulation master that only passes variables: the servovalve FMU driving the
cylinder FMU, through fmpy (two FMU2Slave instances), at a fixed communication step.

Two couplings (the FMUs' parameter `port_mode`):

- ``plain`` (port_mode = 0 on both): the cylinder's chamber pressures p_A, p_B go to the
  valve's pressure inputs, the valve's flows q_A, q_B (positive out of the valve) to the
  cylinder's flow inputs (positive into the chambers). Explicit, in one of two call
  orders (``order``): ``jacobi`` reads every output first, then sets every input, so each
  input is an output of the previous communication point; ``gauss-seidel`` sets the
  cylinder's new pressures into the valve before reading the valve's flows, which the
  valve computes at once from them (direct feed-through), so the cylinder integrates a
  flow that already answers its present pressure.
- ``tlm`` (port_mode = 1 on both): each load line is a lossless TLM line of impedance Zc
  and delay h (one communication step): the master sets
  ``c_valve = p_cyl + Zc q_cyl`` and ``c_cyl = p_valve + Zc q_valve`` from the previous
  communication point (q positive out of each FMU, Hopsan's convention). Such a line of
  bore A_line holds the volume ``A_line a h = beta h / Zc`` (a = sqrt(beta/rho)), which
  :func:`line_volume` returns, so a plain coupling of the same physical system lumps it
  into the chambers.

Every message an FMU logs is collected with its status; a discarded step ends the run
(the master has no step-size control), and the run reports where.
"""
from __future__ import annotations

from ctypes import c_void_p
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

import fmu_run

CYLINDER_FMU = fmu_run.ROOT / "target" / "fmu" / "cylinder.fmu"
OK, WARNING, DISCARD = 0, 1, 2


def line_volume(beta: float, h: float, zc: float) -> float:
    """Volume (m3) of a lossless line of impedance zc whose delay is h."""
    return beta * h / zc


@dataclass
class Run:
    """What a run gave: samples at each communication point and what the FMUs logged."""
    time: list = field(default_factory=list)
    p_A: list = field(default_factory=list)
    p_B: list = field(default_factory=list)
    x_p: list = field(default_factory=list)
    q_A: list = field(default_factory=list)
    log: list = field(default_factory=list)  # (instance, status, message)
    stopped: str | None = None  # the exception that ended the run early, if any

    def arrays(self):
        return {k: np.asarray(getattr(self, k)) for k in ("time", "p_A", "p_B", "x_p", "q_A")}

    def messages(self, status: int, instance: str | None = None) -> list[str]:
        return [m for i, s, m in self.log if s == status and (instance is None or i == instance)]


class _Slave:
    def __init__(self, path, name: str, log: list):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

        @fmi2CallbackLoggerTYPE
        def logger(env, instance, status, category, message):
            log.append((instance.decode(), status, message.decode()))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._logger = logger  # keep the callback alive as long as the instance
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=fmu_run.unzipped(str(path)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._callbacks)

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def close(self):
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()


def run(coupling: str, stop: float, h: float = 1e-4, u_cmd: float = 10.0, cylinder: dict | None = None,
        zc: float = 2e10, valve_fmu=None, cylinder_fmu=None, order: str = "jacobi") -> Run:
    """Valve + cylinder from rest at the cylinder's start (its parameters `cylinder`), the
    valve commanded to `u_cmd` from t = 0, for `stop` seconds in steps of `h`; the plain
    coupling's call `order` is ``jacobi`` or ``gauss-seidel`` (see the module docs)."""
    if coupling not in ("plain", "tlm"):
        raise ValueError(f"coupling {coupling!r}: plain or tlm")
    if order not in ("jacobi", "gauss-seidel"):
        raise ValueError(f"order {order!r}: jacobi or gauss-seidel")
    out = Run()
    valve = _Slave(valve_fmu or fmu_run.FMU, "valve", out.log)
    cyl = _Slave(cylinder_fmu or CYLINDER_FMU, "cylinder", out.log)
    tlm = coupling == "tlm"
    try:
        for s in (valve, cyl):
            s.fmu.setupExperiment(startTime=0.0)
            s.fmu.enterInitializationMode()
        if cylinder:
            cyl.set(**cylinder)
        if tlm:
            for s in (valve, cyl):
                s.fmu.setInteger([s.vr["port_mode"]], [1])
        cyl.fmu.exitInitializationMode()
        p_a, p_b = cyl.get("p_A", "p_B")
        if tlm:
            # Lines at rest at the chambers' pressures.
            cyl.set(c_A=p_a, Zc_A=zc, c_B=p_b, Zc_B=zc)
            valve.set(c_A=p_a, Zc_A=zc, c_B=p_b, Zc_B=zc)
        else:
            valve.set(p_A=p_a, p_B=p_b)
        valve.fmu.exitInitializationMode()
        n = int(round(stop / h))
        for k in range(n):
            t = k * h
            if tlm:
                vp_a, vq_a, vp_b, vq_b = valve.get("p_A_tlm", "q_A_tlm", "p_B_tlm", "q_B_tlm")
                cp_a, cq_a, cp_b, cq_b, x = cyl.get("p_A_tlm", "q_A_tlm", "p_B_tlm", "q_B_tlm", "x_p")
                valve.set(c_A=cp_a + zc * cq_a, c_B=cp_b + zc * cq_b, u_cmd=u_cmd)
                cyl.set(c_A=vp_a + zc * vq_a, c_B=vp_b + zc * vq_b)
                sample = (cp_a, cp_b, x, vq_a)
            elif order == "jacobi":
                q_a, q_b = valve.get("q_A", "q_B")
                p_a, p_b, x = cyl.get("p_A", "p_B", "x_p")
                valve.set(p_A=p_a, p_B=p_b, u_cmd=u_cmd)
                cyl.set(q_A=q_a, q_B=q_b)
                sample = (p_a, p_b, x, q_a)
            else:
                p_a, p_b, x = cyl.get("p_A", "p_B", "x_p")
                valve.set(p_A=p_a, p_B=p_b, u_cmd=u_cmd)
                q_a, q_b = valve.get("q_A", "q_B")
                cyl.set(q_A=q_a, q_B=q_b)
                sample = (p_a, p_b, x, q_a)
            for name, v in zip(("p_A", "p_B", "x_p", "q_A"), sample):
                getattr(out, name).append(v)
            out.time.append(t)
            valve.fmu.doStep(t, h)
            cyl.fmu.doStep(t, h)
    except FMICallException as e:
        out.stopped = f"t = {len(out.time) * h:.6g} s: {e}"
    finally:
        valve.close()
        cyl.close()
    return out
