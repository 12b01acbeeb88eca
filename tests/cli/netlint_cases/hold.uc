// hold.uc: a relay like programs/relay.uc: stores `value` at a spike on `store` and
// sends what it holds every step.  `held` is declared i24: alone, the program may
// send any i24 value; in a network it sends what it was given
neuron hold
in  value
in  store: 0..127
out o
state held: i24 = 0
if store > 0 {
    held = value
}
send(o, held)
