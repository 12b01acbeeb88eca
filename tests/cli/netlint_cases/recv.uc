// recv.uc: keeps its drive (declared -1000..1000) and forwards its wide input
neuron recv
in drive: -1000..1000
in wide
out o
out spare
state s: i24 = 0
s = drive
send(o, wide)
