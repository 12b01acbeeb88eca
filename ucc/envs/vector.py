"""``gym.make_vec("ucc/CartPole-v0", num_envs=N)``: N CartPoles as N agents of one VM run.

The batched engine steps all agents of a :class:`vm.sim.Simulation` at once, so one
VM time step serves every sub-environment (about 0.8 us per agent-step at 1000
agents, against 64 us for the one-agent environment).  Semantics are gymnasium's
``CartPoleVectorEnv``'s: next-step autoreset (a sub-environment that terminated or
was truncated restarts on the following ``step``, which returns its start state
with reward 0 and no termination), truncation at ``max_episode_steps``.  Each
sub-environment k is bit for bit a :class:`~ucc.envs.cartpole.VMCartPoleEnv` reset
with seed ``seed + k`` (``tests/envs/test_vector.py``).  docs/env.md.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ucc.fixedpoint.lcg import MASK as LCG_MASK

from .cartpole import ONE, OUT_PORTS, POP, VMCartPoleEnv, network, seed_register, start_option


class VMCartPoleVectorEnv(VectorEnv):
    metadata = {"render_modes": [], "render_fps": 50,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 500,
                 render_mode: str | None = None, engine: str = "batched",
                 program: str | Path | None = None):
        from vm.sim import Simulation
        if render_mode is not None:
            raise ValueError("ucc/CartPole vector environments do not render; "
                             "use gymnasium.make(..., render_mode='rgb_array')")
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = None
        high = np.array([2.4 * 2, np.inf, 12 * 2 * np.pi / 360 * 2, np.inf],
                        dtype=np.float32)                 # gymnasium's CartPole bounds
        self.single_action_space = spaces.Discrete(2)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.single_observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.engine = engine
        self._sim = Simulation(network(program), agents=self.num_envs, seed=0,
                               engine=engine)
        ps = self._sim.state.pops[POP]
        self._in = {p: ps.prog.inputs[p] for p in ("gate", "action", "restart", "hold")}
        self._out = [ps.prog.outputs[p] for p in OUT_PORTS]
        self._q: np.ndarray | None = None                  # (num_envs, 4) Q12
        self._seeded = False
        self.steps = np.zeros(self.num_envs, dtype=np.int32)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)

    def _vm_step(self, push: np.ndarray, restart: np.ndarray) -> np.ndarray:
        """One gated VM step of every agent; returns the outputs (5, num_envs)."""
        ps = self._sim.state.pops[POP]
        pend = ps.pending
        pend[self._in["gate"], :, 0] += 1
        pend[self._in["hold"], :, 0] += 1
        pend[self._in["action"], :, 0] += push
        pend[self._in["restart"], :, 0] += restart
        ps.has_pending = True
        self._sim.step()
        if not ps.sent[self._out, :, 0].all():
            raise RuntimeError("ucc/CartPole: the cartpole neuron did not send its outputs")
        return ps.out[self._out, :, 0].copy()

    @property
    def q12_state(self) -> np.ndarray | None:
        """(num_envs, 4) int64: x, x_dot, theta, theta_dot as the neurons hold them."""
        return None if self._q is None else self._q.copy()

    def _obs(self) -> np.ndarray:
        return (self._q / ONE).astype(np.float32)

    def reset(self, *, seed: int | list[int] | None = None,
              options: dict[str, Any] | None = None):
        super().reset(seed=seed if not isinstance(seed, (list, tuple)) else seed[0])
        start = start_option(options)
        if start is not None:
            try:
                arr = np.asarray(start, dtype=np.float64)
            except (TypeError, ValueError):
                arr = np.zeros(0)
            if arr.shape not in ((4,), (1, 4), (self.num_envs, 4)):
                raise ValueError("ucc/CartPole: options['state'] must be 4 numbers or a "
                                 f"({self.num_envs}, 4) array, got {start!r}")
            rows = np.broadcast_to(arr.reshape(-1, 4), (self.num_envs, 4))
            q = np.array([VMCartPoleEnv._parse_state(r) for r in rows], dtype=np.int64)
        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple)) else \
                [int(seed) + k for k in range(self.num_envs)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
            self._sim.set(POP, "seed", np.array([[seed_register(s)] for s in seeds]))
            self._seeded = True
        elif not self._seeded:
            self._sim.set(POP, "seed", self.np_random.integers(LCG_MASK + 1,
                                                               size=(self.num_envs, 1)))
            self._seeded = True
        if start is not None:
            for k, name in enumerate(("x", "x_dot", "theta", "theta_dot")):
                self._sim.set(POP, name, q[:, k:k + 1])
            self._sim.set(POP, "fresh", 0)
            self._q = q
        else:
            out = self._vm_step(np.full(self.num_envs, -1, dtype=np.int64),
                                np.ones(self.num_envs, dtype=np.int64))
            self._q = out[:4].T.copy()
        self.steps[:] = 0
        self.prev_done[:] = False
        return self._obs(), {}

    def step(self, actions):
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not np.isin(a, (0, 1)).all():
            raise ValueError(f"{actions!r} invalid: one action 0 (left) or 1 (right) per "
                             f"environment ({self.num_envs})")
        if self._q is None:
            raise RuntimeError("Call reset before using step method.")
        restart = self.prev_done
        out = self._vm_step(np.where(a == 1, 1, -1).astype(np.int64),
                            restart.astype(np.int64))
        self._q = out[:4].T.copy()
        terminated = out[4] == -1
        self.steps += 1
        truncated = self.steps >= self.max_episode_steps
        reward = np.ones(self.num_envs, dtype=np.float32)
        reward[restart] = 0.0
        terminated[restart] = False
        truncated[restart] = False
        self.steps[restart] = 0
        self.prev_done = terminated | truncated
        return self._obs(), reward, terminated, truncated, {}
