"""The fixed-point CartPole step: the bit-exact model of ``programs/cartpole.uc``.

State: ``(x, x_dot, theta, theta_dot)`` as 24-bit signed integers in Q12 (4096 = 1.0,
SI units).  Action 0 pushes left (F = -10 N), action 1 right.  Only operations of the
ucc ISA are used (the helpers of :mod:`ucc.fixedpoint.ops`), as one straight-line
sequence (the only data-dependent choices are the force sign and the reset, which are
selects).  Every product is rounded to nearest (``mulshr``); no bare right shift of a
signed value is used.

Scales (QN = N fractional bits)::

    state x, x_dot, theta, theta_dot        Q12
    sin, cos, cos^2, temp, numerator,
      theta_acc, x_acc                      Q16   (|acc| < 128 fits 24 bits)
    denominator D and its reciprocal        Q20   (D in [0.621, 0.629], 1/D ~ 1.6)

Physics = gymnasium's CartPoleEnv (Euler, tau 0.02 s, g 9.8, masscart 1.0, masspole
0.1, half-length 0.5, force 10), with the paper's approximations

    sin(theta) ~ 0.98214 * theta
    cos(theta) ~ 1 - 0.00012052 * th^2 / 4096   (th = theta in Q12; i.e. 1 - 0.49365 theta^2)

and 1/D by two Newton steps y <- y (2 - D y) from the constant y0 = 2/(Dmin + Dmax)
(D lies in [0.62121, 0.62872] for |theta| <= 0.418 rad, so |1 - D y0| <= 0.0061; one
step leaves a relative error <= 3.7e-5 (4e-4 rad/s^2 in theta_acc), the second
<= 1.4e-9, far below the Q20 rounding of the reciprocal).

Failure: |x| > 2.4 m or |theta| > 12 deg = 0.2094395 rad (gymnasium's exact threshold;
the paper rounds it to 0.2095), tested on the new state: in Q12 ``|x| > 9830`` or
``|theta| > 857``.  Reset: four draws of the cc65 LCG, each
``floor(X * 409 / 2^23) - 204``, uniform on the 409 values -204..204 (= +-0.0498).
"""
from __future__ import annotations

from .lcg import LCG
from .lcg import A as LCG_A, C as LCG_C
from .ops import (abs_, add, addm, const, ldi, max_, min_, mulm, mulsh, mulshr, or_, slt, sub,
                  zext)

FRAC = 12
ONE = 1 << FRAC

# ---------------------------------------------------------------- constants
GRAVITY, MASSCART, MASSPOLE, LENGTH, FORCE, TAU = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
TOTAL = MASSCART + MASSPOLE
PML = MASSPOLE * LENGTH
SIN_K = 0.98214
COS_K = 0.00012052            # per Q12 unit squared, result in Q12

K_SIN = round(SIN_K * 2 ** 16)               # 64366: s16 = th * K_SIN >> 12
K_COS = round(COS_K * 16 * 2 ** 24)          # 32352: c16 = 2^16 - th^2 * K_COS >> 24
ONE16 = 1 << 16
K_FM = round(FORCE / TOTAL * 2 ** 16)        # 595782: F / M in Q16
K_PM = round(PML / TOTAL * 2 ** 20)          # 47663: pml / M (= l mp / M) in Q20
K_G = round(GRAVITY * 2 ** 16)               # 642253: g in Q16
K_D = round(4.0 / 3.0 * LENGTH * 2 ** 20)    # 699051: l * 4/3 in Q20
D_MIN = LENGTH * (4.0 / 3.0 - MASSPOLE / TOTAL)                  # cos = 1
_c_min = 1 - COS_K * 4096 * 0.418 ** 2
D_MAX = LENGTH * (4.0 / 3.0 - MASSPOLE * _c_min ** 2 / TOTAL)    # |theta| = 0.418
K_Y0 = round(2.0 / (D_MIN + D_MAX) * 2 ** 20)  # Newton start, Q20
TWO20 = 2 << 20                               # 2.0 in Q20 (lui: 32 << 16)
K_TAU = round(TAU * 2 ** 24)                 # 335544: tau in Q24
X_LIM = 9830                                  # floor(2.4 * 4096): fail if |x| > X_LIM
TH_LIM = 857                                  # floor(0.20943951 * 4096)
X_MAX = 16384                                 # state saturation (declared ranges):
V_MAX = 65536                                 # |x| <= 4 m, |v| <= 16, |theta| <= 0.5
TH_MAX = 2048
RESET_SPAN = 409                              # values -204..204
RESET_OFF = 204


def clamp(v: int, lim: int) -> int:
    """``min(max(v, -lim), lim)`` (two instructions)."""
    return min_(max_(v, ldi(-lim)), ldi(lim))


def accelerations(theta: int, theta_dot: int, action: int) -> dict:
    """The integer intermediate values of one step (all Q16 unless named)."""
    th, thd = theta, theta_dot
    s16 = mulshr(th, ldi(K_SIN), 12)               # sin theta
    sq = mulshr(th, th, 0)                          # theta^2, Q24 (exact: mul)
    c16 = sub(ldi(ONE16), mulshr(sq, ldi(K_COS), 24))   # cos theta
    w12 = mulshr(thd, thd, 12)                      # theta_dot^2, Q12
    p16 = mulshr(w12, s16, 12)                      # theta_dot^2 sin, Q16
    fm = ldi(K_FM) if action else ldi(-K_FM)        # F / M (select on the action)
    temp = add(fm, mulshr(p16, ldi(K_PM), 20))      # (F + pml thd^2 sin) / M
    gs = mulshr(s16, ldi(K_G), 16)                  # g sin
    ct = mulshr(c16, temp, 16)                      # cos * temp
    num = sub(gs, ct)
    c2 = mulshr(c16, c16, 16)                       # cos^2
    d20 = sub(const(K_D), mulshr(c2, ldi(K_PM), 16))    # D = l (4/3 - mp cos^2 / M), Q20
    y0 = ldi(K_Y0)
    t20 = sub(const(TWO20), mulshr(d20, y0, 20))    # 2 - D y0
    y1 = mulshr(y0, t20, 20)                        # Newton step 1: y0 (2 - D y0)
    t20 = sub(const(TWO20), mulshr(d20, y1, 20))
    y20 = mulshr(y1, t20, 20)                       # Newton step 2: 1/D, Q20
    thacc = mulshr(num, y20, 20)                    # theta acceleration, Q16
    q16 = mulshr(thacc, c16, 16)                    # thacc cos
    xacc = sub(temp, mulshr(q16, ldi(K_PM), 20))    # x acceleration, Q16
    return {"sin": s16, "cos": c16, "temp": temp, "num": num, "d": d20, "inv_d": y20,
            "thetaacc": thacc, "xacc": xacc}


def step(state, action: int):
    """One Euler step; returns ``(new_state, terminated)``; no reset."""
    x, xd, th, thd = state
    acc = accelerations(th, thd, action)
    k = ldi(K_TAU)
    # Euler with the old velocities; each state saturates at its declared range
    # (the .uc's state declarations), which never bites in an episode
    x2 = clamp(add(x, mulshr(xd, k, 24)), X_MAX)            # x += tau x_dot   (Q12)
    xd2 = clamp(add(xd, mulshr(acc["xacc"], k, 28)), V_MAX)  # Q16 * Q24 >> 28
    th2 = clamp(add(th, mulshr(thd, k, 24)), TH_MAX)
    thd2 = clamp(add(thd, mulshr(acc["thetaacc"], k, 28)), V_MAX)
    fail = or_(slt(X_LIM, abs_(x2)), slt(TH_LIM, abs_(th2)))
    return (x2, xd2, th2, thd2), bool(fail)


def reset_value(x23: int) -> int:
    """One reset coordinate from one 23-bit LCG value: -204..204 (Q12)."""
    return sub(mulsh(x23, ldi(RESET_SPAN), 23), ldi(RESET_OFF))


def reset(g: LCG):
    """Reset state from four LCG draws, in gymnasium's order (x, x_dot, theta, theta_dot)."""
    return tuple(reset_value(g.next()) for _ in range(4))


def lcg_next(seed: int) -> int:
    """The LCG as the program computes it: ``zext(mod_add(mod_mul(seed, A), C), 23)``."""
    return zext(addm(mulm(seed, ldi(LCG_A)), const(LCG_C)), 23)


def neuron_step(regs: dict, action: int, gate: int = 1, restart: int = 0,
                hold: int = 0) -> dict:
    """What ``programs/cartpole.uc`` does in one time step.

    ``regs`` holds ``x, x_dot, theta, theta_dot, seed, fresh``; ``action`` is the
    action port's accumulator (> 0 pushes right, anything else left) and ``gate`` the
    gate port's (the program does nothing unless it is > 0).

    * ``fresh`` (initially 1) or ``restart > 0``: draw a start state from the LCG, send
      it with reward 0 (no transition to learn from), clear ``fresh``.
    * ``hold > 0``: a failure sends reward -1 with the failed state and sets ``fresh``,
      so the next gated step draws the start state (gymnasium's terminal observation).
    * otherwise step the physics with the action; on failure the reward is -1 and the
      state is reset from the LCG *in the same step*, so the state sent on is the start
      of the next episode (the TD target ignores s_{t+1} on failure); else reward +1.

    Returns ``{"regs": new registers, "out": {theta, theta_dot, reward, x, x_dot}}``
    (``out`` empty when not gated).
    """
    regs = dict(regs)
    if not gate > 0:
        return {"regs": regs, "out": {}}
    if regs["fresh"] or restart > 0:
        fail, reward = True, 0
        regs["fresh"] = 0
    else:
        s, fail = step((regs["x"], regs["x_dot"], regs["theta"], regs["theta_dot"]),
                       1 if action > 0 else 0)
        regs.update(x=s[0], x_dot=s[1], theta=s[2], theta_dot=s[3])
        reward = -1 if fail else 1
    if fail and reward == -1 and hold > 0:
        fail = False              # keep the failed state; the next gated step resets
        regs["fresh"] = 1
    if fail:
        for k in ("x", "x_dot", "theta", "theta_dot"):
            regs["seed"] = lcg_next(regs["seed"])
            regs[k] = reset_value(regs["seed"])
    out = {"theta": regs["theta"], "theta_dot": regs["theta_dot"], "reward": reward,
           "x": regs["x"], "x_dot": regs["x_dot"]}
    return {"regs": regs, "out": out}
