"""The starter program ``ucc new NAME`` writes: commented, compiles and lints clean."""
from __future__ import annotations

TEMPLATE = '''\
// {name}.uc: a leaky integrate-and-fire neuron, written by `ucc new {name}`.
//
//   ucc compile {name}.uc --emit listing  compile and show every word
//   ucc lint {name}.uc                    warnings a careful author wants
//   ucc compile {name}.uc -o {name}.ucx   write the object for the VM
//
// The program runs once per time step, from the top to `end`.

neuron {name}

in  drive: -1000..1000          // input port: weighted sum of this step's spikes
out spike                       // output port: graded spikes, delivered next step

state v: -4096..4096 = 0        // membrane potential; keeps its value between steps
param threshold: 0..4096 = 1024 // set per neuron by the network

const DECAY = fx(0.875, 3)      // leak factor 7/8 as fixed point with 3 fraction bits

// leak, rounded to nearest (no division in the ISA: multiply and shift)
v = mulshr(v, DECAY, 3)
// integrate, and clamp to the declared range so lint can prove it fits
v = min(max(v + drive, -4096), 4096)

if v >= threshold {{
    send(spike, v)              // fire with the potential as payload
    v = 0                       // and reset
}}
end
'''


def starter_program(name: str) -> str:
    return TEMPLATE.format(name=name)
