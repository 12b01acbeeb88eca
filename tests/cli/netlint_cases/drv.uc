// drv.uc: sends its register v (declared 0..600), which counts 0..600 and starts over
neuron drv
out o
state v: 0..600 = 0
state k: 0..9 = 3           // no instruction writes it (warn_probes.yaml probes it)
send(o, v)
if v >= 600 || k == 0 {     // (k == 0 also restarts the count)
    v = 0
} else {
    v = v + 1
}
