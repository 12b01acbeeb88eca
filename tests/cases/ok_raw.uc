// Raw instructions: one line, one word.  Expected encodings are checked against the
// assembler (word = opcode << 26 | fields in operand order; loihi2 profile).
neuron raw_demo
in  action                       // input port 0
out spike                        // output port 0
state x: i24 = 0                 // r0
state y: i24 = 5                 // r1
param k: -100..100 = 3           // r2

    addi x, x, 1                 // = 0x18000004
    addi y, x, -1                // = 0x1843fffc
    rdin r3, action              // = 0xe0c00000
    add  x, x, r3                // = 0x0400c000
    ldi  r4, 0x1fffff            // = 0xc51fffff
    andi y, y, 0xff              // = 0x504403fc
    srai y, y, 2                 // = 0x98444000
    bz   x, skip                 // = 0xcc009000
    mulshr x, x, k, 12           // = 0x34009800
skip:
    send spike, x                // = 0xe4000000
    trace 1, y                   // = 0xe8880000
    end                          // = 0xfc000000
