# The embedded default study: an open-plan office near McGuire AFB, New Jersey
# (NREL TMY3). Every key is described in config/README.md (generated from
# rtvcore/settings/schemas/config.schema.yaml).
study: office_default
engine: embree

scene:
  files: [config/scene/office.rad]
  meshes: []
  tessellation_tolerance: 0.01
  allow_commands: false

weather:
  file: config/weather/USA_NJ_McGuire.AFB.724096_TMY3.epw

site:
  ground_reflectance: 0.2
  north_rotation: 0.0

sky:
  mf: 4
  sun_spacing: 6.0

schedule:
  kind: lm83
  clock: standard
  start_hour: 8
  end_hour: 18

grids:
  - name: open_office
    floor: [[0, 0], [12, 0], [12, 8], [0, 8]]
    holes:
      - [[10.2, 6.2], [10.8, 6.2], [10.8, 6.8], [10.2, 6.8]]   # metal column
    floor_z: 0.0
    spacing: 0.61
    height: 0.76
    margin: 0.3
    mode: illuminance
  - name: open_office_glare        # annual glare at every point, 4 view directions
    floor: [[0, 0], [12, 0], [12, 8], [0, 8]]
    holes:
      - [[10.2, 6.2], [10.8, 6.2], [10.8, 6.8], [10.2, 6.8]]
    floor_z: 0.0
    spacing: 1.2
    height: 1.2                     # seated eye height
    margin: 0.6
    mode: lightfield
    view_directions: 4
    glare_sources: samples          # every sample above 2000 cd/m2 a source: 5x cheaper here

views:
  - name: south_desk
    position: [3.3, 1.2, 1.2]
    directions:
      - {name: east, direction: [1, 0, 0]}
      - {name: window, direction: [0, -1, 0]}
  - name: west_desk
    position: [1.2, 4.0, 1.2]
    directions:
      - {name: north, direction: [0, 1, 0]}
      - {name: window, direction: [-1, 0, 0]}
  - name: centre
    position: [6.0, 4.0, 1.2]
    directions:
      - {name: south, direction: [0, -1, 0]}
      - {name: column, direction: [1, 0.5, 0]}
  - name: east_desk
    position: [11.0, 3.5, 1.2]
    directions:
      - {name: west, direction: [-1, 0, 0]}

window_groups:
  # the south windows have a diffusing roller shade (5 %), drawn in the hours a view that
  # sees them would have DGP above 0.40 (rule: glare); the west window LM-83's 5 % blinds
  - name: south
    modifiers: [glass_south]
    states:
      - {name: roller, transmittance: 0.05}
    rule: glare
  - name: west
    modifiers: [glass_west]
    shade_transmittance: 0.05

accuracy:
  preset: default

chunks:
  points: 64

outputs:
  images:
    - {view: south_desk, month: 12, day: 21, hour: 12}
    - {view: west_desk, month: 6, day: 21, hour: 17}
    - {view: centre, month: 3, day: 21, hour: 10, angle: 360}
  glare_threshold: 2000
  dgp_thresholds: [0.35, 0.40, 0.45]
  # EN 17037 exposure to sunlight on 21 March; the standard's minimum solar altitude depends on
  # the latitude (this site is not in Europe: 10 deg stands for the value of your site's)
  sunlight_exposure: {date: "03-21", min_altitude: 10}
