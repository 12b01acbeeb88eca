neuron broken
state x: i24 = 0
x = (x + 1
end
