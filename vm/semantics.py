"""The chip's step semantics beyond single instructions, each written ONCE over a kernel.

The ISA table (``ucc/isa/table.py``) defines every instruction once, as a function of a
kernel ``m``; this module does the same for the rest of a time step (docs/vm.md,
docs/learning.md): spike delivery and the accumulator bound, the payload clip of
``send``, the trace clip of ``trace``, and the learning rules.  Every engine runs these
functions -- the reference with :class:`ucc.isa.kernels.Scalar` (Python ints), the
batched engine with :class:`~ucc.isa.kernels.Array` (int64 numpy arrays) -- or
generates its C from them: the compiled and lanes generators call them with
:class:`vm.codegen.cblock.CBlock`, the C-expression kernel that also writes statements
(it names shared values, see :func:`let`), for scalar C, GCC vectors of int32 lanes
and of int64 lanes alike.  What stays with each engine is the machinery around the
arithmetic: loops, memos and skips, counters, spike lists.

Kernel operations used here: ``+ - * & >> !=``, ``m.where`` and ``m.clip(v, lo, hi)`` ->
(v clipped to [lo, hi], whether it clipped), which Scalar, Array and CBlock define alike
(the expression-only C kernel has no clip: the generators use CBlock).  Python ints fold
before a kernel sees them, so a constant is exact in every kernel.

Learning (docs/learning.md), per synapse and rule: the rule's exact sum of products is
``S / 2^D`` with the integer ``S = sum(coef * 2^D * prod(vars))`` (D =
``Rule.denominator_bits``: every coefficient times 2^D is an integer).  The docs'
roundings of the rational sum are integer shifts of S, exactly (floor(a / 2^D) is the
arithmetic shift ``a >> D`` for every integer a):

* nearest, D >= 1: floor(S / 2^D + 1/2) = floor((S + 2^(D-1)) / 2^D) = (S + 2^(D-1)) >> D;
* stochastic: floor(S / 2^D + u / 2^D) = floor((S + u) / 2^D) = (S + u) >> D, u the
  synapse's D random bits (``vm.rng.synapse_bits``, in [0, 2^D));
* D = 0: S is an integer, and floor(S + 1/2) = S (u = 0 then).

So the integer code is the rational definition, and the reference runs it too
(``tests/vm/test_semantics.py`` checks it against a Fraction oracle).
"""
from __future__ import annotations

import math
import numbers

from .rule import TRACE_NAMES, factor_parts

ROUNDINGS = ("nearest", "stochastic")
DECAY_BITS = 12            # a trace's decay multiplier is an integer over 2^12
TRACE_STREAM = 64          # the random bits of trace k (TRACE_NAMES) use rule index 64 + k


# --------------------------------------------------------------------------- helpers
def let(m, v):
    """``v``, named once where the kernel writes statements (:class:`vm.codegen.cblock.
    CBlock`: a value used twice is computed once in the C); any other kernel: ``v``."""
    name = getattr(m, "let", None)
    return v if name is None else name(v)


def _const(x) -> bool:
    """Whether ``x`` is a Python (or numpy scalar) integer: a constant that folds."""
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


def saturate(m, v, lo: int, hi: int):
    """(``v`` clipped to [lo, hi], whether it clipped): the kernel's clip."""
    if _const(v):                                # a constant folds (any kernel)
        r = lo if v < lo else hi if v > hi else int(v)
        return r, r != v
    return m.clip(v, lo, hi)


def wrap(m, v, bits: int):
    """(``v`` wrapped to ``bits`` two's complement, whether it changed)."""
    h, mask = 1 << (bits - 1), (1 << bits) - 1
    v = let(m, v)
    r = let(m, ((v + h) & mask) - h)
    return r, r != v


# --------------------------------------------------------------------------- steps 1, 2
def accumulator_policy(prof) -> str:
    """The profile's accumulator bound: ``"saturate"`` clips to the payload range,
    ``"wrap"`` wraps modulo 2^payload_bits; either way an event (``acc_clips``) when it
    changed the sum."""
    if prof.accumulator not in ("saturate", "wrap"):
        raise ValueError(f"unknown accumulator policy {prof.accumulator!r}")
    return prof.accumulator


def spike_payload(m, sent, payload):
    """What a pre-synaptic neuron delivers this step: the payload it sent last step, 0
    when it did not send (a spike with payload 0 still makes x0 = 1 for learning)."""
    return m.where(sent, payload, 0)


def synapse_input(m, w, payload):
    """One synapse's exact contribution to its post neuron's accumulator: w x payload.
    The accumulator is the exact sum of these (and of injections), bounded once per
    step by :func:`bound_accumulator`."""
    return w * payload


def bound_accumulator(m, v, prof):
    """(the accumulator, whether the bound changed it) for the exact sum ``v``: saturated
    to the payload range, or wrapped to payload_bits (:func:`accumulator_policy`)."""
    if accumulator_policy(prof) == "saturate":
        return saturate(m, v, *prof.payload_range)
    return wrap(m, v, prof.payload_bits)


def send_payload(m, v, prof):
    """The payload ``send`` emits for register value ``v``: saturated to the payload
    range (no event)."""
    return saturate(m, v, *prof.payload_range)[0]


def trace_value(m, v, prof):
    """(the trace ``trace`` sets for register value ``v``, whether it clipped):
    saturated to trace_bits signed (``trace_clips`` counts the clips)."""
    return saturate(m, v, *prof.trace_range)


def checked_port_range(port, prof):
    """(lo, hi) of an input port (an object's ``ucc.ir.Port``) whose declared range is
    narrower than the accumulator bound's (the payload range), else None: only such a
    port can hold a value outside its range, so only it is checked under --strict."""
    plo, phi = prof.payload_range
    if port.lo <= plo and port.hi >= phi:
        return None
    return int(port.lo), int(port.hi)


def checked_ports(prog, prof) -> list[tuple[int, int, int]]:
    """(port index, lo, hi) of every input port of a program that --strict checks
    (:func:`checked_port_range`), in index order."""
    out = []
    for port in sorted(prog.obj.inputs, key=lambda p: p.index):
        r = checked_port_range(port, prof)
        if r is not None:
            out.append((int(port.index), *r))
    return out


def outside_port_range(m, v, lo: int, hi: int):
    """Whether the bounded accumulator ``v`` breaks its port's declared range [lo, hi]
    (``ucc run --strict`` traps it).  0 is what a port holds when nothing arrived, so it
    never traps, even where the range excludes 0."""
    out = (v < lo) | (v > hi)
    return out if lo <= 0 <= hi else out & (v != 0)


# --------------------------------------------------------------------------- step 3
def learning_ranges(prof) -> dict:
    """The range each rule target saturates to: t the tag range, d the delay range
    (unsigned delay_bits), w the weight range."""
    return {"t": prof.tag_range, "d": (0, (1 << prof.delay_bits) - 1),
            "w": prof.weight_range}


# Spike-driven traces (docs/learning.md, "Traces").  Every step, before the rules, each
# trace a connection keeps decays and then rises by its impulse where its neuron spiked
# (a pre-synaptic trace: the spike delivered on the connection this step; a post-
# synaptic one: the post neuron's send on the connection's bap port this step).
def decay_multiplier(tau: int) -> int:
    """The integer decay of time constant ``tau``: round(2^12 exp(-1/tau)) (a float
    computed once, at load time; every engine gets the integer); tau 0: 0, the trace
    keeps nothing from one step to the next (Lava's tau 0)."""
    if tau == 0:
        return 0
    return round((1 << DECAY_BITS) * math.exp(-1.0 / tau))


def trace_stream(name: str) -> int:
    """The rule index of trace ``name``'s random bits (vm.rng.synapse_bits)."""
    return TRACE_STREAM + TRACE_NAMES.index(name)


def trace_decay(m, v, decay: int, bits):
    """``v * decay / 2^12`` rounded stochastically, exactly: ``(v * decay + u) >> 12``
    with ``u = bits()`` the neuron's 12 random bits this step (v >= 0: floor((v * decay
    + u) / 2^12) is v * decay / 2^12 rounded up with probability its fraction)."""
    if decay == 0 or (_const(v) and v == 0):
        return 0
    if decay == 1 << DECAY_BITS:
        return v
    return (v * decay + bits()) >> DECAY_BITS


def trace_step(m, v, spiked, trace, top: int, bits):
    """A spike-driven trace after one step: decayed (:func:`trace_decay`), then plus
    ``trace.impulse`` where ``spiked``, saturated to [0, top] (top = 2^trace_bits - 1)."""
    d = trace_decay(m, v, trace.decay, bits)
    if trace.impulse == 0:
        return d
    up = saturate(m, d + trace.impulse, 0, top)[0]
    return m.where(spiked, up, d)


def epoch_time(step: int, t_epoch: int) -> int:
    """The step's time within its epoch, 1..t_epoch (the rules apply at t_epoch)."""
    return step % t_epoch + 1


def decimation(step: int, t_epoch: int, k: int) -> int:
    """uK: 1 in epochs whose index (step // t_epoch) is a multiple of 2^K, else 0."""
    return 1 if (step // t_epoch) % (1 << k) == 0 else 0


def sign(m, x):
    """-1, 0 or 1: the sign of x."""
    if _const(x):
        return (x > 0) - (x < 0)
    return m.b2i(x > 0) - m.b2i(x < 0)


def factor(m, f: str, var, dep: str):
    """The value of factor ``f`` of a product with dependency ``dep``: a variable
    (``var(name, dep)``, None when known zero), ``(v + C)`` or ``sgn(v + C)``."""
    if f[-1] != ")":                             # a variable
        return var(f, dep)
    name, c, is_sign = factor_parts(f)
    x = var(name, dep)
    if c == 0 and not is_sign:
        return x
    x = c if x is None else x + c if c else x
    return sign(m, x) if is_sign else x


def rules_in_order(learning):
    """(index, rule) in the order they apply to a synapse: as listed (the loader puts the
    tag rule first); a later rule reads the targets the earlier ones wrote.  The index
    is the rule's for the random bits."""
    return enumerate(learning.rules)


def product(m, coef: int, factors):
    """``coef`` times every factor (a term of a rule, scaled).  Constant factors fold
    into the coefficient (0: the term vanishes, None); a factor a kernel marks as 0/1
    (``.bit``: the C of x0 and uK) multiplies last, where the kernel may spell it as a
    mask instead of a multiplication."""
    rest, bits = [], []
    for f in factors:
        if _const(f):
            coef *= int(f)
        elif getattr(f, "bit", False):
            bits.append(f)
        else:
            rest.append(f)
    if coef == 0:
        return None
    p = None
    for f in rest:
        p = f if p is None else p * f
    if p is None:
        p = coef
    elif coef == -1:
        p = -p
    elif coef != 1:
        p = coef * p
    for b in bits:
        p = b * p
    return p


def rule_sum(m, rule, var):
    """S = sum over the rule's terms of coef * 2^D * prod(factors): the exact sum of
    products scaled by 2^D, an integer.  ``var(name, dep)`` gives a variable's value (x0,
    x1, x2, y0, yK, t, d, w, uK) in a product whose dependency is ``dep`` (a spike-driven
    trace is read at the dependency's spike), or None when it is known to be zero (the
    term then vanishes); returns None when every term vanished."""
    total = None
    for c, names, dep in rule.scaled:
        factors = []
        for v in names:
            x = factor(m, v, var, dep)
            if x is None:
                break
            factors.append(x)
        else:
            p = product(m, c, factors)
            if p is not None:
                total = p if total is None else total + p
    return total


def round_sum(m, S, d: int, rounding: str, bits=None):
    """Delta = S / 2^d rounded once (module docstring): nearest ``(S + 2^(d-1)) >> d``,
    stochastic ``(S + u) >> d`` with ``u = bits()``, the synapse's d random bits; d = 0:
    S.  S None (known zero) rounds to 0 either way (0 <= u < 2^d)."""
    if rounding not in ROUNDINGS:
        raise ValueError(f"unknown rounding {rounding!r}")
    if S is None or (_const(S) and S == 0):
        return 0
    if d == 0:
        return S
    if rounding == "stochastic":
        return (S + bits()) >> d
    return (S + (1 << (d - 1))) >> d


def rule_delta(m, rule, rounding: str, var, bits=None):
    """Delta of one rule on one synapse (``bits()``: its random bits, stochastic only)."""
    return round_sum(m, rule_sum(m, rule, var), rule.denominator_bits, rounding, bits)


def target_update(m, old, delta, lo: int, hi: int):
    """(the rule target's new value, whether it clipped): old + delta saturated once to
    [lo, hi].  ``old`` None: a target known to be zero."""
    if old is None:
        new = delta
    elif _const(delta) and delta == 0:
        new = old
    else:
        new = old + delta
    return saturate(m, new, lo, hi)


def rule_update(m, rule, rounding: str, var, rng, bits=None):
    """(new value of ``rule.target``, whether it clipped): one rule on one synapse;
    ``rng`` is the target's (lo, hi) range."""
    delta = rule_delta(m, rule, rounding, var, bits)
    return target_update(m, var(rule.target), delta, *rng)


def learn_synapse(m, learning, ranges, var, bits=None):
    """Every rule of a connection on one synapse, in order (:func:`rules_in_order`):
    yields (rule index, rule, new target value, clipped) after each rule, and a later
    rule reads the values the earlier ones wrote.  ``var(name)`` gives the synapse's
    variables as before the rules; ``bits(rule index, d)`` its random bits for a
    stochastic rule with d denominator bits; ``ranges`` is :func:`learning_ranges`."""
    now: dict = {}

    def look(name, dep=""):
        return now[name] if name in now else var(name, dep)

    for ri, rule in rules_in_order(learning):
        d = rule.denominator_bits
        new, clipped = rule_update(m, rule, learning.rounding, look, ranges[rule.target],
                                   None if bits is None else (lambda ri=ri, d=d: bits(ri, d)))
        now[rule.target] = new
        yield ri, rule, new, clipped
