"""Time and memory limits for a command run in-process, so that a regression fails
instead of hanging or swapping the test run.

``deadline(seconds)`` raises :class:`Expired` in the running code when the time is up.
Expired is a BaseException, not an OSError like TimeoutError: ucc's handlers (which turn
OSError into E0910 and any Exception into E0999) cannot swallow it, and it ends the test
as a failure wherever the code was waiting.  ``memory_cap(extra)`` lets this process
map at most ``extra`` more bytes (RLIMIT_AS) until it ends: an allocation beyond them
fails with MemoryError, which ucc reports as E0919 (out of memory): a test that caps
memory checks that the input was refused before that (E1134 and the like)."""
from __future__ import annotations

import contextlib
import resource
import signal


class Expired(BaseException):
    """The deadline of :func:`deadline` passed."""


@contextlib.contextmanager
def deadline(seconds: int):
    def expired(*_):
        raise Expired(f"no answer in {seconds} s: a read blocked or a loop did not end")
    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def address_space() -> int:
    """The bytes of address space this process maps now."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * resource.getpagesize()


@contextlib.contextmanager
def memory_cap(extra: int):
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = address_space() + extra
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
