"""The VM's engines as the tests see them: every engine of the registry
(:data:`vm.engines.ENGINES`), and whether one that needs a C or C++ compiler
(:data:`vm.engines.NEEDS_COMPILER`) builds here.  The ``engine`` fixture of
tests/conftest.py is made from these."""
from __future__ import annotations

import functools

from vm.engines import ENGINES, NEEDS_COMPILER

NAMES = list(ENGINES)
"""Every engine's name, in the registry's order (the reference first)."""


@functools.cache
def unavailable(name: str) -> str | None:
    """Why engine ``name`` cannot run here (no working compiler), or None if it can.

    An engine of NEEDS_COMPILER is tried on a one-neuron network: the C or C++ it
    generates must compile and load (``CompilerUnavailable`` otherwise)."""
    if name not in NEEDS_COMPILER:
        return None
    from vm import Simulation
    from vm.engines.compiled import CompilerUnavailable, compiler
    try:
        compiler()
    except CompilerUnavailable as e:
        return str(e)
    from tests.support.vmbuild import add_pop, network, obj
    net = network()
    add_pop(net, "X", obj("nop", [("end",)]), 1)
    try:
        Simulation(net, engine=name)
    except CompilerUnavailable as e:
        return str(e).splitlines()[0]
    return None


def available(name: str) -> bool:
    return unavailable(name) is None
