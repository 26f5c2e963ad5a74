"""Structure analysis of confined suspensions with freud (``docs/design.md`` section 4).

Every function reads a GSD frame (``gsd.hoomd.Frame``), a
:class:`~hoomd_confsusp.analysis.frames.Configuration`, or numpy arrays plus a
box, and returns numpy arrays or small dataclasses. Modules:

* :mod:`.frames`: reading frames/arrays, wall planes, the padded freud box;
* :mod:`.profiles`: density profiles across the gap;
* :mod:`.layering`: the layering order parameter xi and layer assignment;
* :mod:`.bond_order`: psi_4 and psi_6 per layer;
* :mod:`.buckling`: out-of-plane displacement field, its structure factor, stripes;
* :mod:`.bridges`: contact network, clusters, wall-to-wall bridges;
* :mod:`.rdf`: overall and in-layer radial distribution functions;
* :mod:`.regime`: a structural regime label per frame;
* :mod:`.trajectory`: all of the above per frame and over a trajectory;
* :mod:`.strain`: effective strain, velocity profile and wall slip from displacements
  between frames;
* :mod:`.figures`: PNG figures;
* :mod:`.synthetic`: configurations with known structure (for tests and demos).

This package does not import the compiled engine (``hoomd_confsusp._core``).
"""

from .bond_order import LayerOrder, layer_bond_order, psi_k
from .bridges import BridgeResult, ContactNetwork, bridges, contact_network
from .buckling import StripeResult, displacement_structure_factor, layer_stripes
from .frames import (
    Configuration,
    as_configuration,
    from_arrays,
    from_frame,
    open_trajectory,
    read_frame,
)
from .layering import LayeringResult, assign_layers, find_layer_peaks, layering_order
from .profiles import DensityProfile, density_profile
from .rdf import RDFResult, rdf, slab_rdf
from .regime import RegimeThresholds, classify_regime
from .strain import StrainResult, TrackedFrames, effective_strain
from .trajectory import (
    AnalysisOptions,
    FrameAnalysis,
    TrajectoryAnalysis,
    analyze_frame,
    analyze_trajectory,
    select_frames,
)

__all__ = [
    "AnalysisOptions",
    "BridgeResult",
    "Configuration",
    "ContactNetwork",
    "DensityProfile",
    "FrameAnalysis",
    "LayerOrder",
    "LayeringResult",
    "RDFResult",
    "RegimeThresholds",
    "StrainResult",
    "StripeResult",
    "TrackedFrames",
    "TrajectoryAnalysis",
    "analyze_frame",
    "analyze_trajectory",
    "as_configuration",
    "assign_layers",
    "bridges",
    "classify_regime",
    "contact_network",
    "density_profile",
    "displacement_structure_factor",
    "effective_strain",
    "find_layer_peaks",
    "from_arrays",
    "from_frame",
    "layer_bond_order",
    "layer_stripes",
    "layering_order",
    "open_trajectory",
    "psi_k",
    "rdf",
    "read_frame",
    "select_frames",
    "slab_rdf",
]
