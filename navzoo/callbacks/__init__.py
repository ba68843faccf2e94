"""SB3 callbacks: episode metrics and SPS logging, checkpoint pruning, level curriculum."""

from navzoo.callbacks.checkpoint import RunCheckpointCallback, latest_checkpoint
from navzoo.callbacks.curriculum import CurriculumCallback, LevelCurriculum
from navzoo.callbacks.metrics import EpisodeMetricsCallback

__all__ = ["CurriculumCallback", "EpisodeMetricsCallback", "LevelCurriculum", "RunCheckpointCallback",
           "latest_checkpoint"]
