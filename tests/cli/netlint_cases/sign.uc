// sign.uc: sends +1, -1, +1, ... (its register v is declared -1..1)
neuron sign
out o
state v: -1..1 = 1
send(o, v)
v = -v
