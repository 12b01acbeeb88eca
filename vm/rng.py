"""Counter-based random numbers for stochastic rounding (same bits on both engines).

``synapse_bits(seed, conn, rule, step, post, pre, d)`` is a pure function: it hashes its
coordinates with splitmix64 and keeps the top ``d`` bits.  It works on Python ints (the
reference interpreter) and on uint64 numpy arrays (the batched engine), so a stochastic
rule rounds the same way for agent k whether it runs alone or in a batch.
"""
from __future__ import annotations

M64 = (1 << 64) - 1


def splitmix(x):
    x = (x + 0x9E3779B97F4A7C15) & M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


def synapse_bits(seed, conn, rule, step, post, pre, d: int):
    """Uniform integers in [0, 2^d) (d <= 63)."""
    h = splitmix(seed & M64)
    for v in (conn, rule, step, post, pre):
        h = splitmix(h ^ v)
    return h >> (64 - d) if d else h & 0
