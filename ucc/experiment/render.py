"""An animated GIF of one greedy episode (``ucc render POLICY.json -o episode.gif``:
:mod:`ucc.cli.experiment`).

The frames are the environment's own ``rgb_array`` renders: gymnasium's (pygame) for
``CartPole-v0``/``-v1`` — drawn with :func:`ucc.envs.render.cartpole_frame` (the same
geometry, numpy only) where pygame is not installed — and the VM environment's for
``ucc/CartPole-v0``/``-v1``.  ``--random P`` replaces each greedy action by a uniform
random one with probability P (the paper's Fig. 1 "random action" videos).  Ties
between the two Q-values are broken at random, as in ``ucc eval``.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

ENVS = ("CartPole-v0", "CartPole-v1", "ucc/CartPole-v0", "ucc/CartPole-v1")


def _frame(env):
    try:
        f = env.render()
    except Exception:   # noqa: BLE001 - gymnasium without pygame: DependencyNotInstalled
        f = None
    if f is None:
        from ucc.envs.render import cartpole_frame
        u = env.unwrapped
        x, _, theta, _ = (float(v) for v in u.state)
        f = cartpole_frame(x, theta, float(getattr(u, "x_threshold", 2.4)))
    return np.asarray(f, dtype=np.uint8)


def episode_frames(policy, env_id: str = "CartPole-v0", seed: int = 0,
                   random_fraction: float = 0.0, max_steps: int | None = None):
    """Play one episode; returns (frames, score)."""
    import gymnasium as gym
    import ucc.envs
    ucc.envs.register()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make(env_id, render_mode="rgb_array")
    try:
        from ucc.discretization import of_policy
        state = of_policy(policy).state
        q = [[float(v) for v in row] for row in policy.q]
        rng = np.random.default_rng([seed, 0x7E57])
        obs, _ = env.reset(seed=seed)
        frames = [_frame(env)]
        score = 0
        while max_steps is None or score < max_steps:
            s = state(float(obs[2]), float(obs[3]))
            a, b = q[0][s], q[1][s]
            act = (0 if a > b else 1) if a != b else int(rng.integers(2))
            if random_fraction and rng.random() < random_fraction:
                act = int(rng.integers(2))
            obs, _, term, trunc, _ = env.step(act)
            score += 1
            frames.append(_frame(env))
            if term or trunc:
                break
        return frames, score
    finally:
        env.close()


def save_gif(frames, path: Path, fps: int = 50, scale: float = 0.5, label: str = "") -> None:
    from PIL import Image, ImageDraw
    imgs = []
    for k, f in enumerate(frames):
        im = Image.fromarray(f)
        if scale != 1.0:
            im = im.resize((max(1, int(im.width * scale)), max(1, int(im.height * scale))),
                           Image.BILINEAR)
        ImageDraw.Draw(im).text((4, 4), f"{label}step {k}", fill=(0, 0, 0))
        imgs.append(im.convert("P", palette=Image.ADAPTIVE, colors=64))
    from ucc.atomic import atomic_writer
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_writer(path) as f:
        imgs[0].save(f, format="GIF", save_all=True, append_images=imgs[1:],
                     duration=max(20, int(round(1000 / fps))), loop=0, disposal=2)
