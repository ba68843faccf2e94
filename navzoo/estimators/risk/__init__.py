"""Risk perception (collision probability) and path selection (sector passability); no gym import."""

from navzoo.estimators.risk.collision_probability import RiskParams, collision_probability, risk_features
from navzoo.estimators.risk.passability import PassabilityParams, SectorPassability, box_iou, box_overlap

__all__ = ["RiskParams", "collision_probability", "risk_features", "PassabilityParams", "SectorPassability",
           "box_iou", "box_overlap"]
