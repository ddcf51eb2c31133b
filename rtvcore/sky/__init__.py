"""The sky: weather files, sun positions, Perez skies and the annual sky of a study.

- :mod:`~rtvcore.sky.weather`: EPW reading and checks;
- :mod:`~rtvcore.sky.solar`: sun positions and the sun disc constants;
- :mod:`~rtvcore.sky.schedule`: which hours count;
- :mod:`~rtvcore.sky.skypatches`: Reinhart / Tregenza patches in gendaymtx order;
- :mod:`~rtvcore.sky.perez`: the Perez all-weather model;
- :mod:`~rtvcore.sky.suns`: representative suns;
- :mod:`~rtvcore.sky.radsky`: one hour as a Radiance sky description;
- :mod:`~rtvcore.sky.radmatrix`: Radiance matrix files;
- :mod:`~rtvcore.sky.annual`: the annual sky (``sky.h5``) and its products with coefficients.
"""
