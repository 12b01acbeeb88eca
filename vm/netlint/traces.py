"""W1601: a learning rule reads a post-synaptic trace yK that the post program sets
with ``trace`` -- and the post program never executes ``trace yK`` (so yK stays 0)."""
from __future__ import annotations

from ucc.codes import emitted_by

from .context import Context, trace_kind

CODES = emitted_by(__name__)        # W1601: summaries in ucc/codes.py


def check(ctx: Context):
    net = ctx.net
    for c in net.connections:
        if not c.plastic:
            continue
        names = set().union(*(r.variables() for r in c.learning.rules))
        post = net.populations[c.post]
        set_by_program = ctx.facts(c.post).traces
        for name in sorted(names):
            if not (name[0] == "y" and name[1:].isdigit() and int(name[1:]) >= 1):
                continue                  # y0 is the post spike, x* pre traces, t, w, uK
            if trace_kind(c.learning, name) != "program":
                continue                  # spike-driven: the learning engine keeps it
            k = int(name[1:])
            if k in set_by_program:
                continue
            yield ctx.warning(
                "W1601", f"connection '{c.name}': the rule reads {name}, which program "
                         f"'{post.program.name}' of population '{c.post}' never sets "
                         f"(no reachable 'trace({k}, ...)'): {name} stays 0",
                ctx.where.rule(c.index),
                f"set it in {post.program.path} with trace({k}, value), or make it "
                f"spike-driven with {name}_impulse / {name}_tau (docs/learning.md)")
