"""Registry of the control laws: ``hybridvs laws`` lists it."""

from __future__ import annotations

from dataclasses import dataclass

from hybridvs.config import LawConfig
from hybridvs.errors import UnknownLawError
from hybridvs.laws import hybrid, ibvs, modelfree, pbvs, twohalfd
from hybridvs.laws.base import ServoLaw


@dataclass(frozen=True)
class LawSpec:
    """A registered law.

    Attributes:
        name: Registry name (``law.name`` in a scenario).
        family: ``"ibvs" | "pbvs" | "2.5d" | "hybrid"``.
        cls: Implementation.
        min_points: Fewest target points the law needs.
        options: Name of the ``[law.*]`` table with its options.
        summary: One line for ``hybridvs laws``.
        model_free: The law uses the model-free estimates (``c0_T_c``, ``c0_T_cd``) of the
            ``[model_free]`` pipeline instead of the target's model.
    """

    name: str
    family: str
    cls: type[ServoLaw]
    min_points: int
    options: str
    summary: str
    model_free: bool = False


_LAWS: dict[str, LawSpec] = {
    s.name: s
    for s in (
        LawSpec(
            "ibvs",
            "ibvs",
            ibvs.IBVS,
            ibvs.MIN_POINTS,
            "ibvs",
            "image-based VS, v = -lambda L^+ (s - s*)",
        ),
        LawSpec(
            "pbvs",
            "pbvs",
            pbvs.PBVS,
            pbvs.MIN_POINTS,
            "pbvs",
            "position-based VS on the estimated pose",
        ),
        LawSpec(
            "2.5d",
            "2.5d",
            twohalfd.TwoHalfD,
            twohalfd.MIN_POINTS,
            "twohalfd",
            "2 1/2 D VS (Malis 1999): [x, y, log Z/Z*, theta u]",
        ),
        LawSpec(
            "jtc",
            "hybrid",
            hybrid.JTC,
            hybrid.MIN_POINTS,
            "hybrid",
            "5D: Jacobian transpose on [e_i; e_p]",
        ),
        LawSpec(
            "jpc",
            "hybrid",
            hybrid.JPC,
            hybrid.MIN_POINTS,
            "hybrid",
            "5D: Jacobian pseudo-inverse (Gauss-Newton) on [e_i; e_p]",
        ),
        LawSpec(
            "tmjc",
            "hybrid",
            hybrid.TMJC,
            hybrid.MIN_POINTS,
            "hybrid",
            "5D: transpose of the mean Jacobian (J + J*)/2",
        ),
        LawSpec(
            "pmjc",
            "hybrid",
            hybrid.PMJC,
            hybrid.MIN_POINTS,
            "hybrid",
            "5D: pseudo-inverse of the mean Jacobian (J + J*)/2",
        ),
        LawSpec(
            "jtc-mf",
            "hybrid",
            modelfree.JTCModelFree,
            modelfree.MIN_POINTS,
            "hybrid",
            "5D model-free (c0_T_c, c0_T_cd): Jacobian transpose",
            True,
        ),
        LawSpec(
            "jpc-mf",
            "hybrid",
            modelfree.JPCModelFree,
            modelfree.MIN_POINTS,
            "hybrid",
            "5D model-free: Jacobian pseudo-inverse",
            True,
        ),
        LawSpec(
            "tmjc-mf",
            "hybrid",
            modelfree.TMJCModelFree,
            modelfree.MIN_POINTS,
            "hybrid",
            "5D model-free: transpose of the mean Jacobian",
            True,
        ),
        LawSpec(
            "pmjc-mf",
            "hybrid",
            modelfree.PMJCModelFree,
            modelfree.MIN_POINTS,
            "hybrid",
            "5D model-free: pseudo-inverse of the mean Jacobian",
            True,
        ),
        LawSpec(
            "pbvs-mf",
            "pbvs",
            modelfree.PBVSModelFree,
            modelfree.MIN_POINTS,
            "pbvs",
            "model-free PBVS on cd_T_c = c0_T_cd^-1 c0_T_c (translation cd_t_c only)",
            True,
        ),
    )
}


def names() -> list[str]:
    """All registered law names."""
    return list(_LAWS)


def get(name: str) -> LawSpec:
    """The spec of law ``name``.

    Raises:
        UnknownLawError: with the list of known laws.
    """
    try:
        return _LAWS[name]
    except KeyError:
        raise UnknownLawError(
            "law.name", f"unknown law {name!r}; known laws: {', '.join(_LAWS)}"
        ) from None


def make(cfg: LawConfig) -> ServoLaw:
    """Instantiate the law configured by ``cfg``."""
    return get(cfg.name).cls(cfg)
