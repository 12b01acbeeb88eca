// clip.uc: sends its input clipped to the trace range -64..63 on `o`, and 1 on `spare`
// only when its parameter `loud` is 1
neuron clip
in  x
out o
out spare
param loud: 0..1 = 0
send(o, min(max(x, -64), 63))
if loud != 0 {
    send(spare, 1)
}
