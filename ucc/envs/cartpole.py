"""``ucc/CartPole-v0`` / ``-v1``: gymnasium's CartPole, every step run in the ucc VM.

The environment is a one-neuron network of ``programs/cartpole.uc`` (the paper's Cp
neuron) in a :class:`vm.sim.Simulation` with one agent.  Each ``step(a)`` injects
``gate = 1``, ``hold = 1`` and ``action = +1`` (a = 1, push right) or ``-1`` (a = 0,
push left), runs one VM time step and reads the five output ports; the observation is
``[x_out, x_dot_out, theta_out, theta_dot_out] / 4096`` (float32, exact), the episode
terminates when ``reward_out == -1`` (|x| > 2.4 m or |theta| > 12 degrees, decided by
the neuron in Q12), and the reward is 1.0 per step as in gymnasium.  With ``hold``
the neuron sends the failed state (the terminal observation) and draws the next start
state only when asked.  Details, the seed mapping and measurements: docs/env.md.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import logger, spaces

from ucc.fixedpoint.lcg import MASK as LCG_MASK
from ucc.fixedpoint.lcg import seeds_from

ONE = 4096                                   # Q12: 4096 = 1.0
STATE_REGS = ("x", "x_dot", "theta", "theta_dot")
OUT_PORTS = ("x_out", "x_dot_out", "theta_out", "theta_dot_out", "reward_out")
# the declared ranges of the state registers (programs/cartpole.uc), in Q12; inside
# them ucc lint proves that no instruction of the program can overflow
STATE_LIMITS = (16384, 65536, 2048, 65536)
POP = "cp"
NET_TEXT = f"populations:\n  {POP}:\n    program: {{program}}\n    size: 1\n"


def default_program() -> Path:
    """The built-in ``programs/cartpole.uc`` (ucc.builtin: package data when installed,
    the checkout's folder otherwise)."""
    from ucc.builtin import PROGRAMS, data_dir
    return data_dir(PROGRAMS) / "cartpole.uc"


@functools.lru_cache(maxsize=8)
def _network(program: str):
    from vm.loader import loads_network
    path = Path(program)
    if not path.is_file():
        raise FileNotFoundError(
            f"ucc/CartPole: the CartPole neuron program {path} is missing; pass "
            "program=PATH (a cartpole.uc) to gymnasium.make, or leave it out for the "
            "built-in programs/cartpole.uc")
    # the network 'file' sits beside the program so that the relative path resolves
    return loads_network(NET_TEXT.format(program=path.name),
                         str(path.parent / "<ucc-env>.yaml"))


def network(program: str | Path | None = None):
    """The one-neuron network (compiled once per process and program)."""
    return _network(str(Path(program or default_program()).resolve()))


def seed_register(seed: int) -> int:
    """The neuron's 23-bit LCG seed for ``reset(seed=seed)``:
    ``SeedSequence(seed).generate_state(1, uint32)[0] mod 2^23``."""
    return seeds_from(int(seed), 1)[0]


def to_q12(value: float) -> int:
    """SI float -> Q12 integer, rounded to nearest (ties toward +inf, like mulshr)."""
    return math.floor(float(value) * ONE + 0.5)


def start_option(options: dict[str, Any] | None):
    """The ``state`` reset option (or None); any other option is an error."""
    if not options:
        return None
    unknown = sorted(set(options) - {"state"})
    if unknown:
        raise ValueError(f"ucc/CartPole: unknown reset option(s) {unknown}; "
                         "the only option is 'state': [x, x_dot, theta, theta_dot]")
    return options.get("state")


class VMCartPoleEnv(gym.Env):
    """CartPole whose dynamics, failure test and resets run as microcode in the ucc VM.

    Spaces and thresholds are gymnasium's ``CartPoleEnv``'s.  Keyword arguments:
    ``render_mode`` (None or ``"rgb_array"``: numpy frames, no pygame), ``engine``
    (the VM engine, ``"reference"`` — the fastest for one neuron — or ``"batched"``),
    ``program`` (another build of ``cartpole.uc``; default programs/cartpole.uc).

    ``reset(seed=s)`` sets the neuron's LCG register to :func:`seed_register` ``(s)``;
    ``reset()`` continues the neuron's own LCG stream (the first unseeded reset seeds
    it from ``np_random``).  ``reset(options={"state": [x, x_dot, theta, theta_dot]})``
    starts from that state (SI units, rounded to Q12; must lie inside the registers'
    declared ranges |x| <= 4 m, |x_dot| <= 16 m/s, |theta| <= 0.5 rad,
    |theta_dot| <= 16 rad/s).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, render_mode: str | None = None, engine: str = "reference",
                 program: str | Path | None = None):
        from vm.sim import Simulation
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.gravity, self.masscart, self.masspole = 9.8, 1.0, 0.1
        self.length, self.force_mag, self.tau = 0.5, 10.0, 0.02
        self.theta_threshold_radians = 12 * 2 * math.pi / 360
        self.x_threshold = 2.4
        high = np.array([self.x_threshold * 2, np.inf, self.theta_threshold_radians * 2,
                         np.inf], dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)

        self.engine = engine
        self._sim = Simulation(network(program), agents=1, seed=0, engine=engine)
        ps = self._sim.state.pops[POP]
        self._in = {p: ps.prog.inputs[p] for p in ("gate", "action", "restart", "hold")}
        self._out = [ps.prog.outputs[p] for p in OUT_PORTS]
        self._q: tuple[int, int, int, int] | None = None    # the state, Q12
        self._seeded = False
        self._steps_beyond_terminated: int | None = None

    # ------------------------------------------------------------ the VM
    def _vm_step(self, action: int, restart: bool = False) -> tuple[int, ...]:
        """One gated VM step; returns the five outputs (x, x_dot, theta, theta_dot, r).

        Injection and reads go straight to the population's arrays (what
        ``Simulation.inject`` / ``Simulation.get`` do, without their per-call name
        lookups: about 60 us of the ~150 us per step)."""
        ps = self._sim.state.pops[POP]
        pend = ps.pending
        pend[self._in["gate"], 0, 0] += 1
        pend[self._in["hold"], 0, 0] += 1
        pend[self._in["action"], 0, 0] += 1 if action == 1 else -1
        if restart:
            pend[self._in["restart"], 0, 0] += 1
        ps.has_pending = True
        self._sim.step()
        out, sent = ps.out, ps.sent          # (swapped by the VM every step)
        if not all(sent[k, 0, 0] for k in self._out):
            raise RuntimeError("ucc/CartPole: the cartpole neuron did not send its outputs")
        return tuple(int(out[k, 0, 0]) for k in self._out)

    def _set_state(self, q) -> None:
        for name, v in zip(STATE_REGS, q):
            self._sim.set(POP, name, v)
        self._sim.set(POP, "fresh", 0)

    @property
    def q12_state(self) -> tuple[int, int, int, int] | None:
        """The state as the neuron holds it: Q12 integers (x, x_dot, theta, theta_dot)."""
        return self._q

    @property
    def state(self) -> np.ndarray | None:
        """The state in SI units (float64, exactly the Q12 values / 4096).  Assigning
        to it, as one does with gymnasium's CartPoleEnv, writes the neuron's registers
        (rounded to Q12, like ``reset(options={"state": ...})`` but keeping the
        episode's bookkeeping)."""
        return None if self._q is None else np.array(self._q, dtype=np.float64) / ONE

    @state.setter
    def state(self, value) -> None:
        q = self._parse_state(value)
        self._set_state(q)
        self._q = q

    def _obs(self) -> np.ndarray:
        return (np.array(self._q, dtype=np.float64) / ONE).astype(np.float32)

    # ------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        start = start_option(options)
        if start is not None:
            q = self._parse_state(start)         # validate before touching the VM
        if seed is not None:
            self._sim.set(POP, "seed", seed_register(seed))
            self._seeded = True
        elif not self._seeded:
            self._sim.set(POP, "seed", int(self.np_random.integers(LCG_MASK + 1)))
            self._seeded = True
        if start is not None:
            self._set_state(q)
            self._q = q
        else:
            out = self._vm_step(0, restart=True)   # draw a start state (reward 0)
            if out[4] != 0:
                raise RuntimeError(f"ucc/CartPole: a restart step sent reward {out[4]}, not 0")
            self._q = out[:4]
        self._steps_beyond_terminated = None
        return self._obs(), {}

    @staticmethod
    def _parse_state(start) -> tuple[int, int, int, int]:
        try:
            vals = [float(v) for v in np.asarray(start, dtype=np.float64).reshape(-1)]
        except (TypeError, ValueError):
            raise ValueError(f"ucc/CartPole: options['state'] must be 4 numbers "
                             f"[x, x_dot, theta, theta_dot], got {start!r}") from None
        if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
            raise ValueError(f"ucc/CartPole: options['state'] must be 4 finite numbers "
                             f"[x, x_dot, theta, theta_dot], got {start!r}")
        q = tuple(to_q12(v) for v in vals)
        for name, v, lim in zip(STATE_REGS, q, STATE_LIMITS):
            if abs(v) > lim:
                raise ValueError(f"ucc/CartPole: options['state'] {name} = {v / ONE:g} is "
                                 f"outside the neuron's range +-{lim / ONE:g}")
        return q  # type: ignore[return-value]

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"{action!r} ({type(action)}) invalid: the actions are 0 "
                             "(push left) and 1 (push right)")
        if self._q is None:
            raise RuntimeError("Call reset before using step method.")
        if self._steps_beyond_terminated is not None:
            # after a failure the neuron waits for a restart (fresh = 1); gymnasium
            # keeps integrating, so let the neuron do the same from the failed state
            self._sim.set(POP, "fresh", 0)
        *q, r = self._vm_step(int(action))
        if r not in (1, -1):
            raise RuntimeError(f"ucc/CartPole: the neuron sent reward {r} on a step")
        self._q = tuple(q)  # type: ignore[assignment]
        terminated = r == -1
        if not terminated:
            reward = 1.0
        elif self._steps_beyond_terminated is None:
            self._steps_beyond_terminated = 0
            reward = 1.0
        else:
            if self._steps_beyond_terminated == 0:
                logger.warn(
                    "You are calling 'step()' even though this environment has already "
                    "returned terminated = True. You should always call 'reset()' once "
                    "you receive 'terminated = True' -- any further steps are undefined "
                    "behavior.")
            self._steps_beyond_terminated += 1
            reward = 0.0
        return self._obs(), reward, terminated, False, {}

    def render(self):
        if self.render_mode is None:
            logger.warn("You are calling render method without specifying any render "
                        "mode; use gymnasium.make(..., render_mode='rgb_array')")
            return None
        from .render import cartpole_frame
        if self._q is None:
            return cartpole_frame(0.0, 0.0, self.x_threshold)
        return cartpole_frame(self._q[0] / ONE, self._q[2] / ONE, self.x_threshold)

    def close(self):
        pass
