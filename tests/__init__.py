"""ucc's test suite: an importable package, so tests share helpers through
``tests.support`` (tests/README.md)."""
