"""Validation against the laboratory data of SPEC §5 (issue 7).

:mod:`.hager_schwalt`: the broad-crested weir of Hager & Schwalt (1994), steady runs through
an inflow reach, discharge error at the simulated head.  :mod:`.common`: named numerical
schemes (:data:`SCHEMES`; the validation runs use :data:`VALIDATION_SCHEME`, the sweeps
:data:`DEFAULT_SCHEME`), running a case, frame windows, JSON/CSV writers.
"""

from .common import DEFAULT_SCHEME, SCHEMES, VALIDATION_SCHEME, run_case, scheme_options
from . import hager_schwalt

__all__ = ["DEFAULT_SCHEME", "SCHEMES", "VALIDATION_SCHEME", "run_case", "scheme_options",
           "hager_schwalt"]
