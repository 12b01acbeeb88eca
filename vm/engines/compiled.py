"""The compiled engine: the network translated to C (vm.codegen.cgen), built with the
system C compiler, run through ctypes on the State's own numpy arrays.

State stays the single source of truth: the C code reads and writes ``regs``, ``acc``,
``out``/``sent`` (both buffers of the swap), ``traces``, the overflow counters, weights
and tags in place, so ``Simulation.get/set/inject/weights`` keep working between steps.
``step()`` runs one step; ``run(n)`` runs n steps in one call (agents in parallel with
OpenMP when there are many; ``UCC_THREADS`` caps the thread count).

Built libraries are cached in ``$UCC_CACHE`` (default ``~/.cache/ucc``) under the SHA-256
of the generated source and the compiler flags, written atomically.  Without a C compiler
:class:`CompilerUnavailable` is raised (``vm.sim`` callers may fall back to ``batched``).

Skipping work (exact): a population's agent slice is skipped when its input is all zero
and its last run with all-zero input changed nothing (no register, trace, counter or
spike); ``Simulation.set`` (ps.idle = False) invalidates that.  Learning sweeps every
synapse every step (networks that learn run on the lanes engine by default).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ..codegen import cgen
from ..cost import COMPILE_SECONDS_PER_BYTE, worker_threads
from ucc import status
from ucc.paths import cache_root

from ..faults import fault_from
from ..state import State

I64 = np.int64
# -O2 by default.  -O3 -march=native (UCC_COPT="-O3 -march=native") ran qlearn.yaml ~15%
# faster and passed tests/engines bit for bit, but compiles 2.5x slower (5 s vs 2 s).
# The generated C is integer-only and free of undefined behaviour, so any level is exact;
# the cache key includes the flags and the CPU's identity (-march=native is machine-specific).
FLAGS = (os.environ.get("UCC_COPT") or "-O2").split() + ["-shared", "-fPIC", "-fopenmp", "-w"]
_LIBS: dict[str, ctypes.CDLL] = {}


class CompilerUnavailable(RuntimeError):
    """No working C compiler: use the batched engine instead."""


def cache_dir() -> Path:
    return Path(cache_root())


def _command(var: str) -> list[str]:
    """``$var`` split as a shell would (``CC="ccache gcc"``); [] when unset or empty."""
    env = os.environ.get(var)
    try:
        return shlex.split(env) if env else []
    except ValueError as e:                     # an unbalanced quote
        raise CompilerUnavailable(f"${var}={env!r} is not a command: {e}") from None


def _usable(cmd: list[str], var: str) -> list[str]:
    """``cmd`` when its program is on PATH (or a path to one), else CompilerUnavailable."""
    if not shutil.which(cmd[0]):
        what = {"CC": "C", "CXX": "C++"}[var]
        raise CompilerUnavailable(f"the {what} compiler ${var}={' '.join(cmd)!r}: "
                                  f"{cmd[0]} is not found or not executable")
    return cmd


def compiler() -> list[str]:
    """The C compiler command: ``$CC`` split as a shell would (``CC="ccache gcc"``), else
    ``cc`` or ``gcc`` on PATH."""
    cc = _command("CC")
    if cc:
        return _usable(cc, "CC")
    found = shutil.which("cc") or shutil.which("gcc")
    if not found:
        raise CompilerUnavailable("no C compiler found (set $CC, or put cc or gcc on PATH)")
    return [found]


def cxx_compiler() -> list[str]:
    """The C++ compiler command (the lanes engine): ``$CXX`` split as a shell would, else
    the C compiler (:func:`compiler`), which compiles the generated C++ as ``-x c++``
    (gcc and clang do; the code needs no C++ runtime)."""
    cxx = _command("CXX")
    return _usable(cxx, "CXX") if cxx else compiler()


def _cpu_id() -> str:
    import platform
    ident = platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(("model name", "flags")):
                ident += line
                if line.startswith("flags"):
                    break
    except OSError:
        pass
    return ident


def _load(so: Path) -> ctypes.CDLL:
    try:
        return ctypes.CDLL(str(so))
    except OSError as e:
        raise CompilerUnavailable(f"the compiled network does not load: {e}") from None


def _compile(cc: list[str], flags: list[str], out: Path, src: Path):
    try:
        return subprocess.run([*cc, *flags, "-o", str(out), str(src)], capture_output=True,
                              text=True)
    except OSError as e:                        # not executable, ...
        raise CompilerUnavailable(f"{' '.join(cc)}: cannot run the C compiler: "
                                  f"{e.strerror}") from None


class SlowBuild(CompilerUnavailable):
    """A build that would take longer than the caller allows (engine="auto" then runs
    on another engine; the message says how long and how to build it anyway)."""


def build(source: str, flags: list[str] | None = None, cc: list[str] | None = None,
          engine: str = "compiled", build_limit: float | None = None, announce=None
          ) -> tuple[ctypes.CDLL, float]:
    """Compile (or fetch from the cache) and load with the compiler command ``cc``
    (default: the C compiler); returns (library, seconds spent).  A build that is not
    cached and that vm.cost expects to take more than ``build_limit`` seconds raises
    SlowBuild; one expected to take more than a second is told to ``announce`` first."""
    import time
    cc = compiler() if cc is None else cc
    flags = FLAGS if flags is None else flags
    key = hashlib.sha256((source + "\0" + " ".join(flags) + "\0" + " ".join(cc) + "\0" +
                          _cpu_id()).encode()).hexdigest()
    if key in _LIBS:
        return _LIBS[key], 0.0
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    so = d / f"ucc-{key[:32]}.so"
    t0 = time.perf_counter()
    if not so.exists():
        expect = len(source) * COMPILE_SECONDS_PER_BYTE.get(engine, 0.0)
        if build_limit is not None and expect > build_limit:
            raise SlowBuild(f"{len(source) / 1e3:,.0f} kB of generated source, about "
                            f"{expect:,.0f} s for the compiler")
        if expect > 1.0:
            (announce or status.say)(f"building the {engine} engine: {len(source) / 1e3:,.0f} kB of "
                     f"generated source, about {expect:.0f} s (cached for the next run)")
        with tempfile.TemporaryDirectory(dir=d) as tmp:
            src = Path(tmp) / "net.c"
            src.write_text(source)
            tmp_so = Path(tmp) / "net.so"
            r = _compile(cc, flags, tmp_so, src)
            if r.returncode != 0 and "-fopenmp" in flags:
                # a compiler without OpenMP (Apple clang): the code runs its agents one
                # thread at a time without it (#ifdef _OPENMP)
                r = _compile(cc, [f for f in flags if f != "-fopenmp"], tmp_so, src)
            if r.returncode != 0:
                raise CompilerUnavailable(f"C compilation failed ({' '.join(cc)}):\n"
                                          f"{r.stderr[-2000:]}")
            _load(tmp_so)              # a library that does not load is never cached
            os.replace(tmp_so, so)
    try:
        lib = _load(so)
    except CompilerUnavailable:        # a broken cache entry (e.g. another compiler's)
        so.unlink(missing_ok=True)
        raise
    lib.ucc_run.restype = ctypes.c_int
    lib.ucc_run.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    _LIBS[key] = lib
    return lib, time.perf_counter() - t0




class CompiledEngine:
    name = "compiled"
    codegen = staticmethod(cgen.generate)      # the C generator (vm.engines.lanes overrides it)
    flags: list[str] | None = None             # None: FLAGS
    compiler = staticmethod(compiler)          # the compiler command (lanes: cxx_compiler)

    def __init__(self, state: State, strict: bool = False, trace=None, skip_idle: bool = True,
                 build_limit: float | None = None, announce=None):
        if trace is not None:
            raise ValueError("the compiled engine does not trace; use the reference engine")
        self.st = state
        self.strict = strict
        self.skip_idle = skip_idle
        net = state.net
        A = state.agents
        self.pops = list(state.pops.values())
        self.conns = list(state.conns)
        src, layout = self.codegen(net, self.pops, self.conns)
        self.source = src
        self.layout = layout
        self.lib, self.compile_seconds = build(src, self.flags, self.compiler(), self.name,
                                               build_limit, announce)
        # engine-side arrays (flags), per population; the tags of connections
        self.aux = []
        for ps in self.pops:
            ps_aux = {"idle": np.zeros(A, np.uint8), "dirty": np.ones(A, np.uint8),
                      "sdirty": np.ones((A, 2), np.uint8)}
            self.aux.append(ps_aux)
        self.caux = [self._conn_arrays(cs) for cs in self.conns]
        for cs, aux in zip(self.conns, self.caux):       # the synapse tables (int32)
            aux.update({f"t_{k}": v for k, v in
                        cgen.synapse_tables(cs.conn.mask, cs.conn.plastic).items()})
        self.seeds = np.array([int(s) & ((1 << 64) - 1) for s in state.seeds], dtype=np.uint64)
        self.hp = np.zeros(max(len(self.pops), 1), np.uint8)
        self.io = np.zeros(9, I64)              # (io[8]: vm.engines.lanes, refused blocks only)
        self.faults = np.zeros((A, 5), I64)
        # Python's ps.out is buffer 0 at start; parity 1 means ps.out is buffer 1
        self.buf = [(ps.out, ps.dout, ps.sent, ps.dsent) for ps in self.pops]
        self.parity = 0
        self.threads = worker_threads()
        keep = []
        ptrs = (ctypes.c_void_p * max(len(layout.slots), 1))()
        for s, key in enumerate(layout.slots):
            arr = self._array(key)
            if not (arr.flags.c_contiguous and arr.dtype.itemsize in (1, 4, 8)):
                raise cgen.CodegenError(f"state array {key} is not C-contiguous")
            keep.append(arr)
            ptrs[s] = arr.ctypes.data
        self._keep = keep
        self.ptrs = ptrs
        self.skipped = 0

    @staticmethod
    def _conn_arrays(cs) -> dict:
        """A connection's learning arrays for the pointer table; one zero where the
        connection has none (a static one, a rule without delays, a trace not kept)."""
        none = np.zeros(1, I64)
        arrays = {"T": cs.T, "D": cs.D, "TX": cs.TX, "TY": cs.TY}
        arrays.update({f"H_{n}": cs.H.get(n) for n in cgen.TRACE_NAMES})
        return {k: none if v is None else v for k, v in arrays.items()}

    def _array(self, key):
        if key[0] == "seeds":
            return self.seeds
        if key[0] == "hp":
            return self.hp
        kind, idx, f = key
        if kind == "pop":
            ps = self.pops[idx]
            if f in self.aux[idx]:
                return self.aux[idx][f]
            out, dout, sent, dsent = ps.out, ps.dout, ps.sent, ps.dsent
            m = {"out0": out, "out1": dout, "sent0": sent, "sent1": dsent}
            arr = m[f] if f in m else getattr(ps, f)
        else:
            cs = self.conns[idx]
            arr = self.caux[idx][f] if f in self.caux[idx] else getattr(cs, f)
        if arr.dtype == np.bool_ or (arr.dtype == np.int32 and f.startswith("t_")):
            return arr
        if arr.dtype != I64 and arr.dtype != np.uint8:
            raise cgen.CodegenError(f"state array {key} has dtype {arr.dtype}")
        return arr

    # ------------------------------------------------------------ running
    def step(self) -> None:
        self.run(1)

    def run(self, steps: int) -> None:
        self._call(steps, lambda io: self.lib.ucc_run(self.ptrs, io.ctypes.data,
                                                       self.faults.ctypes.data))

    def _call(self, steps: int, entry) -> None:
        """Run ``steps`` steps through the C ``entry(io)``; faults as the reference's."""
        if steps <= 0:
            return
        st = self.st
        for k, ps in enumerate(self.pops):
            if ps.has_pending:
                self.hp[k] = 1
                ps.has_pending = False
            else:
                self.hp[k] = 0
            if not ps.idle or not self.skip_idle:
                self.aux[k]["idle"][:] = 0
            ps.idle = True
        io = self.io
        io[0], io[1], io[2], io[3] = st.step, self.parity, int(self.strict), self.threads
        io[4], io[5], io[6] = st.agents, steps, int(self.skip_idle)
        bad = entry(io)
        if bad:
            f = self.faults
            hit = [(int(f[a, 0]), int(f[a, 2]), a, int(f[a, 3])) for a in range(st.agents)
                   if f[a, 1]]
            step, k, a, n = min(hit)
            kind = {1: "overflow", 2: "cycles", 3: "port"}[int(f[a, 1])]
            done = step - st.step + 1           # begin_step ran for the faulting step
            self._advance(done, step)
            raise fault_from(kind, self.pops[k], n, a, step, int(f[a, 4]), st.net.profile)
        self._advance(steps, st.step + steps)

    def _advance(self, swaps: int, step: int) -> None:
        self.st.step = step
        if swaps & 1:
            self.parity ^= 1
            for ps in self.pops:
                ps.dout, ps.out = ps.out, ps.dout
                ps.dsent, ps.sent = ps.sent, ps.dsent
