# The workflow tests' study (tests/test_workflow.py): the default office, one row of grid points
# at 1 m, one view, MF 1, the quick preset, June working hours only: a whole run takes about a
# minute on 2 cores. Paths are relative to the folder snakemake runs in (the tests link config/
# there). Run it by hand: .venv/bin/snakemake --cores 2 --configfile .test/config.yaml
study: test
engine: embree

scene:
  files: [config/scene/office.rad]

weather:
  file: config/weather/USA_NJ_McGuire.AFB.724096_TMY3.epw

sky:
  mf: 1

schedule:
  kind: hours
  start_hour: 9
  end_hour: 17
  months: [6]

grids:
  - name: desk_row
    floor: [[0, 0], [12, 0], [12, 2], [0, 2]]
    spacing: 1.0
  - name: desk_glare                # lightfield grid: the first point is the view 'desk'
    pts: .test/glare_points.pts
    mode: lightfield
    view_directions: 4

views:
  - name: desk
    position: [3.3, 1.2, 1.2]
    directions:
      - {name: window, direction: [0, -1, 0]}

window_groups:
  - name: south
    modifiers: [glass_south]
  - name: west
    modifiers: [glass_west]

accuracy:
  preset: quick
  sensor_samples: 128

chunks:
  points: 6
  sun_jobs: 2
  lightfield_points: 1
  lightfield_sun_jobs: 2

outputs:
  images: []
