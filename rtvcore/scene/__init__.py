"""The scene: Radiance files and meshes compiled into triangles, materials and analysis points.

- :mod:`~rtvcore.scene.radfile`: Radiance scene-file parsing;
- :mod:`~rtvcore.scene.materials`: materials and their optical parameters;
- :mod:`~rtvcore.scene.tessellate`: Radiance surfaces to triangles;
- :mod:`~rtvcore.scene.model`: the compiled scene (``scene.h5``) and window groups;
- :mod:`~rtvcore.scene.points`: grids and views of a study (``points.h5``);
- :mod:`~rtvcore.scene.point_check`: points inside geometry, on a surface or under the floor.
"""
