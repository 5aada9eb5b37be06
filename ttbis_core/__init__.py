"""ttbis: train-track-bridge interaction of a high-speed train on a ballasted track and a bridge.

Quick start::

    import ttbis_core as tt
    sc = tt.load_case("paper", {"speed": 50.0, "with_track": False})
    res = tt.simulate(sc)
    res.frame      # pandas DataFrame indexed by time (s)
    res.peaks()    # max |value| per column
"""

from .cases import (
    load_case,
    load_file,
    override_names,
    provenance,
    scenario_hash,
    with_overrides,
)
from .errors import (
    AccuracyWarning,
    ContactLossWarning,
    DivergenceError,
    ParameterError,
    TTBISError,
    UnstableTimeStepError,
    UnusualValueWarning,
)
from .limits import TooLargeError
from .model import System, assemble
from .simulate import Result, clear_caches, simulate
from .sweep import sweep

__version__ = "0.1.0"

__all__ = [
    "AccuracyWarning",
    "ContactLossWarning",
    "DivergenceError",
    "ParameterError",
    "Result",
    "System",
    "TTBISError",
    "TooLargeError",
    "UnstableTimeStepError",
    "UnusualValueWarning",
    "__version__",
    "assemble",
    "clear_caches",
    "load_case",
    "load_file",
    "override_names",
    "provenance",
    "scenario_hash",
    "simulate",
    "sweep",
    "with_overrides",
]
