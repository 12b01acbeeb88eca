// Clean raw code: an LCG in mod arithmetic, a bounded counter through a temporary.
out o
state seed: u23 = 12345
state n: 0..7 = 0
    ldi   r2, 65793
    mulm  r3, seed, r2
    lui   r2, 65
    ori   r2, r2, 0x5927
    addm  r3, r3, r2
    zext  seed, r3, 23
    addi  r4, n, 1
    slti  r5, r4, 8
    bnz   r5, keep
    ldi   r4, 0
keep:
    mov   n, r4
    send  o, seed
    end
