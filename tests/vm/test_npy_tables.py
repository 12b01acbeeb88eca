"""A connection's index and weight tables may live beside the network file as .npy
arrays (docs/network.md): the same synapses as the YAML lists, and every bad table a
diagnostic at the key that names it."""
from __future__ import annotations

import os

import numpy as np
import pytest

from tests.support.golden import ROOT, run_cli
from vm.loader import load_network

RELAY = ROOT / "programs" / "relay.uc"
HEAD = (f"populations:\n  A: {{program: {RELAY}, size: 5}}\n"
        f"  B: {{program: {RELAY}, size: 4}}\nconnections:\n")
PRE, POST, W = [0, 1, 4, 2, 0], [0, 0, 3, 1, 2], [3, -4, 7, 1, -127]


def _net(tmp_path, conn: str, **arrays):
    for name, a in arrays.items():
        np.save(tmp_path / f"{name}.npy", np.asarray(a))
    p = tmp_path / "net.yaml"
    p.write_text(HEAD + conn)
    return p


def _synapses(path):
    c = load_network(path).connections[0]
    return c.weights.tolist(), c.mask.tolist()


def test_explicit_tables_equal_the_yaml_lists(tmp_path):
    lists = _net(tmp_path, f"  - {{from: A.held_out, to: B.value, type: explicit, "
                           f"pre: {PRE}, post: {POST}, weight: {W}}}\n")
    want = _synapses(lists)
    arrays = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: explicit, "
                            "pre: pre.npy, post: post.npy, weight: w.npy}\n",
                  pre=PRE, post=POST, w=np.asarray(W, np.int8))
    assert _synapses(arrays) == want
    one = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: explicit, "
                         "pre: pre.npy, post: post.npy, weight: 2}\n", pre=PRE, post=POST)
    assert _synapses(one)[1] == want[1]


def test_a_dense_weight_matrix_equals_the_yaml_rows(tmp_path):
    rows = np.arange(-10, 10).reshape(4, 5)
    lists = _net(tmp_path, f"  - {{from: A.held_out, to: B.value, type: dense, "
                           f"weight: {rows.tolist()}}}\n")
    arrays = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: dense, "
                            "weight: m.npy}\n", m=rows.astype(np.int16))
    assert _synapses(arrays) == _synapses(lists)
    some = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: dense, pre: pi.npy, "
                          "post: [1, 3], weight: s.npy}\n", pi=[4, 0], s=[[1, 2], [3, 4]])
    W, M = _synapses(some)
    assert W[1][4] == 1 and W[1][0] == 2 and W[3][4] == 3 and sum(map(sum, M)) == 4


BAD = [
    ("pre: pre.txt, post: post.npy, weight: 1", {"post": POST}, "E1103", "a .npy file"),
    ("pre: nope.npy, post: post.npy, weight: 1", {"post": POST}, "E1100", "no such file"),
    ("pre: pre.npy, post: post.npy, weight: 1", {"pre": [0.5] * 5, "post": POST}, "E1103",
     "1-D integer array"),
    ("pre: pre.npy, post: post.npy, weight: 1", {"pre": [[0]], "post": POST}, "E1103",
     "got 2-D int64"),
    ("pre: pre.npy, post: post.npy, weight: 1", {"pre": [0, 9, 1, 2, 3], "post": POST},
     "E1107", "element [1] is 9, outside [0, 4]"),
    ("pre: pre.npy, post: post.npy, weight: w.npy", {"pre": PRE, "post": POST,
                                                     "w": [1, 2, 300, 4, 5]},
     "E1119", "element [2] is 300, outside [-128, 127]"),
    ("pre: pre.npy, post: post.npy, weight: 1", {"pre": [0, 1, 0], "post": [2, 2, 2]},
     "E1122", "synapse 0 -> 2 is listed twice"),
    ("pre: pre.npy, post: post.npy, weight: w.npy", {"pre": PRE, "post": POST, "w": [1]},
     "E1115", "1 weights, the index lists need 5"),
    ("pre: pre.npy, post: [0, 0, 3, 1, 2], weight: 1", {"pre": PRE}, "E1103",
     "'post' must be a .npy file too"),
    ("pre: obj.npy, post: post.npy, weight: 1", {"post": POST}, "E1103",
     "1-D integer array (a list of neuron indices), got 1-D object"),
    ("pre: pre.npy, post: post.npy, weight: w.npy",
     {"pre": PRE, "post": POST, "w": np.array([1, 2, 2 ** 64 - 1, 4, 5], np.uint64)},
     "E1107", "element [2] is 18446744073709551615, outside the 64-bit signed range"),
    ("pre: huge.npy, post: post.npy, weight: 1", {"post": POST}, "E1101",
     "its header says 99999999999999 of int64"),
    ("pre: cut.npy, post: post.npy, weight: 1", {"post": POST}, "E1101", "40 bytes; 16 follow"),
]


def _header_only(path, shape, data: bytes) -> None:
    """A .npy file whose header claims ``shape`` of int64, followed by ``data``."""
    from numpy.lib import format as npy
    with open(path, "wb") as f:
        npy.write_array_header_1_0(f, {"descr": "<i8", "fortran_order": False,
                                       "shape": shape})
        f.write(data)


@pytest.mark.parametrize("keys, arrays, code, text", BAD, ids=[b[2] + "-" + str(i)
                                                              for i, b in enumerate(BAD)])
def test_a_bad_table_is_a_diagnostic_at_its_key(tmp_path, keys, arrays, code, text):
    path = _net(tmp_path, f"  - {{from: A.held_out, to: B.value, type: explicit, {keys}}}\n",
                **arrays)
    np.save(tmp_path / "obj.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    _header_only(tmp_path / "huge.npy", (99999999999999,), b"")
    _header_only(tmp_path / "cut.npy", (5,), bytes(16))      # 5 int64 need 40 bytes
    r = run_cli(["map", str(path)])
    assert r.exit_code == 1, r.output
    assert f"error[{code}]" in r.output and text in r.output, r.output
    assert "net.yaml:5:" in r.output and "E0999" not in r.output


def test_big_endian_and_fortran_order_tables_read_as_numpy_does(tmp_path):
    rows = np.arange(-10, 10).reshape(4, 5)
    lists = _net(tmp_path, f"  - {{from: A.held_out, to: B.value, type: dense, "
                           f"weight: {rows.tolist()}}}\n")
    for a in (rows.astype(">i2"), np.asfortranarray(rows)):
        arrays = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: dense, "
                                "weight: m.npy}\n", m=a)
        assert _synapses(arrays) == _synapses(lists)


def test_a_fifo_as_a_table_is_refused_without_blocking(tmp_path):
    os.mkfifo(tmp_path / "pre.npy")
    path = _net(tmp_path, "  - {from: A.held_out, to: B.value, type: explicit, "
                          "pre: pre.npy, post: post.npy, weight: 1}\n", post=POST)
    r = run_cli(["map", str(path)])
    assert r.exit_code == 1 and "error[E1100]" in r.output, r.output
