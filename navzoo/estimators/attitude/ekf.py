"""Roll/pitch EKF fused from a gyro and gravity-vector measurements, and its baselines (docs/papers/attitude.md, "EKF").

State ``x = (roll, pitch)`` (rad, ZYX Euler of navzoo.core.rotations), covariance ``P`` (2x2).

Predict (spec "EKF", Euler-rate kinematics), with body rates ``w`` (rad/s) over ``dt``::

    x+ = x + E(x) w dt,      E = [[1, sin r tan p, cos r tan p], [0, cos r, -sin r]]
    F  = I + d(E w)/dx dt = I + dt [[cos r tan p w_y - sin r tan p w_z, (sin r w_y + cos r w_z) / cos^2 p],
                                    [-sin r w_y - cos r w_z,             0                              ]]
    P+ = F P F^T + Q

Process noise Q (discrete, per-sample white gyro noise): the gyro is read once per step with
independent noise ``n ~ N(0, sigma_g^2 I)`` per axis (the spec's "white noise 0.1 rad/s" at the IMU
rate), so the noise enters the state increment as ``E n dt`` and its covariance is exactly::

    Q = sigma_g^2 dt^2 E E^T = sigma_g^2 dt^2 diag(1 / cos^2 p, 1)       (E E^T is diagonal)

plus an optional ``extra_process_var * dt * I`` (rad^2/s) for unmodelled effects (bias drift, model
error). A random walk built this way has variance ``sigma_g^2 t dt`` after time t. If your gyro is
specified as a noise *density* ``s`` (rad/s/sqrt(Hz)), pass ``gyro_noise = s / sqrt(dt)``: the
continuous form ``Q = s^2 dt E E^T`` is then the same matrix.

Update with a body-frame *down* unit vector ``z`` (spec "EKF" / "Frames and labels")::

    h(x) = (sin p, -sin r cos p, -cos r cos p) = gravity_from_attitude(r, p)
    H    = dh/dx = [[0, cos p], [-cos r cos p, sin r sin p], [sin r cos p, cos r sin p]]      (3x2)

``z`` is normalised to unit length first, so R is the covariance of a unit vector (dimensionless).
A unit vector carries 2 degrees of freedom: the columns of H span the plane tangent to the sphere at
h, and the radial part of ``z - h`` (``1 - cos(angle)``, second order) says nothing about the
attitude - but with a small R it would dominate a 3-dof NIS (20 deg off with sigma 0.01 adds
~36 to it) and make the gate reject every large correction. So the update works in the orthonormal
tangent basis ``T = [dh/dr / cos p, dh/dp] = [(0, -cos r, sin r), (cos p, sin r sin p, cos r sin p)]``::

    y = T^T (z - h) = T^T z,   H_t = T^T H = diag(cos p, 1),   R_t = T^T R T            (2-vectors, 2x2)
    S = H_t P H_t^T + R_t,   NIS = y^T S^-1 y;   accepted iff NIS <= gate  (default 9.21, chi^2 2-dof 99%)
    K = P H_t^T S^-1,   x+ = x + K y,   P+ = (I - K H_t) P (I - K H_t)^T + K R_t K^T   (Joseph form)

For an isotropic R (or any R whose radial direction is uncorrelated with the tangent plane) x+ and
P+ are exactly those of the textbook 3-d update with ``y = z - h`` and the 3x2 H; only the NIS drops
the radial term. The Joseph form and storing one off-diagonal keep P symmetric positive definite.
``iterations > 1`` turns the update into an iterated EKF (Gauss-Newton on ``T^T h(x) = T^T z``, T
fixed at the prior; P+ from the last linearisation), which removes the linearisation error of large
corrections.

The filter is per-sample and scalar: everything is explicit 2x2 / 3x2 algebra with ``math``, no
``np.linalg`` on tiny arrays (benchmarks/attitude_ekf_speed.py). Roll is kept in [-pi, pi) and
pitch in [-pi/2, pi/2] (``(r, p)`` and ``(r + pi, pi - p)`` give the same gravity vector); the
Euler rates are singular at pitch = +-90 deg (gimbal lock), which this 2-state filter does not handle.

Baselines with the same interface (``predict(gyro, dt)``, ``update_*``, ``.roll``, ``.pitch``):
``GyroIntegrator`` (spec baseline "Gyro", integration only) and ``GyroAccEKF`` (spec baseline
"Gyro+Acc": the accelerometer's specific force ``f`` as a gravity measurement ``-f/|f|`` with a fixed R).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "GATE_2DOF_99",
    "GATE_3DOF_99",
    "STANDARD_GRAVITY",
    "AttitudeEKF",
    "GyroIntegrator",
    "GyroAccEKF",
    "accel_to_gravity",
    "accel_gravity_cov",
    "transition",
    "transition_jacobian",
    "process_noise",
    "measurement_jacobian",
    "run_gyro_acc",
    "integrate_gyro",
]

GATE_2DOF_99 = 9.210340371976184  # chi2.ppf(0.99, 2)
GATE_3DOF_99 = 11.344866730144373  # chi2.ppf(0.99, 3)
STANDARD_GRAVITY = 9.81  # m/s^2, as the env's g_world = (0, 0, -9.81)

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi


# ---------------------------------------------------------------------------------------------
# input validation (fast paths for the per-sample calls)


def _vec3(v, name):
    """Three finite floats from a (3,) array-like; ValueError naming ``name`` otherwise."""
    try:
        a, b, c = v.tolist() if type(v) is np.ndarray else v
        a, b, c = float(a), float(b), float(c)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must have shape (3,), got {np.shape(v)}") from None
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return a, b, c


def _positive_dt(dt):
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise ValueError(f"dt must be a positive number, got {dt!r}") from None
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    return dt


def _angle(v, name):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {v!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return v


def _cov3(R):
    """Upper triangle (r00, r01, r02, r11, r12, r22) of a 3x3 SPD matrix, or of var * I for a positive scalar."""
    if isinstance(R, (int, float, np.floating, np.integer)) and not isinstance(R, bool):
        r = float(R)
        if not (r > 0.0 and math.isfinite(r)):
            raise ValueError(f"measurement variance R must be positive and finite, got {R!r}")
        return r, 0.0, 0.0, r, 0.0, r
    try:
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist() if type(R) is np.ndarray else R
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = map(float, (r00, r01, r02, r10, r11, r12, r20, r21, r22))
    except (TypeError, ValueError):
        msg = f"measurement covariance R must be 3x3 or a positive scalar, got shape {np.shape(R)}"
        raise ValueError(msg) from None
    if not all(map(math.isfinite, (r00, r01, r02, r10, r11, r12, r20, r21, r22))):
        raise ValueError(f"measurement covariance R must be finite, got {R!r}")
    tol = 1e-9 * (abs(r00) + abs(r11) + abs(r22))
    if abs(r01 - r10) > tol or abs(r02 - r20) > tol or abs(r12 - r21) > tol:
        raise ValueError(f"measurement covariance R must be symmetric, got {R!r}")
    # Cholesky pivots of the symmetric part: a non-positive one means not SPD.
    d0 = r00
    if not d0 > 0.0:
        raise ValueError(f"measurement covariance R must be positive definite, got {R!r}")
    l00 = math.sqrt(d0)
    l10 = r01 / l00
    l20 = r02 / l00
    d1 = r11 - l10 * l10
    if not d1 > 1e-15 * r11:
        raise ValueError(f"measurement covariance R must be positive definite, got {R!r}")
    l21 = (r12 - l20 * l10) / math.sqrt(d1)
    d2 = r22 - l20 * l20 - l21 * l21
    if not d2 > 1e-15 * r22:
        raise ValueError(f"measurement covariance R must be positive definite, got {R!r}")
    return r00, r01, r02, r11, r12, r22


def _cov2(P, name="P"):
    """(p00, p01, p11) of a 2x2 SPD matrix; ValueError otherwise."""
    try:
        (a, b), (c, d) = P.tolist() if type(P) is np.ndarray else P
        a, b, c, d = float(a), float(b), float(c), float(d)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 2x2 matrix, got shape {np.shape(P)}") from None
    if not all(map(math.isfinite, (a, b, c, d))):
        raise ValueError(f"{name} must be finite, got {P!r}")
    if abs(b - c) > 1e-9 * (abs(a) + abs(d)):
        raise ValueError(f"{name} must be symmetric, got {P!r}")
    if not (a > 0.0 and a * d - b * b > 0.0):
        raise ValueError(f"{name} must be positive definite, got {P!r}")
    return a, 0.5 * (b + c), d


def _canonical(r, p, p01=0.0):
    """Roll in [-pi, pi), pitch in [-pi/2, pi/2]; (r, p) ~ (r + pi, pi - p) flips the sign of P01."""
    if p > _HALF_PI or p < -_HALF_PI:
        p = (_PI if p > 0.0 else -_PI) - p
        r += _PI
        p01 = -p01
    if r >= _PI or r < -_PI:
        r = (r + _PI) % _TWO_PI - _PI
    return r, p, p01


# ---------------------------------------------------------------------------------------------
# model: one scalar implementation, used by the filters and wrapped in arrays for tests/users


def _transition(r, p, wx, wy, wz, dt):
    """(r+, p+, F00, F01, F10, F11, sec^2 p) of x+ = x + E(x) w dt."""
    sr, cr = math.sin(r), math.cos(r)
    cp = math.cos(p)
    tp = math.tan(p)
    sec2 = 1.0 / (cp * cp)
    a = sr * wy + cr * wz  # d(pdot)/dr = -a, sec^2 p * a = d(rdot)/dp
    b = cr * wy - sr * wz  # pdot, and tan p * b = d(rdot)/dr
    rn = r + (wx + tp * a) * dt
    pn = p + b * dt
    return rn, pn, 1.0 + tp * b * dt, sec2 * a * dt, -a * dt, 1.0, sec2


def transition(roll, pitch, gyro, dt):
    """(roll, pitch) after x += E(x) w dt (no wrapping)."""
    wx, wy, wz = _vec3(gyro, "gyro")
    rn, pn, *_ = _transition(_angle(roll, "roll"), _angle(pitch, "pitch"), wx, wy, wz, _positive_dt(dt))
    return rn, pn


def transition_jacobian(roll, pitch, gyro, dt):
    """F = I + d(E w)/dx dt, (2, 2)."""
    wx, wy, wz = _vec3(gyro, "gyro")
    _, _, f00, f01, f10, f11, _ = _transition(_angle(roll, "roll"), _angle(pitch, "pitch"), wx, wy, wz,
                                              _positive_dt(dt))
    return np.array([[f00, f01], [f10, f11]])


def process_noise(pitch, gyro_noise, dt, extra_process_var=0.0):
    """Q = gyro_noise^2 dt^2 E E^T + extra_process_var dt I = diag(s^2 dt^2 / cos^2 p, s^2 dt^2) + ..., (2, 2)."""
    dt = _positive_dt(dt)
    q = gyro_noise * gyro_noise * dt * dt
    e = extra_process_var * dt
    cp = math.cos(_angle(pitch, "pitch"))
    return np.array([[q / (cp * cp) + e, 0.0], [0.0, q + e]])


def _measurement(r, p):
    """h(x) (3 floats) and the columns dh/dr, dh/dp (3 floats each)."""
    sr, cr = math.sin(r), math.cos(r)
    sp, cp = math.sin(p), math.cos(p)
    return (sp, -sr * cp, -cr * cp), (0.0, -cr * cp, sr * cp), (cp, sr * sp, cr * sp)


def measurement_jacobian(roll, pitch):
    """H = dh/d(roll, pitch) of h = gravity_from_attitude, (3, 2)."""
    _, hr, hp = _measurement(_angle(roll, "roll"), _angle(pitch, "pitch"))
    return np.array([hr, hp]).T


def accel_to_gravity(f):
    """Down unit vector ``-f / |f|`` from an accelerometer's specific force f = R^T (a - g_world), (3,).

    At rest f reads +9.81 along body "up", so the result is gravity_from_attitude(roll, pitch);
    under acceleration it is biased by a / g (the Gyro+Acc baseline's weakness).
    """
    fx, fy, fz = _vec3(f, "specific force f")
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    if n == 0.0:
        raise ValueError("specific force f is zero (free fall): it carries no gravity direction")
    return np.array([-fx / n, -fy / n, -fz / n])


def accel_gravity_cov(accel_noise=0.1, dyn_accel=0.5, g=STANDARD_GRAVITY):
    """Fixed R (3x3) of ``accel_to_gravity``: ((accel_noise^2 + dyn_accel^2) / g^2) I.

    ``accel_noise`` is the accelerometer's white noise (m/s^2, spec: 0.1), ``dyn_accel`` a standard
    deviation (m/s^2) standing in for the unmodelled body acceleration, which biases -f/|f|.
    """
    for name, v in (("accel_noise", accel_noise), ("dyn_accel", dyn_accel)):
        if not (math.isfinite(v) and v >= 0.0):
            raise ValueError(f"{name} must be >= 0 and finite, got {v!r}")
    if not (math.isfinite(g) and g > 0.0):
        raise ValueError(f"g must be positive, got {g!r}")
    var = (accel_noise * accel_noise + dyn_accel * dyn_accel) / (g * g)
    if var <= 0.0:
        raise ValueError("accel_noise and dyn_accel cannot both be zero (R would be singular)")
    return var * np.eye(3)


# ---------------------------------------------------------------------------------------------
# filters


class _RollPitch:
    """Read-out shared by the filters: ``roll``, ``pitch`` (rad) and ``x = (roll, pitch)``."""

    _r: float
    _p: float

    @property
    def roll(self):
        return self._r

    @property
    def pitch(self):
        return self._p

    @property
    def x(self):
        return np.array([self._r, self._p])


class GyroIntegrator(_RollPitch):
    """Baseline "Gyro": x += E(x) w dt, no correction. ``update_gravity`` / ``update_accel`` ignore their input."""

    def __init__(self, roll0=0.0, pitch0=0.0):
        self.reset(roll0, pitch0)

    def reset(self, roll0=0.0, pitch0=0.0):
        self._r, self._p, _ = _canonical(_angle(roll0, "roll0"), _angle(pitch0, "pitch0"))

    def predict(self, gyro, dt):
        wx, wy, wz = _vec3(gyro, "gyro")
        rn, pn, *_ = _transition(self._r, self._p, wx, wy, wz, _positive_dt(dt))
        self._r, self._p, _ = _canonical(rn, pn)

    def update_gravity(self, g, R=None):
        """No correction: returns False."""
        return False

    def update_accel(self, f):
        """No correction: returns False."""
        return False



class AttitudeEKF(_RollPitch):
    """Roll/pitch EKF (module docstring for the equations).

    Parameters
    ----------
    roll0, pitch0: initial state (rad).
    P0: initial covariance, 2x2 SPD or a positive scalar variance (rad^2); default (20 deg)^2 I.
    gyro_noise: per-sample white gyro noise standard deviation per axis (rad/s); Q = s^2 dt^2 E E^T.
    gate: NIS threshold for ``update_gravity``; default 9.21 (2-dof chi^2 99%); None or inf disables gating.
    extra_process_var: extra process noise density (rad^2/s) added as ``extra_process_var * dt * I``.
    iterations: 1 = the spec's EKF update; n > 1 = iterated EKF (n Gauss-Newton steps on the same
        tangent-plane measurement; the gate still uses the NIS at the prior). Use 2-3 when corrections
        are large relative to sqrt(R): one linearised step from 20 deg off leaves ~2 deg while P has
        already shrunk to R, and the gate then rejects the next measurements until Q re-inflates P.
    """

    def __init__(self, roll0=0.0, pitch0=0.0, P0=None, gyro_noise=0.1, gate=GATE_2DOF_99, extra_process_var=0.0,
                 iterations=1):
        if not (isinstance(iterations, (int, np.integer)) and iterations >= 1):
            raise ValueError(f"iterations must be an integer >= 1, got {iterations!r}")
        self.iterations = int(iterations)
        gyro_noise = float(gyro_noise)
        if not (math.isfinite(gyro_noise) and gyro_noise >= 0.0):
            raise ValueError(f"gyro_noise must be >= 0 and finite, got {gyro_noise!r}")
        extra_process_var = float(extra_process_var)
        if not (math.isfinite(extra_process_var) and extra_process_var >= 0.0):
            raise ValueError(f"extra_process_var must be >= 0 and finite, got {extra_process_var!r}")
        gate = math.inf if gate is None else float(gate)
        if not gate > 0.0:  # also rejects NaN
            raise ValueError(f"gate must be positive (or None), got {gate!r}")
        self.gyro_noise = gyro_noise
        self.extra_process_var = extra_process_var
        self.gate = gate
        self.reset(roll0, pitch0, P0)

    def reset(self, roll0=0.0, pitch0=0.0, P0=None):
        r, p = _angle(roll0, "roll0"), _angle(pitch0, "pitch0")
        if P0 is None:
            p00, p01, p11 = (math.radians(20.0) ** 2, 0.0, math.radians(20.0) ** 2)
        elif isinstance(P0, (int, float, np.floating, np.integer)) and not isinstance(P0, bool):
            v = float(P0)
            if not (v > 0.0 and math.isfinite(v)):
                raise ValueError(f"P0 must be positive and finite, got {P0!r}")
            p00, p01, p11 = v, 0.0, v
        else:
            p00, p01, p11 = _cov2(P0, "P0")
        self._r, self._p, self._p01 = _canonical(r, p, p01)
        self._p00, self._p11 = p00, p11
        self._nis = math.nan
        self.n_accepted = 0
        self.n_rejected = 0

    # -- predict ------------------------------------------------------------------------------

    def predict(self, gyro, dt):
        """x += E(x) w dt; P = F P F^T + Q with Q = gyro_noise^2 dt^2 E E^T (+ extra_process_var dt I)."""
        wx, wy, wz = _vec3(gyro, "gyro")
        dt = _positive_dt(dt)
        rn, pn, f00, f01, f10, f11, sec2 = _transition(self._r, self._p, wx, wy, wz, dt)
        a, b, d = self._p00, self._p01, self._p11
        # F P (2x2), then (F P) F^T, symmetric by construction
        m00 = f00 * a + f01 * b
        m01 = f00 * b + f01 * d
        m10 = f10 * a + f11 * b
        m11 = f10 * b + f11 * d
        q = self.gyro_noise * self.gyro_noise * dt * dt
        e = self.extra_process_var * dt
        self._p00 = m00 * f00 + m01 * f01 + q * sec2 + e
        p01 = m00 * f10 + m01 * f11
        self._p11 = m10 * f10 + m11 * f11 + q + e
        self._r, self._p, self._p01 = _canonical(rn, pn, p01)

    # -- update -------------------------------------------------------------------------------

    def update_gravity(self, g, R):
        """Fuse a body-frame down vector ``g`` (any positive scale; normalised here) with covariance R.

        R: 3x3 SPD covariance of the *unit* vector, or a positive scalar variance (R = var I).
        Returns True if accepted (NIS <= gate), False if gated out (state and P unchanged).
        """
        gx, gy, gz = _vec3(g, "gravity vector g")
        n = math.sqrt(gx * gx + gy * gy + gz * gz)
        if n == 0.0:
            raise ValueError("gravity vector g is zero: it carries no attitude")
        return self._update(gx / n, gy / n, gz / n, _cov3(R))

    def _update(self, zx, zy, zz, cov):
        r00, r01, r02, r11, r12, r22 = cov
        r, p = self._r, self._p
        sr, cr = math.sin(r), math.cos(r)
        sp, cp = math.sin(p), math.cos(p)
        # tangent basis t_r = (0, -cr, sr), t_p = (cp, sr sp, cr sp); y = T^T z (T^T h = 0)
        srsp, crsp = sr * sp, cr * sp
        y0 = sr * zz - cr * zy
        y1 = cp * zx + srsp * zy + crsp * zz
        # R_t = T^T R T
        q0 = r00 * cp + r01 * srsp + r02 * crsp  # R t_p
        q1 = r01 * cp + r11 * srsp + r12 * crsp
        q2 = r02 * cp + r12 * srsp + r22 * crsp
        t00 = cr * cr * r11 + sr * sr * r22 - 2.0 * sr * cr * r12
        t01 = sr * q2 - cr * q1
        t11 = cp * q0 + srsp * q1 + crsp * q2
        # S = H_t P H_t^T + R_t with H_t = diag(cp, 1)
        a, b, d = self._p00, self._p01, self._p11
        ac, bc = a * cp, b * cp  # P H_t^T = [[ac, b], [bc, d]]
        s00 = ac * cp + t00
        s01 = bc + t01
        s11 = d + t11
        sdet = s00 * s11 - s01 * s01
        i00, i01, i11 = s11 / sdet, -s01 / sdet, s00 / sdet
        nis = i00 * y0 * y0 + 2.0 * i01 * y0 * y1 + i11 * y1 * y1
        self._nis = nis
        if not nis <= self.gate:  # NaN (degenerate S) is rejected too
            self.n_rejected += 1
            return False
        # K = P H_t^T S^-1
        k00 = ac * i00 + b * i01
        k01 = ac * i01 + b * i11
        k10 = bc * i00 + d * i01
        k11 = bc * i01 + d * i11
        dr = k00 * y0 + k01 * y1
        dp = k10 * y0 + k11 * y1
        h00, h01, h10, h11 = cp, 0.0, 0.0, 1.0
        for _ in range(self.iterations - 1):
            # iterated EKF (Gauss-Newton) on m(x) = T^T h(x), T fixed at the prior: relinearise at
            # x_i = x + (dr, dp), x_i+1 = x + K_i (y - m(x_i) + H_i (x_i - x))
            c, s = math.cos(dr), math.sin(dr)
            spi, cpi = math.sin(p + dp), math.cos(p + dp)
            m0, m1 = cpi * s, cp * spi - sp * cpi * c
            h00, h01, h10, h11 = cpi * c, -spi * s, sp * cpi * s, cp * cpi + sp * spi * c
            v0 = y0 - m0 + h00 * dr + h01 * dp
            v1 = y1 - m1 + h10 * dr + h11 * dp
            g00, g01, g10, g11 = a * h00 + b * h01, a * h10 + b * h11, b * h00 + d * h01, b * h10 + d * h11  # P H^T
            s00 = h00 * g00 + h01 * g10 + t00
            s01 = h00 * g01 + h01 * g11 + t01
            s11 = h10 * g01 + h11 * g11 + t11
            sdet = s00 * s11 - s01 * s01
            j00, j01, j11 = s11 / sdet, -s01 / sdet, s00 / sdet
            k00, k01 = g00 * j00 + g01 * j01, g00 * j01 + g01 * j11
            k10, k11 = g10 * j00 + g11 * j01, g10 * j01 + g11 * j11
            dr = k00 * v0 + k01 * v1
            dp = k10 * v0 + k11 * v1
        # Joseph form: A = I - K H_t, P+ = A P A^T + K R_t K^T
        a00, a01 = 1.0 - k00 * h00 - k01 * h10, -k00 * h01 - k01 * h11
        a10, a11 = -k10 * h00 - k11 * h10, 1.0 - k10 * h01 - k11 * h11
        m00 = a00 * a + a01 * b  # A P
        m01 = a00 * b + a01 * d
        m10 = a10 * a + a11 * b
        m11 = a10 * b + a11 * d
        n00 = k00 * t00 + k01 * t01  # K R_t
        n01 = k00 * t01 + k01 * t11
        n10 = k10 * t00 + k11 * t01
        n11 = k10 * t01 + k11 * t11
        self._p00 = m00 * a00 + m01 * a01 + n00 * k00 + n01 * k01
        p01 = m00 * a10 + m01 * a11 + n00 * k10 + n01 * k11
        self._p11 = m10 * a10 + m11 * a11 + n10 * k10 + n11 * k11
        self._r, self._p, self._p01 = _canonical(r + dr, p + dp, p01)
        self.n_accepted += 1
        return True

    # -- read-out (roll, pitch, x: _RollPitch) -------------------------------------------------

    @property
    def P(self):
        return np.array([[self._p00, self._p01], [self._p01, self._p11]])

    @property
    def nis(self):
        """NIS of the last update_gravity call (accepted or not); NaN before the first."""
        return self._nis


class GyroAccEKF(AttitudeEKF):
    """Baseline "Gyro+Acc": AttitudeEKF fed ``accel_to_gravity(f)`` with the fixed R of ``accel_gravity_cov``.

    Extra parameters: accel_noise (m/s^2, spec 0.1), dyn_accel (m/s^2), g (m/s^2). ``update_accel(f)``
    fuses a specific-force reading; ``update_gravity(g, R)`` still takes any other gravity measurement.
    """

    def __init__(self, roll0=0.0, pitch0=0.0, P0=None, gyro_noise=0.1, gate=GATE_2DOF_99, extra_process_var=0.0,
                 iterations=1, accel_noise=0.1, dyn_accel=0.5, g=STANDARD_GRAVITY):
        super().__init__(roll0, pitch0, P0, gyro_noise, gate, extra_process_var, iterations)
        self.R_acc = accel_gravity_cov(accel_noise, dyn_accel, g)
        self._cov_acc = _cov3(self.R_acc)

    def update_accel(self, f):
        """Fuse a specific force f (3,) as the down vector -f/|f|; returns whether it passed the gate."""
        fx, fy, fz = _vec3(f, "specific force f")
        n = math.sqrt(fx * fx + fy * fy + fz * fz)
        if n == 0.0:
            raise ValueError("specific force f is zero (free fall): it carries no gravity direction")
        return self._update(-fx / n, -fy / n, -fz / n, self._cov_acc)


# ---------------------------------------------------------------------------------------------
# whole-sequence helpers (same indexing as navzoo.estimators.attitude.reference: entry k is the
# estimate after gyro sample k (predict) and accelerometer sample k (update))


def _sequence(gyr, acc=None):
    gyr = np.asarray(gyr, dtype=float)
    if gyr.ndim != 2 or gyr.shape[1] != 3:
        raise ValueError(f"gyr must have shape (N, 3), got {gyr.shape}")
    if acc is not None:
        acc = np.asarray(acc, dtype=float)
        if acc.shape != gyr.shape:
            raise ValueError(f"acc must have the shape of gyr {gyr.shape}, got {acc.shape}")
    return gyr, acc


def integrate_gyro(gyr, dt, roll0=0.0, pitch0=0.0):
    """Baseline "Gyro" over a sequence: (roll (N,), pitch (N,))."""
    gyr, _ = _sequence(gyr)
    f = GyroIntegrator(roll0, pitch0)
    out = np.empty((len(gyr), 2))
    for k, w in enumerate(gyr.tolist()):
        f.predict(w, dt)
        out[k] = f._r, f._p
    return out[:, 0], out[:, 1]


def run_gyro_acc(gyr, acc, dt, roll0=0.0, pitch0=0.0, **kwargs):
    """Baseline "Gyro+Acc" over a sequence: (roll (N,), pitch (N,), accepted (N,) bool); kwargs go to GyroAccEKF."""
    gyr, acc = _sequence(gyr, acc)
    f = GyroAccEKF(roll0, pitch0, **kwargs)
    out = np.empty((len(gyr), 2))
    accepted = np.zeros(len(gyr), dtype=bool)
    for k, (w, a) in enumerate(zip(gyr.tolist(), acc.tolist())):
        f.predict(w, dt)
        accepted[k] = f.update_accel(a)
        out[k] = f._r, f._p
    return out[:, 0], out[:, 1], accepted

