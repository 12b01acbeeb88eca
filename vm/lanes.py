"""The lanes engine: the network as C++ with agents in SIMD lanes (ucc.backend.cgen_lanes).

Same contract as :class:`vm.compiled.CompiledEngine` (it reuses its build cache, pointer
table, parity bookkeeping and fault reporting); only the generated code differs: blocks
of ``cgen_lanes.LB`` (8) agents run in lockstep, one vector operation per instruction,
with predicated forward branches.  With one agent 7 of 8 lanes idle, so
``engine="auto"`` uses it from ``vm.sim.LANES_MIN_AGENTS`` agents on.

Built with ``-O2 -march=native`` by default (the CPU's vector width; the cache key
holds the CPU's identity), or ``UCC_COPT``.  The skip memos live inside a block's buffer
for one call, so host writes between calls need no invalidation.  Probes are recorded in
the C++ (:meth:`LanesEngine.run_probed`), so a probed run is one call too.
"""
from __future__ import annotations

import ctypes
import os

import numpy as np

from ucc.backend import cgen_lanes

from .compiled import FLAGS, CompiledEngine
from .faults import VMFault

# C++ for the vector extensions' ?:, without exceptions or RTTI (no C++ runtime needed)
LANE_FLAGS = ["-x", "c++", "-fno-exceptions", "-fno-rtti"] + (
    FLAGS if os.environ.get("UCC_COPT") else ["-O2", "-march=native"] + FLAGS[1:])


class LanesEngine(CompiledEngine):
    name = "lanes"
    codegen = staticmethod(cgen_lanes.generate)
    flags = LANE_FLAGS

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        fn = self.lib.ucc_run_probed
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int64, ctypes.c_void_p]

    def run_probed(self, steps: int, probes) -> tuple[list[np.ndarray], VMFault | None]:
        """Run ``steps`` steps in one call, recording each probe after every step in C
        (a probed run otherwise steps one call per step: a gather and scatter of every
        block each).  Returns one int32 (steps, agents, neurons) array per probe, as
        many steps as completed, and the fault that stopped the run, if any."""
        st = self.st
        A = st.agents
        index = {ps.pop.name: k for k, ps in enumerate(self.pops)}
        rows, outs, arrays = [], [], []
        for p in probes:
            k = index[p.pop]
            ps = self.pops[k]
            arr = np.zeros((steps, A, ps.pop.size), np.int32)
            row = self.layout.probe_rows.get((k, p.kind, p.index))
            if row is None:            # a register no instruction names: it never changes
                arr[:] = ps.regs[p.index].astype(np.int32)
            else:
                rows.append(row)
                outs.append(arr)
            arrays.append(arr)
        table = np.array(rows or [(0,) * 6], np.int64)
        ptrs = (ctypes.POINTER(ctypes.c_int32) * max(len(outs), 1))(
            *[a.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)) for a in outs])
        start = st.step
        try:
            self._call(steps, lambda io: self.lib.ucc_run_probed(
                self.ptrs, io.ctypes.data, self.faults.ctypes.data, table.ctypes.data,
                len(rows), ctypes.cast(ptrs, ctypes.c_void_p)))
        except VMFault as f:
            done = f.step - start          # steps before the faulting one are complete
            return [a[:done] for a in arrays], f
        return arrays, None
