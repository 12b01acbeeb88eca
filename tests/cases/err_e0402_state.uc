state s1: i24
state s2: i24
state s3: i24
state s4: i24
state s5: i24
state s6: i24
state s7: i24
state s8: i24
state s9: i24
state s10: i24
state s11: i24
state s12: i24
state s13: i24
state s14: i24
state s15: i24
state s16: i24
param p: i24     // error[E0402] col=1
