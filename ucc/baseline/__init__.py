"""The float64 CPU Q-learning baseline of the paper, and switches that add the chip's
constraints one at a time (``python -m ucc.baseline --help``)."""
from .evaluate import Evaluation, evaluate
from .policy import Policy, PolicyError, read, validate, write
from .qlearn import Config, Result, train

__all__ = ["Config", "Evaluation", "Policy", "PolicyError", "Result", "evaluate", "read",
           "train", "validate", "write"]
