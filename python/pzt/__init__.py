"""pzt: piezo stage identification, tuning and controller export (docs/python.md).

The functions are those of the pzt libraries the ``pzt`` program calls, so the module gives
the program's answers: ``identify`` the fit of ``pzt identify``, ``tune`` the gains of
``pzt tune`` for the same seed, ``export`` the file ``pzt export`` writes, ``verify`` the record of ``pzt export --verify``.
"""

from ._pzt import (  # noqa: F401
    Fit,
    Gains,
    InputError,
    Log,
    UnusableResult,
    export,
    export_formats,
    identify,
    read_log,
    simulate,
    tune,
    tuner_names,
    verify,
)

__all__ = [
    "Fit",
    "Gains",
    "InputError",
    "Log",
    "UnusableResult",
    "export",
    "export_formats",
    "identify",
    "read_log",
    "simulate",
    "tune",
    "tuner_names",
    "verify",
]
