"""The config layer: the study config's schema (``schemas/config.schema.yaml``), loading and
validation (:mod:`~rtvcore.settings.config`), the accuracy presets
(:mod:`~rtvcore.settings.presets`), the typed settings tree a validated config becomes
(:mod:`~rtvcore.settings.study`), each job family's settings and config slice
(:mod:`~rtvcore.settings.jobs`, serialised by :mod:`~rtvcore.settings.serial`).

Nothing is imported here: the engine and the samplers read :mod:`rtvcore.settings.presets`
(a leaf module) without the rest of the layer.
"""
