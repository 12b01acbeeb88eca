"""``python -m ucc.cli``: the ``ucc`` command (the console script is ``ucc.boot:main``).

Python has imported the package :mod:`ucc.cli` (click, nothing of ucc) before this
module runs; the bytecode cache is set up here, before any command imports ucc.
"""
from ucc.boot import bytecode_cache

bytecode_cache()

from ucc.cli import main  # noqa: E402

main()
