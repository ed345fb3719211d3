"""Exception hierarchy of hybridvs.

Every error the package raises on purpose derives from :class:`HybridVSError`, so a caller
(the CLI in particular) can report it as one line and exit with status 2.
"""

from __future__ import annotations


class HybridVSError(Exception):
    """Root of all hybridvs errors."""


class ScenarioError(HybridVSError):
    """A scenario (or a ``--set`` override) is invalid.

    Attributes:
        field: Dotted path of the offending field, e.g. ``"law.gain.value"``.
        message: What is wrong and how to fix it.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)


class UnknownLawError(ScenarioError):
    """The requested control law is not in the registry."""


class BackendError(HybridVSError):
    """A simulation backend cannot be built or cannot perform the requested step."""


class EstimationError(HybridVSError):
    """A pose / geometry estimate cannot be computed from the available measurements."""


class GeometryError(HybridVSError):
    """An input is not a valid geometric object (e.g. a non-rotation matrix)."""
