"""The C engine's synapse tables are numpy arrays passed at run time, not C literals:
they equal the reference CSR order, and a dense layer of millions of synapses builds in
seconds and a fraction of a gigabyte (issue 19, item 2)."""
from __future__ import annotations

import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vm.codegen.cgen import csr, synapse_tables

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("shape, density", [((5, 7), 0.4), ((1, 1), 1.0), ((3, 4), 0.0),
                                            ((6, 6), 1.0), ((40, 30), 0.1)])
def test_tables_are_the_csr_order(shape, density):
    mask = np.random.default_rng(sum(shape)).random(shape) < density
    t = synapse_tables(mask)
    ptr, post, flat = csr(mask, "pre")
    n = len(post)
    assert list(t["ptr"]) == ptr
    assert list(t["post"][:n]) == post and list(t["flat"][:n]) == flat
    pre = [i for i in range(len(ptr) - 1) if ptr[i + 1] > ptr[i]]
    assert list(t["pre"][:len(pre)]) == pre
    sj = [(j, i) for j in range(shape[0]) for i in range(shape[1]) if mask[j, i]]
    assert [(int(a), int(b)) for a, b in zip(t["sj"][:len(sj)], t["si"][:len(sj)])] == sj
    assert all(v.dtype == np.int32 and len(v) >= 1 for v in t.values())
    assert len(synapse_tables(mask, plastic=False)["sj"]) == 1


def test_a_dense_layer_of_four_million_synapses_is_fast_and_small(tmp_path):
    net = tmp_path / "big.yaml"
    relay = ROOT / "programs" / "relay.uc"
    net.write_text(f"populations:\n  A: {{program: {relay}, size: 2048}}\n"
                   f"  B: {{program: {relay}, size: 2048}}\n"
                   "connections:\n  - {from: A.held_out, to: B.value, type: dense, "
                   "weight: 1}\n")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "ucc", "run", str(net), "--steps", "100",
                        "--engine", "compiled"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120, env={**__import__("os").environ,
                                                    "UCC_CACHE": str(tmp_path / "cache")})
    seconds = time.monotonic() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    assert r.returncode == 0, r.stderr
    assert seconds < 20, seconds                    # measured: about 1 s (15 s with literals)
    assert rss_mb < 600, rss_mb                     # measured: about 200 MB (1.1 GB before)
