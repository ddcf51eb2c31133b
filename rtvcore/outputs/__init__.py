"""Outputs: pictures, tables, reports and hand-off files.

- :mod:`~rtvcore.outputs.render`: fisheye pictures traced per pixel;
- :mod:`~rtvcore.outputs.hdr`: Radiance HDR pictures;
- :mod:`~rtvcore.outputs.images`: false-colour and glare-source pictures;
- :mod:`~rtvcore.outputs.plan`: floor plans with points;
- :mod:`~rtvcore.outputs.report`: summary tables, plots and ``study.h5``;
- :mod:`~rtvcore.outputs.grid_chunks`: the chunk files of a grid, read one chunk at a time;
- :mod:`~rtvcore.outputs.exports`: compliance tables, blinds schedules, honeybee export;
- :mod:`~rtvcore.outputs.dc`: daylight coefficients as Radiance matrices (``rtv dc``);
- :mod:`~rtvcore.outputs.formats`: output file formats named by their extension.
"""
