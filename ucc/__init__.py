"""ucc: an open microcode toolchain and VM for Loihi-like neuromorphic chips."""
from . import envs as _envs  # noqa: F401  registers ucc/CartPole-v0, -v1 with gymnasium (lazily)


def __getattr__(name: str):
    """``ucc.__version__``: the installed distribution's version (read on first use, so
    that importing ucc stays as cheap as it was)."""
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version
        try:
            return version("ucc")
        except PackageNotFoundError:          # run from a checkout that is not installed
            return "0+unknown"
    raise AttributeError(f"module 'ucc' has no attribute {name!r}")
