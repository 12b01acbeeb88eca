"""The ucc register-level VM: networks of microcoded neurons, four engines, one semantics.

* :func:`load_network` – net.yaml -> :class:`Network` (docs/network.md)
* :class:`Simulation` – the host interface (docs/vm.md)
* engines (vm.sim.ENGINES, imported on first use): ``reference`` (the oracle),
  ``batched`` (numpy), ``compiled`` (C), ``lanes`` (C++, agents in SIMD lanes)
"""
from .faults import VMFault  # noqa: F401
from .loader import load_network, loads_network  # noqa: F401
from .sim import ENGINES, Simulation  # noqa: F401
from .spec import Network  # noqa: F401
