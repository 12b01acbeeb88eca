"""The VM's engines, all bit-exact with the reference interpreter (docs/engines.md).

:data:`ENGINES` maps an engine's name to its class; :data:`NEEDS_COMPILER` names those
that generate C or C++ and need a compiler at run time.  Adding an engine: a module
here with a class of the :class:`vm.engines.reference.ReferenceEngine` contract, one
line in ``Engines.WHERE``; the tests' ``engine`` fixture runs every conformance case on it.
"""
from __future__ import annotations

import importlib
from collections.abc import Mapping


class Engines(Mapping):
    """name -> engine class; each engine's module is imported when first asked for (a
    one-agent ``ucc run`` needs only the compiled engine: start-up is most of its time)."""
    WHERE = {"reference": ("vm.engines.reference", "ReferenceEngine"),
             "batched": ("vm.engines.batched", "BatchedEngine"),
             "compiled": ("vm.engines.compiled", "CompiledEngine"),
             "lanes": ("vm.engines.lanes", "LanesEngine")}

    def __getitem__(self, name: str):
        mod, cls = self.WHERE[name]
        return getattr(importlib.import_module(mod), cls)

    def __iter__(self):
        return iter(self.WHERE)

    def __len__(self) -> int:
        return len(self.WHERE)


ENGINES = Engines()

NEEDS_COMPILER = frozenset({"compiled", "lanes"})
