// big.uc: sends its register v, an LCG over all i24 values, every step
neuron big
out o
state v: i24 = 0
send(o, v)
v = mod_add(mod_mul(v, 65793), 4282663)
