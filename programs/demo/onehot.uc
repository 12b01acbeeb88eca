// onehot.uc: an input neuron of a one-hot layer (like the paper's Ip).
// When `go` is nonzero this step, it sends a spike of payload 1 on `s`.

neuron onehot

in  go                          // which state is active (set by the network or host)
out s                           // payload 1: the one-hot spike

if go > 0 {
    send(s, 1)
}
end
