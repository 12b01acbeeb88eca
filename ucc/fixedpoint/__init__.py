"""Fixed-point models that ucc's microcode programs implement bit for bit.

* :mod:`ucc.fixedpoint.ops`      – ISA-named integer helpers (24-bit, exact rounding);
* :mod:`ucc.fixedpoint.lcg`      – the cc65 LCG of the paper (23-bit);
* :mod:`ucc.fixedpoint.cartpole` – the integer CartPole step of ``programs/cartpole.uc``.
"""
