from . import envs as _envs  # noqa: F401  registers ucc/CartPole-v0, -v1 with gymnasium (lazily)
