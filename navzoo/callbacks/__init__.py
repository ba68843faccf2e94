"""SB3 callbacks: episode metrics and SPS, checkpoint pruning, level curriculum, milestone evaluation."""

from navzoo.callbacks.checkpoint import RunCheckpointCallback, latest_checkpoint
from navzoo.callbacks.curriculum import CurriculumCallback, LevelCurriculum
from navzoo.callbacks.metrics import EpisodeMetricsCallback
from navzoo.callbacks.milestones import MilestoneEvalCallback

__all__ = ["CurriculumCallback", "EpisodeMetricsCallback", "LevelCurriculum", "MilestoneEvalCallback",
           "RunCheckpointCallback",
           "latest_checkpoint"]
