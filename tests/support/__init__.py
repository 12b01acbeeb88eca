"""Helpers shared by the test modules (tests/README.md), imported as
``from tests.support.vmbuild import obj``; no test lives here."""
