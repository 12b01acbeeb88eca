// gate.uc: a synfire gate neuron.  Nine of them, G0..G8, form a ring (net.yaml
// connects each gate's `fire` to the next gate's `prev`, and G8's to G0's): a spike
// travels once around the ring in nine steps, and each gate's spike gates one phase
// (T0..T8) of the Q-learning schedule.
//
// A gate fires one step after the spike from its predecessor arrives.  An inhibitory
// input (the rate calculator's, on G2) cancels the spike and so halts the chain.  The
// network starts the ring by setting `kick = 1` in G0's initial registers.

neuron gate

in  prev: 0..127                // the previous gate's spike (weighted)
in  inhibit: -127..0            // inhibition: halts the chain
out fire                        // this gate's spike, payload 1

state kick: 0..1 = 0            // 1 for the gate that starts the ring (G0)

let drive = prev + inhibit + kick
kick = 0
if drive > 0 {
    send(fire, 1)
}
end
