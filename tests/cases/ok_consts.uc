// Constants: exact evaluation, fx(), and how constants reach registers:
// the immediate form when it fits, ldi for the wide immediate, else lui + ori.
state x: i24 = 0
const TAU = fx(0.02, 12)         // = 82
const G = fx(9.8, 12)            // = 40141
const HALF_NEG = fx(-2.5, 0)     // rounded to nearest, ties away from zero: -3
const BIG = 3 << 20
const MASK = (1 << 16) - 1

x = x + TAU                      // = 0x18000148
x = G                            // = 0xc4009ccd
x = BIG                          // = 0xc80c0000
x = BIG + 5                      // = 0xc80c0000 0x54000014
x = x & MASK                     // = 0x5003fffc
x = x * HALF_NEG                 // = 0xc47ffffd 0x28004000
x = -8388608                     // = 0xc8200000
// (the implicit 'end' is attributed to the last line)
