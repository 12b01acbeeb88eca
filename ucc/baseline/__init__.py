"""The float64 CPU Q-learning baseline of the paper, and switches that add the chip's
constraints one at a time (``python -m ucc.baseline --help``)."""
import importlib

# imported on first use (PEP 562): ``ucc run`` reads policies through .policy without
# paying for the trainer and the gymnasium evaluation
_WHERE = {"Evaluation": ".evaluate", "evaluate": ".evaluate", "Policy": ".policy",
          "PolicyError": ".policy", "read": ".policy", "validate": ".policy",
          "write": ".policy", "Config": ".qlearn", "Result": ".qlearn", "train": ".qlearn"}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
