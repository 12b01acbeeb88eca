// A value stored in a state register may leave the register's declared range.
in  a: -1000..1000
out o
state small: -10..10 = 0
small = a                        // warning[W0403]
small = min(max(a, -10), 10)
send(o, small)
end
