// Unused declarations.
in  used: -10..10
in  spare                        // warning[W0101]
out o
out silent                       // warning[W0104]
state kept: -10..10 = 0
state idle: i24 = 0              // warning[W0102]
param gain: 0..3 = 1             // warning[W0103]
kept = used
send(o, kept)
end
