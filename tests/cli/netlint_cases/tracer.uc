// tracer.uc: sets y1 from its drive; the drive's declared range is wider than a trace's
neuron tracer
in drive: -1000..1000
out o
state s: i24 = 0
s = drive
trace(1, drive)             // warning[W1604]
let small = shr_floor(drive, 4)
trace(2, small)             // 0..37 (drv.uc's 0..600 / 16) fits the trace range: no warning
send(o, s)
