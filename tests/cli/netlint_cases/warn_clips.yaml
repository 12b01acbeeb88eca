# W1604 (in tracer.uc): trace(1, drive) may be set to 0..600 (D.o), beyond -64..63
populations:
  D: {program: drv.uc, size: 1}
  T: {program: tracer.uc, size: 1}
connections:
  - {from: D.o, to: T.drive, type: dense, weight: 1}
probes: [T.o]
