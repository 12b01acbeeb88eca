// settrace.uc: sets y1 from `dy` (declared as wide as the payload) and keeps `narrow`
neuron settrace
in  dy
in  narrow: -8..8
out o
state s: i24 = 0
trace(1, dy)                // clean_flow.yaml, warn_flow.yaml: dy is clip.uc's -64..63
s = narrow
send(o, s)
