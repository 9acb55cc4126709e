"""Hydraulic analysis of sphillway output files (SPEC §3).

Modules: :mod:`.geometry` (``HydraulicGeometry``, the ``geometry`` JSON), :mod:`.frames`
(reading output files), :mod:`.interpolation` (kernel/MLS interpolation, time averaging),
:mod:`.sections` (depths, discharge, critical section, upstream head), :mod:`.profiles`
(boundary layer, power law, inception point, energy), :mod:`.pressure` (Oger wall pressure,
step faces, cavitation), :mod:`.spacing` (nearest-neighbour distances, the pairing
instability) and :mod:`.report` (``analyze_file``).
"""

from .frames import Frame, SimulationOutput, read_output, select_frames
from .geometry import HydraulicGeometry
from .interpolation import CellList, Interpolation, Sampler, interpolate
from .pressure import (cavitation_limit_discharge, minimum_cavitation_index, oger_pressure,
                       step_face_pressures, step_faces, wall_pressure)
from .profiles import (boundary_layer_thickness, energy_coefficient, energy_loss_slope,
                       inception_point, power_law_exponent, step_edge_analysis)
from .report import add_analyze_arguments, analyze_file, run_analyze
from .sections import (Section, SectionProfile, colour_depth, crest_free_surface,
                       critical_section, highest_particle_depth, sample_section, upstream_head)
from .spacing import lattice_order, nearest_neighbour_distance

__all__ = [
    "Frame", "SimulationOutput", "read_output", "select_frames", "HydraulicGeometry",
    "CellList", "Interpolation", "Sampler", "interpolate",
    "Section", "SectionProfile", "sample_section", "colour_depth", "highest_particle_depth",
    "critical_section", "upstream_head", "crest_free_surface",
    "boundary_layer_thickness", "power_law_exponent", "energy_coefficient", "inception_point",
    "energy_loss_slope", "step_edge_analysis",
    "oger_pressure", "wall_pressure", "step_faces", "step_face_pressures",
    "minimum_cavitation_index", "cavitation_limit_discharge",
    "nearest_neighbour_distance", "lattice_order",
    "analyze_file", "add_analyze_arguments", "run_analyze",
]
