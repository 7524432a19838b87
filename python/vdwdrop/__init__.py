"""vdwdrop: modified SPH simulation of oscillating 2D van der Waals micro-drops.

The C++ core (``vdwdrop._core``) holds the particle state (:class:`Drop`), the kernels
(:class:`Kernel`) and the time integration (:class:`Integrator`); the Python modules set up runs,
analyse them, write HDF5 and draw plots.
"""

from ._core import (
    Drop,
    Integrator,
    Kernel,
    NumericalError,
    __version__,
    build_info,
    get_num_threads,
    neighbour_pairs,
    set_num_threads,
)
from .parallel import NumThreads
from . import analysis, checkpoint, config, experiment, io, theory  # noqa: E402
from .experiment import equilibrate, oscillate  # noqa: E402

__all__ = [
    "Drop",
    "Integrator",
    "Kernel",
    "NumericalError",
    "NumThreads",
    "analysis",
    "checkpoint",
    "config",
    "equilibrate",
    "experiment",
    "io",
    "oscillate",
    "theory",
    "__version__",
    "build_info",
    "get_num_threads",
    "neighbour_pairs",
    "set_num_threads",
]
