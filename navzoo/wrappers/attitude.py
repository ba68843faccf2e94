"""``AttitudeEstimate``: adds the fused roll/pitch estimate to GravityFromImage-v0 flight observations.

Runs ``navzoo.estimators.attitude.fusion.AttitudeFusion`` on the stream the env already
produces (gyro every sample, accelerometer, camera frames when ``image_new``, LiDAR sweeps
when ``lidar_new``) and appends ``obs["attitude"] = (roll, pitch, var_roll, var_pitch)``
(rad, rad^2) to the Dict observation; ``info["attitude_estimate"]`` holds (roll, pitch).
At reset the filter starts from the first accelerometer reading (the vehicle hovers
there), with a 5 deg standard deviation, as an onboard filter would; it never sees the
truth. So a policy can fly on the estimate instead of the true attitude, and
``navzoo.callbacks.AttitudeMAECallback`` reports the estimate's error during training.
"""

from __future__ import annotations

import numpy as np
from gymnasium import ObservationWrapper, spaces

from navzoo.core.rotations import attitude_from_gravity
from navzoo.estimators.attitude.fusion import SOURCES, AttitudeFusion

__all__ = ["AttitudeEstimate"]


class AttitudeEstimate(ObservationWrapper):
    """Fused attitude estimate in the observation (module docstring).

    Args: ``sources``: gravity sources of the EKF, any of ``("acc", "cnn", "dgsphere")``
    (default DGSphere only; add ``"cnn"`` with ``checkpoint``); ``checkpoint``: a gravity-CNN
    file from ``navzoo train experiment=gravity_mle``; other keywords go to AttitudeFusion.
    """

    def __init__(self, env, sources=("dgsphere",), checkpoint: str | None = None, **fusion_kwargs):
        super().__init__(env)
        base = env.unwrapped
        if getattr(getattr(base, "config", None), "mode", None) != "flight":
            raise ValueError("AttitudeEstimate needs GravityFromImage-v0 with mode='flight' (IMU, camera, LiDAR)")
        sources = tuple(sources)
        if set(sources) - set(SOURCES):
            raise ValueError(f"sources={sources!r} must be among {SOURCES}")
        if "cnn" in sources and checkpoint is None:
            raise ValueError("sources includes 'cnn': pass checkpoint= a gravity-CNN file")
        self.cnn, self.cnn_extra = None, {}
        if checkpoint is not None:
            from navzoo.estimators.attitude.gravity_net import load_checkpoint

            self.cnn, self.cnn_extra = load_checkpoint(checkpoint)
        self.sources, self.fusion_kwargs = sources, fusion_kwargs
        self.dt = 1.0 / base.config.imu_rate
        self.noise = {"gyro_noise": base.config.gyro_noise, "accel_noise": base.config.accel_noise}
        self.observation_space = spaces.Dict({
            **env.observation_space.spaces,
            "attitude": spaces.Box(np.array([-np.pi, -np.pi / 2, 0, 0], np.float32),
                                   np.array([np.pi, np.pi / 2, np.inf, np.inf], np.float32), dtype=np.float32),
        })
        self.fusion: AttitudeFusion | None = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        roll0, pitch0 = attitude_from_gravity(-np.asarray(obs["imu"][3:], dtype=float))
        self.fusion = AttitudeFusion(self.sources, cnn=self.cnn, cnn_extra=self.cnn_extra, roll0=float(roll0),
                                     pitch0=float(pitch0), init_std_deg=5.0, **self.noise, **self.fusion_kwargs)
        out = self.observation(obs)
        info["attitude_estimate"] = (self.fusion.roll, self.fusion.pitch)
        return out, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        out = self.observation(obs)
        info["attitude_estimate"] = (self.fusion.roll, self.fusion.pitch)
        return out, reward, terminated, truncated, info

    def observation(self, obs):
        imu = np.asarray(obs["imu"], dtype=float)
        self.fusion.step(imu[:3], self.dt, accel=imu[3:], image=obs["image"] if obs["image_new"] else None,
                         points=obs["lidar"] if obs["lidar_new"] else None)
        var_r, var_p = self.fusion.variance
        return {**obs, "attitude": np.array([self.fusion.roll, self.fusion.pitch, var_r, var_p], np.float32)}
