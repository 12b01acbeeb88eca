"""Ctrl-C ends any command with exit 130 and one line, and leaves no partial file: a
real SIGINT to a running `ucc run --out`, and an interrupt inside a write."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ucc import atomic

ROOT = Path(__file__).resolve().parents[2]


def _default_sigint() -> None:
    # a suite started as a background job (`cmd &` without job control) inherits SIGINT
    # ignored, and Python keeps an ignored SIGINT ignored: give the child the default
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_to_a_run_exits_130_and_leaves_no_partial_output(tmp_path):
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "ucc", "run", "programs/qlearn.yaml",
                          "--engine", "reference", "--updates", "1000000",
                          "--probe", "G.fire", "--out", str(out)],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_default_sigint)
    time.sleep(3)                                      # start-up done, simulating
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=30)
    assert p.returncode == 130, (stdout, stderr)
    assert "interrupted" in stderr and "Traceback" not in stderr
    leftovers = [f for f in tmp_path.rglob("*") if f.name.startswith(".")]
    assert leftovers == []


def test_an_interrupt_inside_a_write_leaves_the_old_file(tmp_path):
    f = tmp_path / "policy.json"
    f.write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with atomic.atomic_writer(f) as out:
            out.write(b"half of the new")
            raise KeyboardInterrupt
    assert f.read_text() == "old" and os.listdir(tmp_path) == ["policy.json"]
