"""SB3 callbacks: episode metrics and SPS, checkpoint pruning, level curriculum, milestone evaluation,
attitude-estimate error, SLAM pose and map error."""

from navzoo.callbacks.attitude import AttitudeMAECallback
from navzoo.callbacks.checkpoint import RunCheckpointCallback, StopOnSignal, checkpoint_sets, latest_checkpoint
from navzoo.callbacks.curriculum import CurriculumCallback, LevelCurriculum
from navzoo.callbacks.metrics import EpisodeMetricsCallback
from navzoo.callbacks.milestones import MilestoneEvalCallback
from navzoo.callbacks.slam import SlamMetricsCallback

__all__ = ["AttitudeMAECallback", "CurriculumCallback", "EpisodeMetricsCallback", "LevelCurriculum",
           "MilestoneEvalCallback", "RunCheckpointCallback", "SlamMetricsCallback", "StopOnSignal", "checkpoint_sets",
           "latest_checkpoint"]
