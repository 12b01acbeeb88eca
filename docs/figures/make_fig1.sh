#!/usr/bin/env bash
# The episodes of the paper's Fig. 1 as GIFs (docs/reproduction.md).  Needs the
# policies of the full grid: ucc experiment ... --out runs/full (see reproduction.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
R=runs/full/policies
F=docs/figures
opts="--scale 0.3 --fps 25"
python - <<'PY'
# a good hand-written Q-table: push right when 10 theta + theta_dot > 0 (bin centres)
import json
th = [-0.1396484375, -0.06982421875, 0.0, 0.06982421875, 0.1396484375]
om = [round(-0.5 + 0.1 * k, 4) for k in range(11)]
def centres(e):
    return [e[0] - 0.05] + [(a + b) / 2 for a, b in zip(e, e[1:])] + [e[-1] + 0.05]
q = [[0] * 72, [0] * 72]
for i, t in enumerate(centres(th)):
    for j, w in enumerate(centres(om)):
        q[1 if 10 * t + w > 0 else 0][i * 12 + j] = 1
json.dump({"format": "ucc-policy/1", "features": ["theta", "theta_dot"],
           "edges": [th, om], "q": q, "platform": "hand"},
          open("docs/figures/hand-policy.json", "w"), indent=1)
PY
ucc render $F/hand-policy.json -o $F/hand.gif $opts
ucc render $R/vm/50000/seed-1.json -o $F/vm-50k.gif $opts
ucc render $R/vm/50000/seed-1.json --env ucc/CartPole-v0 -o $F/vm-50k-ucc-env.gif $opts
ucc render $R/cpu/50000/seed-1.json -o $F/cpu-50k.gif $opts
ucc render $R/random/0/seed-1.json --env ucc/CartPole-v0 -o $F/vm-train-0.gif $opts
for b in 10000 20000 30000 40000; do
  ucc render $R/vm/$b/seed-1.json --env ucc/CartPole-v0 -o $F/vm-train-$((b / 1000))k.gif $opts
done
ucc render $R/vm/50000/seed-1.json --env ucc/CartPole-v0 --random 0.3 -o $F/vm-50k-ucc-env-random30.gif $opts
ucc render $R/vm/50000/seed-1.json --env ucc/CartPole-v0 --random 0.1 -o $F/vm-50k-ucc-env-random10.gif $opts
