"""Sampling and the lightfield store: wavelet-guided sampling of sky and sun per point.

- :mod:`~rtvcore.sampling.settings`: the samplers' settings (light, no SciPy);
- :mod:`~rtvcore.sampling.wavelet_sampler`: the adaptive wavelet sampler;
- :mod:`~rtvcore.sampling.cellmap`: sampled cells as quadtree leaves;
- :mod:`~rtvcore.sampling.samplers`: sky and sun lightfields of a point through an engine;
- :mod:`~rtvcore.sampling.fields`: the sampled data of one point (sky field, sun fields);
- :mod:`~rtvcore.sampling.lightfield`: the HDF5 lightfield store and its evaluation.
"""
