"""Read, validate and write ``ucc-policy/1`` files (DESIGN.md section 6).

A policy is JSON::

    {"format": "ucc-policy/1",
     "features": ["theta", "theta_dot"],
     "edges": [[5 floats, rad], [11 floats, rad/s]],
     "q": [[72 numbers for action 0 = push left], [72 for action 1 = push right]],
     "discretization": "paper" | "tuned",
     ...metadata (platform, seed, updates, early_stop, switches, ...)}

``discretization`` names how a value's bin is computed (ucc.discretization): ``tuned``
is ``bin = numpy.digitize(value, edges)`` per feature over the file's edges; ``paper``
is the paper's source's round() bucketing, whose digitize-equivalent edges the file
records.  A file without the key (written before discretizations were named) is
``tuned``.  The state index is row-major over the features
(``bin_theta * 12 + bin_theta_dot``).  Greedy play breaks ties at random.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

from .atomic import write_json_atomic

FORMAT = "ucc-policy/1"
FEATURES = ("theta", "theta_dot")
N_EDGES = (5, 11)
N_STATES = (N_EDGES[0] + 1) * (N_EDGES[1] + 1)   # 72
N_ACTIONS = 2
OLD_DISCRETIZATION = "tuned"        # files without the key


class PolicyError(ValueError):
    """A policy file or object that does not follow ucc-policy/1."""


@dataclass
class Policy:
    edges: list[list[float]]
    q: list[list[float]]
    meta: dict[str, Any] = field(default_factory=dict)
    features: tuple[str, ...] = FEATURES
    discretization: str = OLD_DISCRETIZATION

    def to_json(self) -> dict[str, Any]:
        d: dict[str, Any] = {"format": FORMAT, "features": list(self.features),
                             "edges": [list(map(float, e)) for e in self.edges],
                             "q": [[_num(v) for v in row] for row in self.q],
                             "discretization": self.discretization}
        for k, v in self.meta.items():
            if k in d:
                raise PolicyError(f"metadata key {k!r} collides with a ucc-policy/1 field")
            d[k] = v
        return d


def _num(v):
    """Ints stay ints (the chip's Q-table); floats stay floats (the CPU's)."""
    if isinstance(v, bool):
        raise PolicyError("a Q-value must be a number, not a boolean")
    if isinstance(v, int) or (hasattr(v, "dtype") and v.dtype.kind in "iu"):
        return int(v)
    return float(v)


def validate(d: Any, where: str = "policy") -> Policy:
    """Check a decoded JSON object; return a :class:`Policy` or raise PolicyError."""
    if not isinstance(d, dict):
        raise PolicyError(f"{where}: expected a JSON object, got {type(d).__name__}")
    fmt = d.get("format")
    if fmt != FORMAT:
        raise PolicyError(f"{where}: 'format' must be {FORMAT!r}, got {fmt!r}")
    feats = d.get("features")
    if feats != list(FEATURES):
        raise PolicyError(f"{where}: 'features' must be {list(FEATURES)!r}, got {feats!r}")
    edges = d.get("edges")
    if not isinstance(edges, list) or len(edges) != 2:
        raise PolicyError(f"{where}: 'edges' must be a list of 2 lists (one per feature)")
    for k, (e, n) in enumerate(zip(edges, N_EDGES)):
        name = f"{where}: edges[{k}] ({FEATURES[k]})"
        if not isinstance(e, list) or len(e) != n:
            raise PolicyError(f"{name}: expected a list of {n} numbers")
        for j, v in enumerate(e):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (
                    isinstance(v, int) and abs(v).bit_length() > 63) or (
                    isinstance(v, float) and not math.isfinite(v)):
                raise PolicyError(f"{name}[{j}]: expected a finite number of at most 64 "
                                  f"bits, got {str(v)[:40]}")
        if any(not (a < b) for a, b in zip(e, e[1:])):
            raise PolicyError(f"{name}: edges must be strictly increasing, got {e!r}")
    q = d.get("q")
    if not isinstance(q, list) or len(q) != N_ACTIONS:
        raise PolicyError(f"{where}: 'q' must be a list of {N_ACTIONS} lists "
                          "(action 0 = push left, action 1 = push right)")
    for a, row in enumerate(q):
        if not isinstance(row, list) or len(row) != N_STATES:
            raise PolicyError(f"{where}: q[{a}] must be a list of {N_STATES} numbers")
        for s, v in enumerate(row):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (
                    isinstance(v, int) and abs(v).bit_length() > 63) or (
                    isinstance(v, float) and not math.isfinite(v)):
                raise PolicyError(f"{where}: q[{a}][{s}]: expected a finite number of at "
                                  f"most 64 bits, got {str(v)[:40]}")
    disc = d.get("discretization", OLD_DISCRETIZATION)
    if not isinstance(disc, str) or not disc.isidentifier():
        raise PolicyError(f"{where}: 'discretization' must be a name (paper, tuned), "
                          f"got {disc!r}")
    meta = {k: v for k, v in d.items()
            if k not in ("format", "features", "edges", "q", "discretization")}
    return Policy(edges=[[float(v) for v in e] for e in edges],
                  q=[list(row) for row in q], meta=meta, discretization=disc)


MAX_POLICY_BYTES = 16 << 20


def read(path: str | os.PathLike) -> Policy:
    """A policy file: a regular file of at most 16 MB of UTF-8 JSON, validated."""
    try:
        from .files import read_regular
        d = json.loads(read_regular(path, MAX_POLICY_BYTES).decode("utf-8"))
    except FileNotFoundError:
        from .diag import did_you_mean_file
        near = did_you_mean_file(path)
        raise PolicyError(f"{path}: no such file" + (f"; {near}" if near else "")) from None
    except json.JSONDecodeError as e:
        raise PolicyError(f"{path}:{e.lineno}:{e.colno}: not valid JSON: {e.msg}") from None
    except UnicodeDecodeError as e:
        raise PolicyError(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except RecursionError:
        raise PolicyError(f"{path}: not a policy (JSON nested too deeply)") from None
    except ValueError as e:                       # an integer of thousands of digits
        raise PolicyError(f"{path}: not a policy (an integer of thousands of digits: "
                          f"{str(e)[:60]})") from None
    except OSError as e:
        raise PolicyError(f"{path}: cannot read: {e.strerror or e}") from None
    return validate(d, str(path))


def write(path: str | os.PathLike, policy: Policy) -> None:
    """Write atomically: a temporary file in the same directory, then os.replace."""
    d = policy.to_json()
    validate(d, str(path))
    write_json_atomic(path, d)


