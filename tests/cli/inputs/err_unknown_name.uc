neuron typo
state count: i24 = 0
count = cuont + 1
end
