"""Typed settings of a validated study config: the engine's and the samplers'.

The accuracy (:func:`rtvcore.presets.accuracy_settings`) is resolved from the
config once; the engine and the samplers get frozen settings derived from it
(one ``mf``: the config's ``sky.mf``, which the sky file must match).
"""

from __future__ import annotations

from rtvcore.engine import EngineSettings
from rtvcore.presets import accuracy_settings
from rtvcore.sampling.samplers import LightfieldSettings


def engine_settings(cfg: dict) -> EngineSettings:
    """:class:`~rtvcore.engine.EngineSettings` of a config (its accuracy and ``sky.mf``)."""
    return EngineSettings.from_accuracy(accuracy_settings(cfg), cfg["sky"]["mf"])


def lightfield_settings(cfg: dict) -> LightfieldSettings:
    """:class:`~rtvcore.sampling.samplers.LightfieldSettings` of a config's accuracy."""
    return LightfieldSettings.from_accuracy(accuracy_settings(cfg))
