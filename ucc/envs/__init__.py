"""Gymnasium environments backed by the ucc VM (docs/env.md).

``import ucc`` registers

* ``ucc/CartPole-v0`` (max_episode_steps 200, reward_threshold 195.0) and
* ``ucc/CartPole-v1`` (max_episode_steps 500, reward_threshold 475.0),

whose every step runs ``programs/cartpole.uc`` in the VM
(:class:`ucc.envs.cartpole.VMCartPoleEnv`; ``gymnasium.make_vec(id, num_envs=N)``
runs N of them as N agents of one VM run, :mod:`ucc.envs.vector`).

Importing gymnasium costs about 0.2 s, more than the rest of ``import ucc`` (and of
``ucc compile``) together, so the registration is deferred: if gymnasium is already
imported it happens now, otherwise a one-shot import hook runs it right after
gymnasium's own ``__init__`` has executed.  Nothing is compiled until an environment
is constructed.  :func:`register` may also be called directly (it is idempotent);
``gymnasium.make("ucc:ucc/CartPole-v0")`` works too.
"""
from __future__ import annotations

import sys

ENV_IDS = {
    "ucc/CartPole-v0": (200, 195.0),
    "ucc/CartPole-v1": (500, 475.0),
}
ENTRY_POINT = "ucc.envs.cartpole:VMCartPoleEnv"
VECTOR_ENTRY_POINT = "ucc.envs.vector:VMCartPoleVectorEnv"

__all__ = ["ENV_IDS", "register"]


def register() -> None:
    """Register the ucc environments with gymnasium (once; harmless to repeat)."""
    import gymnasium
    for env_id, (steps, threshold) in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=ENTRY_POINT,
                               vector_entry_point=VECTOR_ENTRY_POINT,
                               max_episode_steps=steps, reward_threshold=threshold)


class _Loader:
    """Wraps gymnasium's loader: execute the module, then register."""

    def __init__(self, inner):
        self.inner = inner

    def create_module(self, spec):
        return self.inner.create_module(spec)

    def exec_module(self, module):
        self.inner.exec_module(module)
        try:
            register()
        except Exception:   # noqa: BLE001 - never break `import gymnasium`
            pass

    def __getattr__(self, name):        # get_resource_reader, is_package, ...
        return getattr(self.inner, name)


class _AfterGymnasium:
    """A one-shot finder: hands out gymnasium's real spec with :class:`_Loader`."""

    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium":
            return None
        _remove_hook()
        spec = None
        for finder in list(sys.meta_path):      # what the import system does next
            find = getattr(finder, "find_spec", None)
            if find is not None:
                spec = find(name, path, target)
                if spec is not None:
                    break
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        spec.loader = _Loader(spec.loader)
        return spec


def _remove_hook() -> None:
    sys.meta_path[:] = [f for f in sys.meta_path if not isinstance(f, _AfterGymnasium)]


def _install() -> None:
    if "gymnasium" in sys.modules:
        try:
            register()
        except Exception:   # noqa: BLE001 - never break `import ucc`; call register()
            pass
    elif not any(isinstance(f, _AfterGymnasium) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterGymnasium())


_install()
