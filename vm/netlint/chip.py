"""W1609: a network larger than one chip of its profile (``cores_per_chip`` and
``neurons_per_core`` are public Loihi 2 numbers; ``core_state_words`` is assumed, see
ucc/profiles/loihi2.toml).  The VM runs it all the same: Loihi 2 systems join chips
(Kapoho Point has 8, Hala Point 1,152), and ucc does not model the links between them,
so the warning says that such a network does not fit one chip as it is mapped by
``ucc map`` (one population per core set, as Lava maps processes, and packed)."""
from __future__ import annotations

from ucc.codes import emitted_by
from ..mapping import cores_packed, usage

from .context import Context

CODES = emitted_by(__name__)        # W1609: summaries in ucc/codes.py


def check(ctx: Context):
    net = ctx.net
    prof = net.profile
    uses = usage(net)
    packed = cores_packed(uses, prof)
    if packed > prof.cores_per_chip:
        biggest = max(uses, key=lambda u: u.neurons * max(u.registers, 1))
        yield ctx.warning("W1609", f"the network needs {packed:,} neurocores even packed; a "
                                   f"{prof.name} chip has {prof.cores_per_chip:,}: it would "
                                   f"span {-(-packed // prof.cores_per_chip):,} chips",
                          ctx.where.population(biggest.name, "size"),
                          f"the largest population is '{biggest.name}' ({biggest.neurons:,} "
                          f"neurons of {biggest.registers} registers)")
