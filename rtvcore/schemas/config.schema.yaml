$schema: "https://json-schema.org/draft/2020-12/schema"
title: rtvcore study configuration
description: >
  One daylight study: scene, weather, site, analysis points, schedule,
  accuracy and outputs. Paths are relative to the folder snakemake runs in.
type: object
additionalProperties: false
required: [study, scene, weather, grids]
$defs:
  vec3:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  xy:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  polygon:
    type: array
    items: {$ref: "#/$defs/xy"}
    minItems: 3
  name:
    type: string
    pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*$"
properties:
  study:
    description: study name; results land in results/<study>/
    $ref: "#/$defs/name"
  engine:
    description: renderer that answers the samplers
    type: string
    enum: [embree, radiance]
    default: embree
  scene:
    type: object
    additionalProperties: false
    required: [files]
    properties:
      files:
        description: Radiance scene files (materials first), read in order
        type: array
        items: {type: string}
        minItems: 1
      meshes:
        description: OBJ / PLY / glTF files with materials assigned by name
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [file]
          properties:
            file: {type: string}
            materials:
              type: object
              additionalProperties: {type: string}
              default: {}
            default: {type: string}
            scale: {type: number, exclusiveMinimum: 0, default: 1.0}
      tessellation_tolerance:
        description: largest distance between a curved surface and its triangles [m]
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
      allow_commands:
        description: run inline '!command' lines of scene files with the Radiance tools
        type: boolean
        default: false
  weather:
    type: object
    additionalProperties: false
    required: [file]
    properties:
      file:
        description: EPW (or Radiance .wea) weather file
        type: string
  site:
    type: object
    additionalProperties: false
    default: {}
    properties:
      ground_reflectance:
        type: number
        minimum: 0
        maximum: 1
        default: 0.2
      north_rotation:
        description: >
          angle [deg] from the model's +Y axis to true north, positive
          counter-clockwise seen from above (90 means true north is model -X)
        type: number
        minimum: -360
        maximum: 360
        default: 0.0
  sky:
    type: object
    additionalProperties: false
    default: {}
    properties:
      mf:
        description: Reinhart sky subdivision (1 = 145 Tregenza patches)
        type: integer
        enum: [1, 2, 4, 6]
        default: 4
      sun_spacing:
        description: angular spacing of representative suns over the sun path [deg]
        type: number
        minimum: 0.5
        maximum: 20
        default: 3.0
  schedule:
    type: object
    additionalProperties: false
    default: {}
    properties:
      kind:
        description: lm83 (08:00-18:00 every day), daylight (sun above horizon), all, or hours
        type: string
        enum: [lm83, daylight, all, hours]
        default: lm83
      clock:
        description: local standard time, or local clock time with US or EU daylight saving
        type: string
        enum: [standard, dst_us, dst_eu]
        default: standard
      start_hour: {type: number, minimum: 0, maximum: 24, default: 8}
      end_hour: {type: number, minimum: 0, maximum: 24, default: 18}
      months:
        type: array
        items: {type: integer, minimum: 1, maximum: 12}
        default: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
  grids:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [name]
      oneOf:
        - required: [floor]
        - required: [pts]
      properties:
        name: {$ref: "#/$defs/name"}
        floor:
          description: floor outline in plan [m]
          $ref: "#/$defs/polygon"
        holes:
          type: array
          items: {$ref: "#/$defs/polygon"}
        pts:
          description: Radiance points file (x y z dx dy dz)
          type: string
        floor_z: {type: number, default: 0.0}
        spacing: {type: number, minimum: 0.05, maximum: 10, default: 0.61}
        height: {type: number, minimum: 0, maximum: 10, default: 0.76}
        margin: {type: number, minimum: 0, maximum: 5, default: 0.3}
        mode:
          description: illuminance (sensor coefficients) or lightfield (360-degree)
          type: string
          enum: [illuminance, lightfield]
          default: illuminance
  views:
    type: array
    default: []
    items:
      type: object
      additionalProperties: false
      required: [name, position, directions]
      properties:
        name: {$ref: "#/$defs/name"}
        position: {$ref: "#/$defs/vec3"}
        up: {$ref: "#/$defs/vec3"}
        directions:
          type: array
          minItems: 1
          items:
            oneOf:
              - $ref: "#/$defs/vec3"
              - type: object
                additionalProperties: false
                required: [name, direction]
                properties:
                  name: {$ref: "#/$defs/name"}
                  direction: {$ref: "#/$defs/vec3"}
  window_groups:
    type: array
    default: []
    items:
      type: object
      additionalProperties: false
      required: [name, modifiers]
      properties:
        name: {$ref: "#/$defs/name"}
        modifiers:
          description: glazing material names of this group's windows
          type: array
          items: {type: string}
          minItems: 1
        shade_transmittance:
          description: diffuse transmittance of the closed shade (LM-83 default 5 %)
          type: number
          minimum: 0
          maximum: 1
          default: 0.05
  accuracy:
    type: object
    additionalProperties: false
    default: {}
    properties:
      preset:
        type: string
        enum: [quick, default, high]
        default: default
      threshold: {type: number, exclusiveMinimum: 0, maximum: 10}
      levels: {type: integer, minimum: 1, maximum: 12}
      start_resolution: {type: integer, minimum: 2, maximum: 256}
      bounces: {type: integer, minimum: 0, maximum: 16}
      sensor_samples: {type: integer, minimum: 1, maximum: 1000000}
      ray_samples: {type: integer, minimum: 1, maximum: 4096}
      sun_start: {type: integer, minimum: 2, maximum: 256}
      sun_levels: {type: integer, minimum: 1, maximum: 12}
      sun_ray_samples: {type: integer, minimum: 1, maximum: 4096}
      view_sun_spacing: {type: number, minimum: 0.5, maximum: 30}
      sky_budget: {type: number, exclusiveMinimum: 0, maximum: 1}
      scatter_resolution: {type: integer, minimum: 2, maximum: 512}
      scatter_samples: {type: integer, minimum: 1, maximum: 4096}
      grid_sun_samples: {type: integer, minimum: 1, maximum: 1000000}
      seed: {type: integer, minimum: 0}
  chunks:
    type: object
    additionalProperties: false
    default: {}
    properties:
      points: {type: integer, minimum: 1, default: 64}
      suns: {type: integer, minimum: 1, default: 32}
      hours: {type: integer, minimum: 1, default: 8760}
  outputs:
    type: object
    additionalProperties: false
    default: {}
    properties:
      images:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [view, month, day, hour]
          properties:
            view: {type: string}
            month: {type: integer, minimum: 1, maximum: 12}
            day: {type: integer, minimum: 1, maximum: 31}
            hour: {type: number, minimum: 0, maximum: 24}
            angle:
              description: angular fisheye field of view [deg]; 360 shows the whole sphere
              type: number
              enum: [180, 360]
              default: 180
      glare_threshold:
        description: >
          glare source threshold: a luminance [cd/m2] above 100, or a factor (<= 100) on the
          mean luminance of the view (or of the task area, with task_angle)
        type: number
        exclusiveMinimum: 0
        default: 2000
      glare_sources:
        description: >
          annual glare sources: evalglare (samples above the threshold grouped as evalglare
          groups pixels, samples >= 50000 cd/m2 extracted as sources of their own) or samples
          (every sample above the threshold a source of its own)
        type: string
        enum: [evalglare, samples]
        default: evalglare
      task_angle:
        description: half-angle [deg] of the task area around the view direction for a relative threshold
        type: number
        exclusiveMinimum: 0
        maximum: 90
      dgp_thresholds:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        default: [0.35, 0.40, 0.45]
