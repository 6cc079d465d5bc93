"""The six-degree-of-freedom classical washout filter, batch and streaming.

Structure (Reid & Nahon 1985, UTIAS report 307; the paper's Figs 5 and 6):

- **Translational**, per inertial axis: the specific-force deviation from rest
  is scaled by kf and limited; the scaled specific force is rotated into
  inertial axes with the *platform* attitude of the same sample and gravity
  is added back,
  a = R(β_s)·f_s + g (g_NED = (0, 0, 9.80665) m/s²), so the acceleration
  already produced by tilting (g sin θ) is not commanded twice; then a
  2nd-order high-pass s²/(s² + 2ζωs + ω²), a 1st-order high-pass s/(s + ω_b)
  and double integration give position, velocity and acceleration. With
  ω_b > 0 the channel is Reid & Nahon's third-order one,
  x/a = s/((s² + 2ζωs + ω²)(s + ω_b)), whose displacement returns to neutral
  under a sustained specific force; with ω_b = 0 (2nd order) it stays at
  k·a/ω².
- **Rotational**: body rates scaled by kω are turned into Euler-angle rates
  with the platform attitude of the previous sample (3-2-1 kinematics), high-passed by
  s²/(s² + 2ζωs + ω²) and integrated into angles.
- **Tilt coordination**: the scaled f_x/g and −f_y/g are low-passed by
  ω²/(s² + 2ζωs + ω²), turned into pitch and roll by arcsin (limited to the
  tilt limit) and rate limited. The limiter acts on the output only, so it
  cannot wind up: when the command turns round, the tilt follows at once.
- **Command smoothing** (optional, :class:`washout.washout_parameters.CommandSmoothing`):
  the translation, the tilt and the rotational high-pass's output each pass a
  unity-gain 2nd-order low-pass with a corner of its own (the pilot's pitch
  and roll loops feel the lag of the last two); their exact rate and
  acceleration outputs replace the washout's, so the command stays within
  the motion base's bandwidth.

Each linear block is built with python-control and discretised with the
bilinear (Tustin) transform pre-warped at its natural frequency
(``control.sample_system``). Angular accelerations are the backward difference
of the Euler-angle rates (a high-pass of a rate input has no proper
acceleration transfer function); the translational acceleration is the
filter's exact output.

**Start**: every filter starts in steady state at the first input sample
(the trim), and again at the first sample after :meth:`ClassicalWashout.reset`, or
at an explicit trim (``reset(trim)``; :meth:`ClassicalWashout.run_flight` uses
:func:`flight_trim`, steady flight at the first attitude, robust to a gust at t = 0):
the platform holds the tilt that reproduces the trim specific force and the
filter states are those a constant input would have left, so the trim is not a
step at t = 0. The states are x = (I − A_d)⁻¹·B_d·u per block, in the order of
the chain (tilt, then rotational with the tilted attitude, then translational).

One numba kernel processes a block of samples; :meth:`ClassicalWashout.run`
passes the whole flight and :meth:`ClassicalWashout.step` one sample, so batch
and streaming give identical results by construction. A streaming call is one numba
call with four arguments: the coefficients, the scalars and the filter state are packed
in one preallocated array, and the outputs go to a preallocated buffer (the
:meth:`ClassicalWashout.step` contract).
"""

from __future__ import annotations

import functools

import control
import numba
import numpy as np
from cuebench.pilot.flight_file import FlightRecord
from cuebench.pilot.validation import InputError, require_positive
from cuebench.washout.simulator_trajectory import GRAVITY_M_S2, SimulatorTrajectory
from cuebench.washout.washout_parameters import (
    CommandSmoothing,
    RotationalChannel,
    TiltCoordination,
    TranslationalChannel,
    WashoutParameters,
)

__all__ = [
    "ClassicalWashout",
    "WashoutInputError",
    "command_smoothing_transfer_function",
    "discrete_coefficients",
    "flight_trim",
    "flight_trim_specific_force",
    "rotational_transfer_functions",
    "tilt_transfer_function",
    "translational_transfer_functions",
]

_N_CHANNELS, _N_STATES = 16, 3
# Command smoothing: blocks 8–10 translation x, y, z; 11–12 tilt φ, θ; 13–15 rotation φ, θ, ψ.
_SMOOTHING = 8
_STARTED = 8  # index in the kernel's memory m: 0 until the first sample set the steady state
#: The packed state of :class:`ClassicalWashout`, one float64 array so that a streaming
#: call passes all of it as one argument (and the kernel indexes it without building
#: views): the offsets of A (16, 3, 3), B (16, 3), C (16, 3, 3), D (16, 3), S (16, 3), the
#: scalars p (16,), the states x (16, 3) and the memory m (9,), each C-ordered, in this
#: order, and the total size.
_A0 = 0
_B0 = _A0 + _N_CHANNELS * _N_STATES * _N_STATES
_C0 = _B0 + _N_CHANNELS * _N_STATES
_D0 = _C0 + _N_CHANNELS * 3 * _N_STATES
_S0 = _D0 + _N_CHANNELS * 3
_P0 = _S0 + _N_CHANNELS * _N_STATES
_X0 = _P0 + 16
_M0 = _X0 + _N_CHANNELS * _N_STATES
_PACKED_SIZE = _M0 + 9
_SHAPE_ERROR = -2  # streaming status: an input sample that is not of shape (3,)


class WashoutInputError(InputError):
    """Input signals of the washout that are not finite or have the wrong shape."""


# The transfer functions below are built once per parameter set (python-control's
# algebra costs milliseconds, and a tuning asks for the same channel many times); the
# objects are shared, so callers build new ones from them and never change them.


@functools.lru_cache(maxsize=512)
def translational_transfer_functions(
    channel: TranslationalChannel,
) -> tuple[control.TransferFunction, ...]:
    """Position, velocity and acceleration per unit inertial input acceleration.

    Parameters
    ----------
    channel : TranslationalChannel

    Returns
    -------
    tuple of control.TransferFunction
        (x/a, v/a, a_out/a): the high-pass chain divided by s², s and 1.
    """
    s = control.tf("s")
    w, z = channel.omega_hp_rad_s, channel.zeta_hp
    high_pass = s**2 / (s**2 + 2 * z * w * s + w**2)
    if channel.omega_b_rad_s > 0.0:
        high_pass = high_pass * s / (s + channel.omega_b_rad_s)
    return tuple(control.minreal(high_pass / s**k, verbose=False) for k in (2, 1, 0))


@functools.lru_cache(maxsize=512)
def rotational_transfer_functions(
    channel: RotationalChannel,
) -> tuple[control.TransferFunction, ...]:
    """Euler angle and Euler rate per unit (scaled) Euler-rate input."""
    s = control.tf("s")
    w, z = channel.omega_hp_rad_s, channel.zeta_hp
    high_pass = s**2 / (s**2 + 2 * z * w * s + w**2)
    return control.minreal(high_pass / s, verbose=False), high_pass


@functools.lru_cache(maxsize=512)
def tilt_transfer_function(tilt: TiltCoordination) -> control.TransferFunction:
    """Tilt-coordination low-pass ω²/(s² + 2ζωs + ω²) (linear part, before arcsin)."""
    s = control.tf("s")
    w, z = tilt.omega_lp_rad_s, tilt.zeta_lp
    return w**2 / (s**2 + 2 * z * w * s + w**2)


@functools.lru_cache(maxsize=512)
def command_smoothing_transfer_function(smoothing: CommandSmoothing,
                                        omega_rad_s: float) -> control.TransferFunction:
    """Command smoothing ω²/(s² + 2ζωs + ω²) at ``omega_rad_s`` (one of ``smoothing``'s)."""
    s = control.tf("s")
    w, z = omega_rad_s, smoothing.zeta
    return w**2 / (s**2 + 2 * z * w * s + w**2)


def _discrete_channel(transfer_functions, prewarp_rad_s: float, dt_s: float):
    """Discretise one single-input block with several outputs (shared states).

    The first transfer function is realised in state space (A, B, C, D); the
    other outputs are its successive time derivatives, C·A^k and C·A^(k-1)·B,
    which are exact because every derivative taken is still proper.
    """
    base = control.ss(transfer_functions[0])
    a, b = np.asarray(base.A), np.asarray(base.B)
    rows, feed = [np.asarray(base.C)], [np.asarray(base.D)]
    for _ in transfer_functions[1:]:
        feed.append(rows[-1] @ b)
        rows.append(rows[-1] @ a)
    mimo = control.ss(a, b, np.vstack(rows), np.vstack(feed))
    discrete = control.sample_system(mimo, dt_s, method="tustin", prewarp_frequency=prewarp_rad_s)
    return (np.asarray(discrete.A), np.asarray(discrete.B)[:, 0],
            np.asarray(discrete.C), np.asarray(discrete.D)[:, 0])


@functools.lru_cache(maxsize=1024)
def _discrete_block(channel, dt_s: float, omega_rad_s: float = 0.0):
    """(A, B, C, D, S) of one block of :func:`discrete_coefficients`: a translational or
    rotational channel, a tilt coordination, or the command smoothing at ``omega_rad_s``.

    Once per block (a tuning step changes some channels and not others, and the command
    smoothing's eight blocks have three natural frequencies).
    """
    if isinstance(channel, TranslationalChannel):
        tfs, prewarp = translational_transfer_functions(channel), channel.omega_hp_rad_s
    elif isinstance(channel, RotationalChannel):
        tfs, prewarp = rotational_transfer_functions(channel), channel.omega_hp_rad_s
    elif isinstance(channel, TiltCoordination):
        tfs, prewarp = [tilt_transfer_function(channel)], channel.omega_lp_rad_s
    else:
        s = control.tf("s")
        tf = command_smoothing_transfer_function(channel, omega_rad_s)
        tfs, prewarp = [tf, tf * s, tf * s**2], omega_rad_s
    ad, bd, cd, dd = _discrete_channel(tfs, prewarp, dt_s)
    steady = np.linalg.solve(np.eye(ad.shape[0]) - ad, bd)
    return ad, bd, cd, dd, steady


@functools.lru_cache(maxsize=64)
def discrete_coefficients(params: WashoutParameters, dt_s: float) -> dict[str, np.ndarray]:
    """Padded state-space arrays of the linear blocks, for the kernel (read-only, cached).

    Blocks 0–2: translational x, y, z (outputs position, velocity, acceleration);
    3–5: rotational φ, θ, ψ (angle, rate); 6–7: tilt pitch, roll (low-pass output);
    8–15: command smoothing of the translation x, y, z, the tilt φ, θ and the
    rotation φ, θ, ψ (output, rate, acceleration), zero when the set has none.
    ``S`` (16, 3) is the steady state per unit constant input, (I − A)⁻¹·B.
    """
    blocks = [(channel, 0.0) for channel in (*params.translational, *params.rotational,
                                              *params.tilt)]
    smoothing = params.command_smoothing
    if smoothing is not None:
        for omega, count in ((smoothing.translation_omega_rad_s, 3),
                             (smoothing.tilt_omega_rad_s, 2), (smoothing.rotation_omega_rad_s, 3)):
            blocks += [(smoothing, omega)] * count
    a = np.zeros((_N_CHANNELS, _N_STATES, _N_STATES))
    b = np.zeros((_N_CHANNELS, _N_STATES))
    c = np.zeros((_N_CHANNELS, 3, _N_STATES))
    d = np.zeros((_N_CHANNELS, 3))
    steady = np.zeros((_N_CHANNELS, _N_STATES))
    for i, (channel, omega) in enumerate(blocks):
        ad, bd, cd, dd, st = _discrete_block(channel, dt_s, omega)
        n, m = ad.shape[0], cd.shape[0]
        a[i, :n, :n], b[i, :n], c[i, :m, :n], d[i, :m], steady[i, :n] = ad, bd, cd, dd, st
    for array in (a, b, c, d, steady):
        array.flags.writeable = False
    return {"A": a, "B": b, "C": c, "D": d, "S": steady}


@numba.njit(cache=True)
def _clip(value, limit):
    return min(max(value, -limit), limit)


@numba.njit(cache=True)
def _output(i, row, u, st):
    """Output ``row`` of block i: (C x + D u)[row] (st: the packed state)."""
    acc = st[_D0 + 3 * i + row] * u
    for col in range(3):
        acc += st[_C0 + 9 * i + 3 * row + col] * st[_X0 + 3 * i + col]
    return acc


@numba.njit(cache=True)
def _block(i, u, st):
    """Advance block i by one sample: returns y = C x + D u (3 values), then x = A x + B u."""
    y = (_output(i, 0, u, st), _output(i, 1, u, st), _output(i, 2, u, st))
    x = _X0 + 3 * i
    x0, x1, x2 = st[x], st[x + 1], st[x + 2]
    for row in range(3):
        a = _A0 + 9 * i + 3 * row
        st[x + row] = st[a] * x0 + st[a + 1] * x1 + st[a + 2] * x2 + st[_B0 + 3 * i + row] * u
    return y


@numba.njit(cache=True)
def _euler_rates(m, wp, wq, wr):
    """Body rates → Euler-angle rates with the platform attitude m[0:3] (3-2-1)."""
    sph, cph = np.sin(m[0]), np.cos(m[0])
    sth, cth = np.sin(m[1]), np.cos(m[1])
    return (
        wp + sth / cth * (wq * sph + wr * cph),
        wq * cph - wr * sph,
        (wq * sph + wr * cph) / cth,
    )


@numba.njit(cache=True)
def _inertial(m, fs0, fs1, fs2, g):
    """a = R(β_s) f_s + g_NED with the platform attitude m[0:3] (3-2-1)."""
    cph, sph = np.cos(m[0]), np.sin(m[0])
    cth, sth = np.cos(m[1]), np.sin(m[1])
    cps, sps = np.cos(m[2]), np.sin(m[2])
    return (
        cth * cps * fs0 + (sph * sth * cps - cph * sps) * fs1
        + (cph * sth * cps + sph * sps) * fs2,
        cth * sps * fs0 + (sph * sth * sps + cph * cps) * fs1
        + (cph * sth * sps - sph * cps) * fs2,
        -sth * fs0 + sph * cth * fs1 + cph * cth * fs2 + g,
    )


@numba.njit(cache=True)
def _scaled_force(f0, f1, f2, p):
    """Scaled, limited specific force (kf·f, limit; heave about −g)."""
    g = p[12]
    return (_clip(p[0] * f0, p[3]), _clip(p[1] * f1, p[4]), _clip(p[2] * (f2 + g), p[5]) - g)


@numba.njit(cache=True)
def _start_at(fw, st):
    """Start the filters in steady state at the trim fw (6,) = (f, ω)."""
    fs0, fs1, fs2 = _scaled_force(fw[0], fw[1], fw[2], st[_P0:_X0])
    _steady_start(fs0, fs1, fs2, fw[3], fw[4], fw[5], st)


@numba.njit(cache=True)
def _hold(i, u, st):
    """Block i's states to its steady state at the constant input u: x = S u."""
    for j in range(3):
        st[_X0 + 3 * i + j] = st[_S0 + 3 * i + j] * u


@numba.njit(cache=True)
def _steady_start(fs0, fs1, fs2, w0, w1, w2, st):
    """Set every state to the steady state of a constant input equal to this sample.

    In the order of the chain: tilt (low-pass DC, arcsin, no rate-limit step), then the
    rotational blocks with the tilted attitude, then the translational blocks.
    """
    p, m = st[_P0:_X0], st[_M0:_PACKED_SIZE]
    g = p[12]
    _hold(6, fs0 / g, st)
    _hold(7, -fs1 / g, st)
    m[3] = np.arcsin(_clip(_output(6, 0, fs0 / g, st), p[10]))
    m[4] = np.arcsin(_clip(_output(7, 0, -fs1 / g, st), p[14]))
    m[0], m[1], m[2] = m[4], m[3], 0.0
    euler = _euler_rates(m, p[6] * w0, p[7] * w1, p[8] * w2)
    tilt_angle = (m[4], m[3], 0.0)
    for i in range(3):
        _hold(3 + i, euler[i], st)
        m[5 + i] = _output(3 + i, 1, euler[i], st)
    for i in range(3):
        m[i] = _output(3 + i, 0, euler[i], st) + tilt_angle[i]
    a_in = _inertial(m, fs0, fs1, fs2, g)
    for i in range(3):
        _hold(i, a_in[i], st)
    if p[15] != 0.0:
        for i in range(8):
            if i < 3:
                held = _output(i, 0, a_in[i], st)
            elif i < 5:
                held = m[7 - i]  # tilt φ = m[4], θ = m[3]
            else:
                held = _output(i - 2, 0, euler[i - 5], st)
            _hold(_SMOOTHING + i, held, st)
    m[_STARTED] = 1.0


@numba.njit(cache=True)
def _sample(f, w, k, st, p, m, out):
    """Sample k of f, w (N, 3) through the washout: out[:, k] = its pose, rate, acc (6,).

    st is the packed state (:data:`_A0` …): the blocks' coefficients and states x, the
    scalars p: [kf(3), limit(3), kω(3), tilt rate limit·dt, sin(tilt limit) (pitch), dt,
    g, tilt rate limit·dt, sin(tilt limit) (roll), 1 with command smoothing else 0], the
    memory m: [φ, θ, ψ, tilt θ, tilt φ, φ̇, θ̇, ψ̇] of the last sample and the started flag
    (0: this sample sets the steady state, :func:`_steady_start`); p and m are views of
    st, passed in so that a sample builds no view.
    Returns whether every output is finite.
    """
    g, dt = p[12], p[11]
    fs0, fs1, fs2 = _scaled_force(f[k, 0], f[k, 1], f[k, 2], p)
    if m[_STARTED] == 0.0:
        _steady_start(fs0, fs1, fs2, w[k, 0], w[k, 1], w[k, 2], st)
    # Tilt coordination: low-pass, arcsin with tilt limit, rate limit (no wind-up).
    y = _block(6, fs0 / g, st)
    tilt_theta = m[3] + _clip(np.arcsin(_clip(y[0], p[10])) - m[3], p[9])
    y = _block(7, -fs1 / g, st)
    tilt_phi = m[4] + _clip(np.arcsin(_clip(y[0], p[14])) - m[4], p[13])
    # Rotational: body rates → Euler rates (last platform attitude) → high-pass.
    euler = _euler_rates(m, p[6] * w[k, 0], p[7] * w[k, 1], p[8] * w[k, 2])
    tilt_angle = (tilt_phi, tilt_theta, 0.0)
    tilt_rate = ((tilt_phi - m[4]) / dt, (tilt_theta - m[3]) / dt, 0.0)
    smooth = p[15] != 0.0
    tilt_acc = (0.0, 0.0, 0.0)
    if smooth:
        y = _block(_SMOOTHING + 3, tilt_phi, st)
        phi_s, phi_rate_s, phi_acc_s = y[0], y[1], y[2]
        y = _block(_SMOOTHING + 4, tilt_theta, st)
        tilt_angle = (phi_s, y[0], 0.0)
        tilt_rate = (phi_rate_s, y[1], 0.0)
        tilt_acc = (phi_acc_s, y[2], 0.0)
    for i in range(3):
        y = _block(3 + i, euler[i], st)
        if smooth:
            y = _block(_SMOOTHING + 5 + i, y[0], st)
        angle = y[0] + tilt_angle[i]
        rate = y[1] + tilt_rate[i]
        out[0, k, 3 + i], out[1, k, 3 + i] = angle, rate
        out[2, k, 3 + i] = y[2] + tilt_acc[i] if smooth else (rate - m[5 + i]) / dt
        m[i], m[5 + i] = angle, rate
    m[3], m[4] = tilt_theta, tilt_phi
    # Translational, in inertial axes with this sample's platform attitude, so the
    # tilt's own g·sin θ is not commanded again.
    a_in = _inertial(m, fs0, fs1, fs2, g)
    for i in range(3):
        y = _block(i, a_in[i], st)
        if smooth:
            y = _block(_SMOOTHING + i, y[0], st)
        out[0, k, i], out[1, k, i], out[2, k, i] = y[0], y[1], y[2]
    for j in range(6):
        if not (np.isfinite(out[0, k, j]) and np.isfinite(out[1, k, j])
                and np.isfinite(out[2, k, j])):
            return False
    return True


@numba.njit(cache=True)
def _washout_kernel(f, w, st, out):
    """Run the classical washout (:func:`_sample`) over the samples of f, w (N, 3):
    out (3, N, 6) the pose, rate and acceleration; st the packed state.

    Returns -1, the index of the first non-finite input sample, or N + k when
    sample k's output would not be finite.
    """
    n = f.shape[0]
    for k in range(n):
        for j in range(3):
            if not (np.isfinite(f[k, j]) and np.isfinite(w[k, j])):
                return k
    p, m = st[_P0:_X0], st[_M0:_PACKED_SIZE]
    for k in range(n):
        if not _sample(f, w, k, st, p, m, out):
            return n + k
    return -1


@numba.njit("int64(float64[::1], float64[::1], float64[::1], float64[:, :, ::1])",
            cache=True)
def _washout_stream(f, w, st, out):
    """One sample f, w (3,) through :func:`_washout_kernel`; out (3, 1, 6). Returns the
    kernel's status, or :data:`_SHAPE_ERROR` for an input not of shape (3,)."""
    if f.shape[0] != 3 or w.shape[0] != 3:
        return _SHAPE_ERROR
    return _washout_kernel(f.reshape((1, 3)), w.reshape((1, 3)), st, out)


class ClassicalWashout:
    """The classical washout at a fixed sample time.

    Parameters
    ----------
    params : WashoutParameters
    dt_s : float
        Sample time [s], > 0.

    Notes
    -----
    Inputs are the specific force f [m/s²] and the angular rate ω [rad/s] at
    the pilot station in aviation body axes (x forward, y right, z down); at
    rest, level, f = (0, 0, −9.80665). Outputs are the platform pose in
    :data:`washout.pose.POSE_DOFS` order (translation in inertial axes, Euler
    angles 3-2-1) with its rates and accelerations. The filters start in
    steady state at the first sample (the trim: a constant input from the
    start gives no platform motion); :meth:`reset` returns to that unstarted
    state, so the next sample starts the filters again.
    """

    def __init__(self, params: WashoutParameters, dt_s: float) -> None:
        self.params = params
        self.dt_s = require_positive("dt_s", dt_s, error=WashoutInputError)
        smoothing = params.command_smoothing
        if smoothing is not None:
            for name in smoothing.CORNERS:
                omega = getattr(smoothing, name)
                if omega * self.dt_s >= np.pi:
                    raise WashoutInputError(
                        f"command_smoothing.{name} = {omega:g} rad/s must be below the "
                        f"Nyquist frequency π/dt = {np.pi / self.dt_s:.4g} rad/s of the "
                        f"sample time {self.dt_s:g} s")
        co = discrete_coefficients(params, self.dt_s)
        pitch, roll = params.tilt
        scalars = np.array(
            [ch.gain for ch in params.translational]
            + [ch.specific_force_limit_m_s2 for ch in params.translational]
            + [ch.gain for ch in params.rotational]
            + [pitch.tilt_rate_limit_rad_s * self.dt_s, np.sin(pitch.tilt_limit_rad), self.dt_s,
               GRAVITY_M_S2, roll.tilt_rate_limit_rad_s * self.dt_s, np.sin(roll.tilt_limit_rad),
               float(params.command_smoothing is not None)]
        )
        # Coefficients, scalars and filter state in one array: the kernels' argument.
        self._state = np.zeros(_PACKED_SIZE)
        for start, value in ((_A0, co["A"]), (_B0, co["B"]), (_C0, co["C"]), (_D0, co["D"]),
                             (_S0, co["S"]), (_P0, scalars)):
            self._state[start:start + value.size] = value.ravel()
        self._memory = self._state[_X0:]  # the filter states and the memory m
        self._fw = np.zeros((1, 6))  # the trim buffer of :meth:`reset`
        # :meth:`step`'s output buffer: pose, velocity, acceleration; handed out read-only.
        self._out = np.zeros((3, 1, 6))
        views = tuple(self._out[:, 0])
        for view in views:
            view.flags.writeable = False
        self._views = views

    def reset(self, trim=None) -> None:
        """Forget the past: the filters start in steady state again.

        Parameters
        ----------
        trim : (specific_force (3,), angular_rate (3,)), optional
            Start in steady state at this input now (e.g. :func:`flight_trim`);
            ``None``: at the next sample.
        """
        self._memory.fill(0.0)
        if trim is not None:
            fw = self._fw
            try:
                fw[0, :3], fw[0, 3:] = trim
            except (TypeError, ValueError):
                raise WashoutInputError(
                    "trim must be (specific_force (3,), angular_rate (3,))") from None
            if not np.all(np.isfinite(fw)):
                raise WashoutInputError("trim must be finite")
            _start_at(fw[0], self._state)

    def _check(self, status: int, f: np.ndarray) -> None:
        """Raise for a kernel status >= 0 (bad input or overflow), after a reset."""
        n = f.shape[0]
        self.reset()
        if status >= n:
            raise WashoutInputError(
                f"washout output not finite at sample {status - n}: input too large"
            )
        name = "specific_force_body" if not np.all(np.isfinite(f[status])) else "angular_rate_body"
        raise WashoutInputError(f"{name} must be finite (non-finite value at sample {status})")

    def run_flight(self, record: FlightRecord) -> SimulatorTrajectory:
        """Filter a flight record from its trim (:func:`flight_trim`), on its clock.

        Examples
        --------
        >>> from cuebench.washout.washout_parameters import load_washout_parameters
        >>> t = np.arange(300) * 0.01
        >>> attitude = np.tile([0.0, 0.1, 0.0], (300, 1))  # 0.1 rad nose-up, level
        >>> f = np.tile(flight_trim_specific_force(attitude[0]), (300, 1))
        >>> record = FlightRecord(t, f, np.zeros((300, 3)), attitude)
        >>> trajectory = ClassicalWashout(load_washout_parameters(), 0.01).run_flight(record)
        >>> bool(np.allclose(trajectory.velocity, 0.0, atol=1e-9))  # trimmed: no motion
        True
        """
        self.reset(flight_trim(record))
        return self.run(record.specific_force_body, record.angular_rate_body,
                        t0_s=float(record.t_s[0]))

    def run(self, specific_force_body, angular_rate_body, t0_s: float = 0.0) -> SimulatorTrajectory:
        """Filter a whole flight, continuing from the current state.

        Parameters
        ----------
        specific_force_body, angular_rate_body : array (N, 3)
            f [m/s²] and ω [rad/s] at the pilot station, body axes.
        t0_s : float
            Time of the first sample [s].

        Returns
        -------
        SimulatorTrajectory
        """
        f = _as_input("specific_force_body", specific_force_body)
        w = _as_input("angular_rate_body", angular_rate_body)
        if f.shape != w.shape:
            raise WashoutInputError(
                f"specific_force_body {f.shape} and angular_rate_body {w.shape} must have the "
                "same number of samples"
            )
        n = f.shape[0]
        out = np.empty((3, n, 6))
        status = _washout_kernel(f, w, self._state, out)
        if status >= 0:
            self._check(status, f)
        return SimulatorTrajectory(t0_s + self.dt_s * np.arange(n), *out)

    def step(self, specific_force, angular_rate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Filter one sample; returns (pose, velocity, acceleration), each (6,).

        Identical, sample by sample, to :meth:`run`. This is the streaming path of a
        simulator's loop, at the cost of one numba call per sample; its contract:

        - ``specific_force`` [m/s²] and ``angular_rate`` [rad/s] are float64 arrays of
          shape (3,), body axes, as :meth:`run` takes them (rows of an (N, 3) array
          qualify). Other sequences of three numbers are accepted too, at the cost of a
          conversion; anything else raises :class:`WashoutInputError`, and so does a
          non-finite value (checked in the kernel) or an output that would overflow.
          After an error the filter is reset.
        - The three returned arrays are read-only views of the washout's own output
          buffer, overwritten by the next call (as MuJoCo's ``MjData`` arrays are by
          ``mj_step``): copy them to keep them.

        Examples
        --------
        >>> from cuebench.washout.washout_parameters import load_washout_parameters
        >>> washout = ClassicalWashout(load_washout_parameters(), 0.01)
        >>> pose, velocity, acceleration = washout.step(np.array([0.0, 0.0, -9.80665]),
        ...                                             np.zeros(3))
        >>> bool(np.all(pose == 0.0))  # the first sample is the trim: no motion
        True
        """
        try:
            status = _washout_stream(specific_force, angular_rate, self._state, self._out)
        except TypeError:  # not float64 arrays of one dimension: convert, then filter
            specific_force = _as_sample("specific_force", specific_force)
            angular_rate = _as_sample("angular_rate", angular_rate)
            status = _washout_stream(specific_force, angular_rate, self._state, self._out)
        if status != -1:
            self._stream_error(status, specific_force, angular_rate)
        return self._views

    def _stream_error(self, status: int, specific_force, angular_rate) -> None:
        """Raise for a streaming status other than -1 (after a reset)."""
        if status == _SHAPE_ERROR:
            self.reset()
            for name, value in (("specific_force", specific_force),
                                ("angular_rate", angular_rate)):
                if np.shape(value) != (3,):
                    raise WashoutInputError(
                        f"{name} must have shape (3,) (got {np.shape(value)})")
        self._check(status, np.reshape(specific_force, (1, 3)))


def flight_trim_specific_force(attitude_rad) -> np.ndarray:
    """Specific force of unaccelerated flight at an attitude: f = −Rᵀ·g_NED [m/s²].

    ``attitude_rad`` is (φ, θ, ψ) (3-2-1); f = g·(sin θ, −sin φ cos θ, −cos φ cos θ).
    """
    phi, theta = float(attitude_rad[0]), float(attitude_rad[1])
    return GRAVITY_M_S2 * np.array([np.sin(theta), -np.sin(phi) * np.cos(theta),
                                    -np.cos(phi) * np.cos(theta)])


def flight_trim(record: FlightRecord) -> tuple[np.ndarray, np.ndarray]:
    """The trim a flight starts from: (specific force, angular rate) of steady flight.

    Unaccelerated flight at the first sample's attitude with no rotation, so a
    gust or turbulence in the first sample is not taken for the trim (a flight
    that starts in turbulence would otherwise hold the gust's specific force as
    a sustained cue for the whole flight).
    """
    return flight_trim_specific_force(record.attitude[0]), np.zeros(3)


def _as_sample(name: str, values) -> np.ndarray:
    """(3,) float64 C-contiguous array; non-finite values are left to the kernel."""
    try:
        array = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise WashoutInputError(f"{name} must be numeric") from None
    if array.shape != (3,):
        raise WashoutInputError(f"{name} must have shape (3,) (got {array.shape})")
    return array


def _as_input(name: str, values) -> np.ndarray:
    """(N, 3) float64 C-contiguous array; non-finite values are left to the kernel."""
    try:
        array = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise WashoutInputError(f"{name} must be numeric") from None
    if array.ndim != 2 or array.shape[1] != 3:
        raise WashoutInputError(f"{name} must have shape (N, 3) (got {array.shape})")
    return array
