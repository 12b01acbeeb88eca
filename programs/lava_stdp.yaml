# lava_stdp.yaml: Lava's STDP tutorial network (tutorials/in_depth/tutorial09_custom_
# learning_rules.ipynb, fixed_pt), unmodified: two LIF neurons (du = dv = 4095, vth =
# 240), each driven by its own frozen spike pattern (np.random.seed(123), p = 0.03, 200
# steps) through a weight of 250, and a learning connection lif_pre -> lif_post of
# initial weight 50 with the tutorial's rule, impulses, time constants and epoch.
#
#   ucc run programs/lava_stdp.yaml --probe plastic_dense.w --out stdp
#
# The LIF is the library's (`<lif>`: ucc new NAME --from lif), bit-exact with Lava's
# PyLifModelBitAcc; the pattern generators are the injections below.  The weight
# trajectory is checked against an oracle written from docs/learning.md
# (tests/vm/test_learning_traces.py).
description: "Lava's STDP tutorial: pre and post LIF, a pair-based STDP connection"
populations:
  lif_pre:
    program: <lif>
    size: 1
    params: {du: 4095, dv: 4095, bias_mant: 0, bias_exp: 0, vth: 240}
  lif_post:
    program: <lif>
    size: 1
    params: {du: 4095, dv: 4095, bias_mant: 0, bias_exp: 0, vth: 240}
connections:
  - from: lif_pre.s_out
    to: lif_post.a_in
    type: dense
    weight: 50
    name: plastic_dense
    learning:
      rule: "dw = 1 * (-2) * x0 * y1 +1 * 2 * y0 * x1"
      x1_impulse: 16
      x1_tau: 10
      y1_impulse: 16
      y1_tau: 10
      t_epoch: 2
inject:                               # the two RingBuffer patterns through weight 250
  - {step: 74, to: lif_pre.a_in, value: 250}
  - {step: 118, to: lif_pre.a_in, value: 250}
  - {step: 186, to: lif_pre.a_in, value: 250}
  - {step: 194, to: lif_pre.a_in, value: 250}
  - {step: 40, to: lif_post.a_in, value: 250}
  - {step: 58, to: lif_post.a_in, value: 250}
  - {step: 72, to: lif_post.a_in, value: 250}
  - {step: 79, to: lif_post.a_in, value: 250}
  - {step: 81, to: lif_post.a_in, value: 250}
  - {step: 100, to: lif_post.a_in, value: 250}
  - {step: 102, to: lif_post.a_in, value: 250}
  - {step: 120, to: lif_post.a_in, value: 250}
  - {step: 128, to: lif_post.a_in, value: 250}
  - {step: 189, to: lif_post.a_in, value: 250}
steps: 200
