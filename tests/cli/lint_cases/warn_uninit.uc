// A temporary written on one path only, then read.
in  a: -10..10
out o
state s: -10..10 = 0
    rdin  r2, a
    bz    r2, skip
    ldi   r3, 5
skip:
    send  o, r3                  // warning[W0201]
    mov   s, r2
    end
