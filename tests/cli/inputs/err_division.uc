neuron divide
in  a
out o
send(o, a / 3)
end
