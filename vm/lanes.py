"""The lanes engine: the compiled engine's C, but agents in SIMD lanes (ucc.backend.cgen_lanes).

Same contract as :class:`vm.compiled.CompiledEngine` (it reuses its build cache, pointer
table, parity bookkeeping and fault reporting); only the generated C differs: blocks of
``cgen_lanes.LB`` agents run in lockstep, one vector operation per instruction, with
predicated forward branches.  It pays off from a few dozen agents on; with one agent
15 of 16 lanes idle, so ``ucc run`` picks ``compiled`` there (vm.cli.pick_engine).

Built with ``-O2 -march=native`` by default (the CPU's vector width; the cache key
holds the CPU's identity), or ``UCC_COPT``.  The skip memos live inside a block's buffer
for one call, so host writes between calls need no invalidation.
"""
from __future__ import annotations

import os

from ucc.backend import cgen_lanes

from .compiled import FLAGS, CompiledEngine

# C++ for the vector extensions' ?:, without exceptions or RTTI (no C++ runtime needed)
LANE_FLAGS = ["-x", "c++", "-fno-exceptions", "-fno-rtti"] + (
    FLAGS if os.environ.get("UCC_COPT") else ["-O2", "-march=native"] + FLAGS[1:])


class LanesEngine(CompiledEngine):
    name = "lanes"
    codegen = staticmethod(cgen_lanes.generate)
    flags = LANE_FLAGS
