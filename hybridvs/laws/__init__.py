"""Visual servo control laws (batched over a leading axis)."""

from hybridvs.laws.base import Goal, LawOutput, Measurement, ServoLaw

__all__ = ["Goal", "LawOutput", "Measurement", "ServoLaw"]
