"""The lanes engine: the network as C++ with agents in SIMD lanes (vm.codegen.lanes).

Same contract as :class:`vm.engines.compiled.CompiledEngine` (it reuses its build cache, pointer
table, parity bookkeeping and fault reporting); only the generated code differs: blocks
of agents run in lockstep, one vector operation per instruction, with predicated
forward branches.  Lanes are int32 (16 agents per 512-bit vector) where the profile's
widths allow it, else int64 (8 agents); ``UCC_LANES=64`` forces int64 lanes.  An int32
library checks that every register, trace, weight, tag and payload of the State lies
in its range (only host writes can break that): the weights once per call, the rest
block by block before each gather; the blocks that fail (or the whole call, for a
weight) run on the int64 library instead (built on first need), so results never
depend on it.  ``engine="auto"`` uses it from ``vm.sim.LANES_MIN_AGENTS`` agents on, and
for one agent when probes are recorded or the network learns (vm.sim.auto_engines).

Built with ``-O2 -march=native`` by default (the CPU's vector width; the cache key
holds the CPU's identity), or ``UCC_COPT``.  The skip memos live inside a block's buffer
for one call, so host writes between calls need no invalidation.  Probes are recorded in
the C++ (:meth:`LanesEngine.run_probed`), so a probed run is one call too.
"""
from __future__ import annotations

import ctypes
import os

import numpy as np

from ..codegen import lanes as cgen_lanes
from ..codegen.lanes_step import NO_MEMORY, OUT_OF_RANGE, REFUSED, REFUSED_MARK

from .compiled import FLAGS, CompiledEngine, build, cxx_compiler
from ..faults import VMFault

# C++ for the vector extensions' ?:, without exceptions or RTTI (no C++ runtime needed)
LANE_FLAGS = ["-x", "c++", "-fno-exceptions", "-fno-rtti"] + (
    FLAGS if os.environ.get("UCC_COPT") else ["-O2", "-march=native"] + FLAGS[1:])


def lane_bits(profile) -> int:
    """32 (int32 lanes) unless ``UCC_LANES=64`` or the profile's widths need int64."""
    if os.environ.get("UCC_LANES") == "64" or not cgen_lanes.fits32(profile):
        return 64
    return 32


class LanesEngine(CompiledEngine):
    name = "lanes"
    flags = LANE_FLAGS
    compiler = staticmethod(cxx_compiler)

    def __init__(self, state, *args, **kw):
        self.bits = lane_bits(state.net.profile)
        self.codegen = lambda net, pops, conns: cgen_lanes.generate_cached(net, pops, conns,
                                                                           self.bits)
        super().__init__(state, *args, **kw)
        self.libs = {self.bits: (self.lib, self.layout)}
        self._called = False
        self.refused = 0
        self._declare(self.lib)

    @staticmethod
    def _declare(lib) -> None:
        fn = lib.ucc_run_probed
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int64, ctypes.c_void_p]

    def _wide(self):
        """The int64 library and its layout (same pointer table), built on first need."""
        if 64 not in self.libs:
            src, layout = cgen_lanes.generate_cached(self.st.net, self.pops, self.conns, 64)
            lib, _ = build(src, self.flags, self.compiler(), self.name)
            self._declare(lib)
            self.libs[64] = (lib, layout)
        return self.libs[64]

    def _entry(self, io, call) -> int:
        """``call(lib, layout, io)`` on the int32 library; the agents of the blocks it
        refused (checked before each block's gather) then run on the int64 library
        (same pointer table; built on first need), or the whole call does when a weight
        is out of range (checked before anything runs).  Agents are independent, so
        the State ends as if every agent had run on int64 lanes."""
        lib, layout = self.libs[self.bits]
        io[7] = int(not self._called)          # the first call prefaults the State
        io[8] = 0
        self._called = True
        bad = call(lib, layout, io)
        # agents of the last call that ran on int64 lanes (diagnostics, tests)
        self.refused = (self.st.agents if bad & OUT_OF_RANGE else
                        int((self.faults[:, 1] == REFUSED_MARK).sum()) if bad & REFUSED else 0)
        if self.bits == 32 and bad & (OUT_OF_RANGE | REFUSED):
            lib, layout = self._wide()
            io[7], io[8] = 0, int(not bad & OUT_OF_RANGE)
            bad = (0 if bad & OUT_OF_RANGE else bad & ~REFUSED) | call(lib, layout, io)
            io[8] = 0
        if bad & NO_MEMORY:
            raise MemoryError("the lanes engine could not allocate a block's buffer")
        return bad

    def run(self, steps: int) -> None:
        self._call(steps, lambda io: self._entry(io, lambda lib, layout, io: lib.ucc_run(
            self.ptrs, io.ctypes.data, self.faults.ctypes.data)))

    def run_probed(self, steps: int, probes) -> tuple[list[np.ndarray], VMFault | None]:
        """Run ``steps`` steps in one call, recording each probe after every step in C
        (a probed run otherwise steps one call per step: a gather and scatter of every
        block each).  Returns one int32 (steps, agents, neurons) array per probe, as
        many steps as completed, and the fault that stopped the run, if any."""
        st = self.st
        A = st.agents
        index = {ps.pop.name: k for k, ps in enumerate(self.pops)}
        picks, arrays = [], []
        for p in probes:
            k = index[p.pop]
            arr = np.zeros((steps, A, self.pops[k].pop.size), np.int32)
            picks.append((k, p, arr))
            arrays.append(arr)

        def call(lib, layout, io):
            rows, outs = [], []
            for k, p, arr in picks:
                row = layout.probe_rows.get((k, p.kind, p.index))
                if row is None:        # a register no instruction names: it never changes
                    arr[:] = self.pops[k].regs[p.index].astype(np.int32)
                else:
                    rows.append(row)
                    outs.append(arr)
            table = np.array(rows or [(0,) * 6], np.int64)
            ptrs = (ctypes.POINTER(ctypes.c_int32) * max(len(outs), 1))(
                *[a.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)) for a in outs])
            return lib.ucc_run_probed(self.ptrs, io.ctypes.data, self.faults.ctypes.data,
                                      table.ctypes.data, len(rows),
                                      ctypes.cast(ptrs, ctypes.c_void_p))

        start = st.step
        try:
            self._call(steps, lambda io: self._entry(io, call))
        except VMFault as f:
            done = f.step - start          # steps before the faulting one are complete
            return [a[:done] for a in arrays], f
        return arrays, None
