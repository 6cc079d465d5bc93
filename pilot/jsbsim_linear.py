"""The linearisation of a trimmed JSBSim aircraft, by central differences on the held airframe.

``jsbsim.FGLinearization`` (:meth:`pilot.jsbsim_fdm.JsbsimFdm.linear_system`) builds its
state space with the throttle and the engine rpm of the aircraft's engines: for an
aircraft without engines (a glider: JSBSim's SGS, minisgs, sgs126, sgs233) it reads an
engine that does not exist and crashes the process (a segmentation fault, measured
here with JSBSim 1.3), and it brings the engines to their steady state with
FGPropulsion::GetSteadyState, which had not returned after minutes of CPU for the
PC-7 and the PA-28. :func:`held_linear_system` gives the same system for the states
cuebench keeps, (Vt, α, θ, q) and (β, φ, p, r), and the inputs ``DeCmd``, ``DaCmd``
(the c172p's: the lateral block and the inputs within 1e-3 of FGLinearization's, the
short period within 0.1 %; the engines stay as settled at the trim, with no rpm
state): each column by a central difference of the state derivatives at the trim,
the state (or the command) stepped each way from a restart at the trim
(:meth:`JsbsimFdm.restart`: a turboprop's N1 kept), its engines settled again (a restart
moves a turboprop's governor: unsettled, the PC-7's roll pole came out at +6/s) and the
derivatives read on the held airframe (:meth:`JsbsimFdm.frozen`), with JSBSim's trim
status on so the actuators pass the command through. Units are JSBSim's (Vt in ft/s, angles in rad).

The derivatives: V̇t = (u u̇ + v v̇ + w ẇ)/Vt and α̇, β̇ as JSBSim's auxiliary gives them
(``aero/alphadot-rad_sec``, ``aero/betadot-rad_sec``); φ̇ = p + tan θ (q sin φ + r cos φ)
and θ̇ = q cos φ − r sin φ (the Euler kinematics); ṗ, q̇, ṙ from JSBSim.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from cuebench.pilot.jsbsim_fdm import Condition, JsbsimFdm, LinearSystem
from cuebench.pilot.jsbsim_trim import engines_settle
from cuebench.pilot.units import M_PER_FT

__all__ = ["INPUTS", "STATES", "held_linear_system"]

#: The states and inputs, in JSBSim's names (FGLinearization's).
STATES = ("Vt", "Alpha", "Theta", "Q", "Beta", "Phi", "P", "R")
INPUTS = ("DeCmd", "DaCmd")
#: The engines' settling after each restart [s] (at most; the trim's criterion).
_SETTLE_S = 2.0
#: Central-difference steps: Vt [ft/s], angles [rad], rates [rad/s], commands [1].
_STEPS = {"Vt": 1.0, "Alpha": 1e-3, "Theta": 1e-3, "Q": 1e-3, "Beta": 1e-3, "Phi": 1e-3,
          "P": 1e-3, "R": 1e-3, "DeCmd": 1e-2, "DaCmd": 1e-2}


def _perturbed(fdm: JsbsimFdm, trim: Condition, name: str, step: float) -> np.ndarray:
    """Restart at ``trim`` with ``name`` stepped by ``step``; the state derivatives."""
    condition, rates, beta = trim, [0.0, 0.0, 0.0], 0.0
    if name == "Vt":
        condition = dataclasses.replace(trim, airspeed_m_s=trim.airspeed_m_s + step * M_PER_FT)
    elif name == "Alpha":  # at the same attitude: the flight path turns the other way
        condition = dataclasses.replace(trim, alpha_rad=trim.alpha_rad + step,
                                        gamma_rad=trim.gamma_rad - step)
    elif name == "Theta":
        condition = dataclasses.replace(trim, gamma_rad=trim.gamma_rad + step)
    elif name == "Phi":
        condition = dataclasses.replace(trim, phi_rad=trim.phi_rad + step)
    elif name in ("P", "Q", "R"):
        rates["PQR".index(name)] = step
    elif name == "Beta":
        beta = step
    elif name == "DeCmd":
        condition = dataclasses.replace(
            trim, pitch_command_norm=trim.pitch_command_norm + step)
    elif name == "DaCmd":
        condition = dataclasses.replace(trim, roll_command_norm=trim.roll_command_norm + step)
    fdm.restart(condition, beta_rad=beta, rates_rad_s=tuple(rates))
    engines_settle(fdm, _SETTLE_S)  # a restart moves a turboprop's governor
    with fdm.frozen():
        udot, vdot, wdot, pdot, qdot, rdot = fdm.accelerations()
    u, v, w = (fdm.get(f"velocities/{k}-fps") for k in "uvw")
    vt = math.sqrt(u * u + v * v + w * w)
    p, q, r = rates
    phi, theta = fdm.get("attitude/phi-rad"), fdm.get("attitude/theta-rad")
    to_ft = 1.0 / M_PER_FT
    return np.array([
        (u * udot + v * vdot + w * wdot) * to_ft / vt, fdm.get("aero/alphadot-rad_sec"),
        q * math.cos(phi) - r * math.sin(phi), qdot, fdm.get("aero/betadot-rad_sec"),
        p + math.tan(theta) * (q * math.sin(phi) + r * math.cos(phi)), pdot, rdot])


def held_linear_system(fdm: JsbsimFdm, trim: Condition) -> LinearSystem:
    """ẋ = A x + B u of ``fdm``'s aircraft at ``trim`` (module docstring), JSBSim's units."""
    fdm.set_trim_status(True)
    try:
        columns = {name: (_perturbed(fdm, trim, name, _STEPS[name])
                          - _perturbed(fdm, trim, name, -_STEPS[name])) / (2.0 * _STEPS[name])
                   for name in STATES + INPUTS}
    finally:
        fdm.set_trim_status(False)
        fdm.restart(trim)
    a = np.column_stack([columns[name] for name in STATES])
    b = np.column_stack([columns[name] for name in INPUTS])
    return LinearSystem(a, b, STATES, INPUTS)
