"""sphillway: 2D weakly compressible SPH for weirs and stepped spillways.

The public API::

    import sphillway
    case = sphillway.load_case("case.toml")        # or sphillway.Case.from_dict({...})
    sim = sphillway.Simulation(case)
    sim.run(output="out.h5")
    frame = sphillway.read_frame("out.h5", -1)
    sphillway.resume("out.h5", until=2.0)           # continue from out.ckpt.h5
    sweep = sphillway.sweep.load_sweep("examples/sweeps/thesis_night.toml")
    sphillway.sweep.run_sweep(sweep)                # dask.distributed, resumable
    sphillway.study.aggregate(sweep.out_dir)        # fits, tables, design charts
"""

__version__ = "0.1.0"


def _versioned_numba_cache() -> None:
    """Point Numba's disk cache at a directory named after a hash of this package's source.

    Numba invalidates a cached function only when *its own* file changes, not when an
    inlined helper from another module does (``equations.tait_pressure`` inside
    ``integrators.verlet_update``), so an edited source checkout could silently run stale
    machine code.  Keyed on every ``.py`` file of the package, any edit gives a fresh cache.
    A user's own ``NUMBA_CACHE_DIR`` is respected."""
    import hashlib
    import os
    from pathlib import Path

    import numba

    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    digest = hashlib.sha1()
    here = Path(__file__).resolve().parent
    for path in sorted(here.rglob("*.py")):
        digest.update(str(path.relative_to(here)).encode())
        digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    numba.config.CACHE_DIR = str(base / "sphillway" / "numba" / digest.hexdigest()[:16])


_versioned_numba_cache()

from .case import Case, CaseError, load_case  # noqa: E402
from .io import frame_count, read_attrs, read_frame  # noqa: E402
from .kernels import KERNELS, get_kernel  # noqa: E402
from .neighbours import neighbour_pairs  # noqa: E402
from .simulation import Simulation, SimulationError  # noqa: E402
from .checkpoint import resume  # noqa: E402
from . import study, sweep  # noqa: E402

__all__ = ["__version__", "Case", "CaseError", "load_case", "Simulation", "SimulationError",
           "read_frame", "read_attrs", "frame_count", "get_kernel", "KERNELS",
           "neighbour_pairs", "resume", "study", "sweep"]
