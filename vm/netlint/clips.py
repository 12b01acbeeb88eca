"""W1604: a ``trace`` instruction whose value can leave the profile's trace range (it
clips there; ``trace_clips`` counts it at run time)."""
from __future__ import annotations

from ucc.codes import emitted_by

from .context import Context, interval_text

CODES = emitted_by(__name__)        # W1604: summaries in ucc/codes.py


def check(ctx: Context):
    lo, hi = ctx.profile.trace_range
    by_prog: dict[int, list[str]] = {}            # one warning per program, not per population
    for name, pop in ctx.net.populations.items():
        by_prog.setdefault(id(pop.program), []).append(name)
    for names in by_prog.values():
        prog = ctx.net.populations[names[0]].program
        readers = sorted({f"'{c.name}'" for c in ctx.net.connections
                          if c.plastic and ctx.net.populations[c.post].program is prog})
        sites: dict[tuple[int, int], tuple[int, int]] = {}   # (K, addr) -> hull over pops
        spans = {}
        for name in names:
            f = ctx.facts(name)
            spans.update(f.spans)
            for k, found in f.traces.items():
                for addr, iv in found:
                    old = sites.get((k, addr), iv)
                    sites[(k, addr)] = (min(old[0], iv[0]), max(old[1], iv[1]))
        for (k, addr), iv in sorted(sites.items()):
            if lo <= iv[0] and iv[1] <= hi:
                continue
            yield ctx.warning(
                "W1604", f"trace y{k} of program '{prog.name}' may be set to "
                         f"{interval_text(iv)}, which clips to the {ctx.profile.name} "
                         f"trace range {lo}..{hi}",
                spans.get(addr),
                "the value's range is the interval analysis' (with the ranges the network "
                "gives the registers and input ports of "
                f"{', '.join(repr(n) for n in names)}); scale it into the trace range first",
                f"read by the rules of {', '.join(readers)}" if readers else "")
