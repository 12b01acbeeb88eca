"""``python -m ucc``: the ``ucc`` command (as ``python -m ucc.cli`` and the console
script ``ucc.boot:main``)."""
from ucc.boot import bytecode_cache

bytecode_cache()

from ucc.cli import main  # noqa: E402

main(prog_name="ucc")
