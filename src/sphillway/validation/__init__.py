"""Validation against the laboratory data of SPEC §5 (issue 7).

:mod:`.hager_schwalt`: the broad-crested weir of Hager & Schwalt (1994), steady runs through
an inflow reach, discharge error at the simulated head, and the study's draining tank.
:mod:`.meireles_matos`: the stepped spillway of Meireles & Matos (2009), steady runs (critical
depth, inception point, energy loss), and the study's draining tank read window by window.
:mod:`.common`: named numerical schemes (:data:`SCHEMES`; the validation runs use
:data:`VALIDATION_SCHEME`, the sweeps :data:`DEFAULT_SCHEME`), running a case, frame windows,
the per-frame crest discharge and head of an unsteady run, JSON/CSV writers.
:mod:`.resolution`: the particles a weir or spillway case puts across its crest and its
inception depth, beside what the validation runs read at that resolution
(:func:`resolution_advice`, printed by ``sphillway check``).
"""

from .common import DEFAULT_SCHEME, SCHEMES, VALIDATION_SCHEME, run_case, scheme_options
from . import hager_schwalt, meireles_matos, resolution
from .resolution import expected_flow, resolution_advice

__all__ = ["DEFAULT_SCHEME", "SCHEMES", "VALIDATION_SCHEME", "run_case", "scheme_options",
           "hager_schwalt", "meireles_matos", "resolution", "expected_flow",
           "resolution_advice"]
