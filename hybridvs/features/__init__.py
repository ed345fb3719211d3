"""Visual features and their interaction matrices (``ds/dt = L @ v`` for a camera twist ``v``)."""

from hybridvs.features.points import point_features, point_interaction
from hybridvs.features.pose import (
    pose_features_cdc,
    pose_interaction_cdc,
    thetau_interaction,
    translation_cto_interaction,
)
from hybridvs.features.twohalfd import twohalfd_features, twohalfd_interaction

__all__ = [
    "point_features",
    "point_interaction",
    "pose_features_cdc",
    "pose_interaction_cdc",
    "thetau_interaction",
    "translation_cto_interaction",
    "twohalfd_features",
    "twohalfd_interaction",
]
