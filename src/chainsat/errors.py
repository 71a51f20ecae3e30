"""Errors and warnings raised by chainsat.

Every error names the field, the offending value and the rule it breaks, in one line, so that
the CLI can print it verbatim. Warnings say what follows physically from doubtful input.
"""

from __future__ import annotations

from typing import Any

NO_VALUE = object()  # for errors about a field that is absent or has no single value


class ModelError(ValueError):
    """Invalid model input: one line naming the source, the field, the value and the rule.

    Pass ``value=NO_VALUE`` for a missing field or a file-level problem: the line then reads
    ``source: field: rule``.
    """

    def __init__(self, field: str, value: Any, rule: str, source: str | None = None) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        self.source = source
        super().__init__(self._line())

    def _line(self) -> str:
        where = f"{self.source}: " if self.source else ""
        if self.value is NO_VALUE:
            return f"{where}{self.field}: {self.rule}"
        return f"{where}{self.field} = {self.value!r}: {self.rule}"

    def with_source(self, source: str) -> ModelError:
        """Return the same error located in ``source`` (a file name)."""
        return ModelError(self.field, self.value, self.rule, source)


class ChainsatWarning(UserWarning):
    """Base class of chainsat's physical-plausibility warnings."""


class NonPhysicalInertiaWarning(ChainsatWarning):
    """Principal moments violate the triangle inequality (no real rigid body has them)."""


class UnstableConfigurationWarning(ChainsatWarning):
    """The gravity-gradient stiffness matrix is not positive definite."""


class NonEquilibriumWarning(ChainsatWarning):
    """phi = 0 is not an equilibrium (mass centres off the local vertical)."""


class NonPlanarWarning(ChainsatWarning):
    """Input that couples the pitch plane to roll/yaw, which the planar model ignores."""


class SimulationError(RuntimeError):
    """An integration that could not go on; carries the partial result."""

    def __init__(self, message: str, partial: Any = None) -> None:
        super().__init__(message)
        self.partial = partial
