"""Time to compile every neuron program under programs/ (issue: under 0.5 s).

    python benchmarks/compile_speed.py

Prints the first pass in a fresh process (it includes building the lark parser) and
two more passes, plus the import time of the front end.  Not a timed test.
"""
import glob
import time
from pathlib import Path

t0 = time.perf_counter()
from ucc.frontend import compile_file  # noqa: E402
from ucc.profile import load_profile  # noqa: E402

t1 = time.perf_counter()
root = Path(__file__).resolve().parents[1]
files = sorted(f for f in glob.glob(str(root / "programs/**/*.uc"), recursive=True)
               if "/lib/" not in f)
prof = load_profile()
for rep in range(3):
    t = time.perf_counter()
    words = sum(len(compile_file(f, prof).words) for f in files)
    print(f"pass {rep}: {len(files)} programs, {words} words in {time.perf_counter() - t:.3f} s")
print(f"import of the front end: {t1 - t0:.3f} s")
