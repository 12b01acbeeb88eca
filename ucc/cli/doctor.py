"""``ucc doctor``: what this installation of ucc will do, so that nothing falls back
silently — the compilers and flags the C engines build with, the cache folder, where
the built-in data come from, and every engine's speed on a tiny network (the built-in
``ring_relay.yaml``, :data:`STEPS` steps; each C engine's build is timed too and cached
for later runs)."""
from __future__ import annotations

import os
import platform
import subprocess
import sys
import time

import click

from . import CONTEXT, diag_format_option, guarded

NETWORK = "ring_relay.yaml"
STEPS = 300
AGENTS = 8


def _version_line(cmd: list[str]) -> str:
    """The first line of ``cmd --version`` ('' when it says nothing or does not run)."""
    try:
        r = subprocess.run([*cmd, "--version"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return ""
    return next((x.strip() for x in (r.stdout or r.stderr).splitlines() if x.strip()), "")


def _env(name: str) -> str:
    v = os.environ.get(name)
    return f"${name}={v!r}" if v else f"${name} unset"


def _compiler_lines() -> list[str]:
    from vm.engines.compiled import FLAGS, CompilerUnavailable, compiler, cxx_compiler
    from vm.engines.lanes import LANE_FLAGS
    out = []
    for label, find, var in (("C compiler", compiler, "CC"), ("C++ compiler", cxx_compiler,
                                                             "CXX")):
        try:
            cmd = find()
            how = " (the C compiler, compiling C++ with -x c++)" \
                if var == "CXX" and not os.environ.get("CXX") else ""
            out.append(f"{label + ':':<15}{' '.join(cmd)}{how} ({_env(var)}): "
                       f"{_version_line(cmd) or 'no --version output'}")
        except CompilerUnavailable as e:
            out.append(f"{label + ':':<15}none: {e}")
    out.append(f"{'flags:':<15}compiled: {' '.join(FLAGS)}")
    out.append(f"{'':<15}lanes: {' '.join(LANE_FLAGS)} ({_env('UCC_COPT')})")
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") \
        else os.cpu_count()
    out.append(f"{'threads:':<15}{os.environ.get('UCC_THREADS') or cores} "
               f"({_env('UCC_THREADS')}; {cores} cores usable)")
    return out


def _cache_lines() -> list[str]:
    from .. import cache as load_cache
    from ..paths import cache_root
    from .cache import human, parts
    out = [f"{'cache:':<15}{cache_root()} ({_env('UCC_CACHE')}, {_env('XDG_CACHE_HOME')})"]
    for part in parts():
        out.append(f"{'':<15}{part.label}: {len(part.files)} files, {human(part.size)}"
                   + (f" in {part.folder}" if part.label == "start-up cache" else ""))
    if not load_cache.enabled():
        out.append(f"{'':<15}the start-up cache is off ({_env(load_cache.ENV)})")
    out.append(f"{'':<15}(`ucc cache clean` empties them)")
    return out


def measure(name: str, net) -> tuple[str, str]:
    """(status, detail) of engine ``name`` on ``net``: its build time (the C engines) and
    speed over STEPS steps of AGENTS agents, or why it cannot run."""
    from vm.engines import NEEDS_COMPILER
    from vm.engines.compiled import CompilerUnavailable
    from vm.sim import Simulation

    from .cache import parts
    libs = set(parts()[0].files)
    t0 = time.perf_counter()
    try:
        sim = Simulation(net, agents=AGENTS, seed=1, engine=name)
    except CompilerUnavailable as e:
        return "unavailable", str(e).splitlines()[0]
    built = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.run(STEPS)
    dt = time.perf_counter() - t0
    rate = STEPS * AGENTS * net.neurons() / dt if dt > 0 else float("inf")
    build = ""
    if name in NEEDS_COMPILER:
        build = f", built in {built:.2f} s" if set(parts()[0].files) - libs \
            else ", its library from the cache"
    return "ok", f"{STEPS} steps x {AGENTS} agents in {_seconds(dt)} = {rate:,.0f} " \
                 f"neuron-updates/s{build}"


def _seconds(dt: float) -> str:
    return f"{dt:.3f} s" if dt >= 0.01 else f"{dt * 1000:.2f} ms"


def _engine_lines() -> list[str]:
    from vm.engines import ENGINES
    from vm.loader import load_network
    from vm.sim import auto_engines

    from ..builtin import find
    net = load_network(find(NETWORK))
    out = [f"engines on the built-in {NETWORK} ({net.neurons()} neurons):"]
    works = {}
    for name in ENGINES:
        status, detail = measure(name, net)
        works[name] = status == "ok"
        out.append(f"  {name:<10}{status:<12}{detail}")
    for agents, plastic, label in ((1, False, "one agent"), (100, False, "many agents"),
                                   (1, True, "a learning network")):
        tried = auto_engines(agents, plastic=plastic)
        picked = next((e for e in tried if works.get(e)), "batched")
        note = "" if picked == tried[0] else \
            f" (not {tried[0]}: it cannot be built here; see above)"
        out.append(f"ucc run --engine auto, {label}: {picked}{note}")
    return out


@click.command("doctor", context_settings=CONTEXT)
@diag_format_option
@guarded
def doctor(diag_format):
    """Show what ucc will use here: compilers, flags, cache folder, built-in data, and
    each engine's speed on a tiny network (a few seconds at most)."""
    import ucc

    from .. import builtin
    click.echo(f"ucc {ucc.__version__} on Python {platform.python_version()} "
               f"({sys.executable}), {platform.system()} {platform.machine()}")
    click.echo(f"{'package:':<15}{os.path.dirname(ucc.__file__)}")
    click.echo(f"{'built-in data:':<15}{builtin.data_dir(builtin.PROGRAMS)} and "
               f"{builtin.data_dir(builtin.DOCS)} ("
               + ("installed with the package" if builtin.installed()
                  else "a checkout's folders") + ")")
    for line in _compiler_lines() + _cache_lines() + _engine_lines():
        click.echo(line)
