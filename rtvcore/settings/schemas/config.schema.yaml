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
    description: the model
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
            file:
              description: the mesh file (.obj, .ply, .gltf, .glb)
              type: string
            materials:
              description: mesh material or object name -> Radiance material name of the scene files
              type: object
              additionalProperties: {type: string}
              default: {}
            default:
              description: material for mesh parts that 'materials' does not name
              type: string
            scale:
              description: factor on the mesh coordinates (e.g. 0.001 for millimetres)
              type: number
              exclusiveMinimum: 0
              default: 1.0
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
    description: the weather year
    type: object
    additionalProperties: false
    required: [file]
    properties:
      file:
        description: EPW (or Radiance .wea) weather file
        type: string
  site:
    description: the site's ground and orientation
    type: object
    additionalProperties: false
    default: {}
    properties:
      ground_reflectance:
        description: reflectance of the ground (the sky model's ground patch)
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
    description: annual sky and representative suns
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
        description: >
          cell size [deg] of the representative suns over the sun path: the grid's reflected and
          scattered sun is computed once per representative sun (smaller: more suns, longer grid
          jobs), and the sky file's suns (rtv dc --direct-sun) use it. View glare uses
          accuracy.view_sun_spacing; beams and the directly seen sun are each hour's own.
        type: number
        minimum: 0.5
        maximum: 20
        default: 6.0
  schedule:
    description: analysis hours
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
      start_hour:
        description: start of the analysis hours of the day (kind hours; lm83 is 08:00-18:00) [h]
        type: number
        minimum: 0
        maximum: 24
        default: 8
      end_hour:
        description: end of the analysis hours of the day (kind hours) [h]
        type: number
        minimum: 0
        maximum: 24
        default: 18
      months:
        description: months of the analysis hours (kind hours)
        type: array
        items: {type: integer, minimum: 1, maximum: 12}
        default: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
  grids:
    description: LM-83 illuminance grids
    type: array
    items:
      type: object
      additionalProperties: false
      required: [name]
      oneOf:
        - required: [floor]
        - required: [pts]
      properties:
        name:
          description: grid name (results/<study>/grids/<name>.csv)
          $ref: "#/$defs/name"
        floor:
          description: floor outline in plan [m]
          $ref: "#/$defs/polygon"
        holes:
          description: outlines in plan left out of the grid (columns, shafts) [m]
          type: array
          items: {$ref: "#/$defs/polygon"}
        pts:
          description: Radiance points file (x y z dx dy dz)
          type: string
        floor_z:
          description: height of the floor [m]
          type: number
          default: 0.0
        spacing:
          description: distance between grid points [m] (LM-83 at most 0.61)
          type: number
          minimum: 0.05
          maximum: 10
          default: 0.61
        height:
          description: height of the work plane above the floor [m]
          type: number
          minimum: 0
          maximum: 10
          default: 0.76
        margin:
          description: distance of the points from the floor outline [m]
          type: number
          minimum: 0
          maximum: 5
          default: 0.3
        mode:
          description: illuminance (sensor coefficients) or lightfield (360-degree)
          type: string
          enum: [illuminance, lightfield]
          default: illuminance
        shades:
          description: >
            lightfield grids: open (glare with every blind open, the default) or operated (each
            window group in its state of the hour, as the views: one more sampled lightfield
            per point chunk and shade state, about one more grid's sampling cost per state)
          type: string
          enum: [open, operated]
        view_directions:
          description: >
            lightfield grids: number of horizontal view directions per point, the first +Y,
            then clockwise seen from above (4: +Y, +X, -Y, -X; 4 when neither this nor directions
            is given)
          type: integer
          minimum: 1
          maximum: 72
        directions:
          description: lightfield grids, instead of view_directions - view directions as [dx, dy, dz] or {name, direction}
          type: array
          minItems: 1
          items:
            oneOf:
              - {$ref: "#/$defs/vec3"}
              - type: object
                additionalProperties: false
                required: [name, direction]
                properties:
                  name:
                    description: direction name (the direction column of glare_grids/<grid>.csv)
                    $ref: "#/$defs/name"
                  direction:
                    description: view direction [dx, dy, dz]
                    $ref: "#/$defs/vec3"
        glare_sources:
          description: >
            lightfield grids: the glare-source definition of this grid (evalglare or samples, see
            outputs.glare_sources, the default); samples costs about a fifth of the integration
          type: string
          enum: [evalglare, samples]
        breeam_space_type:
          description: >
            illuminance grids: the BREEAM Hea 01 (CBDM) space type the grid is assessed as in
            compliance.csv (building type / space type; rtvcore/metrics/compliance.py)
          type: string
          enum: [education/preschools, education/higher_education,
                 healthcare/staff_and_public_areas, healthcare/patients_areas_and_consulting_rooms,
                 multi_residential/kitchen, multi_residential/living_rooms_dining_rooms_studies,
                 multi_residential/non_residential_or_communal_spaces, retail/sales_areas,
                 retail/other_occupied_areas, prison/cells_and_custody_cells,
                 prison/internal_association_or_atrium, prison/patient_care_spaces,
                 prison/teaching_lecture_and_seminar_spaces, office/occupied_spaces,
                 creche/occupied_spaces, other/occupied_spaces]
          default: office/occupied_spaces
        point_check:
          description: points inside geometry or on a surface stop the run (error), are reported (warn), or are not looked for (off); a bare off reads as false in YAML and means off too
          enum: [error, warn, "off", false]
          default: error
  views:
    description: view points for annual glare (each with one or more view directions)
    type: array
    default: []
    items:
      type: object
      additionalProperties: false
      required: [name, position, directions]
      properties:
        name:
          description: view point name (results/<study>/glare/<name>.csv)
          $ref: "#/$defs/name"
        position:
          description: eye position [m]
          $ref: "#/$defs/vec3"
        point_check:
          description: a view point inside geometry or on a surface stops the run (error), is reported (warn), or is not looked for (off); a bare off reads as false in YAML and means off too
          enum: [error, warn, "off", false]
          default: error
        up:
          description: up direction of the views (default [0, 0, 1])
          $ref: "#/$defs/vec3"
        directions:
          description: view directions, as [dx, dy, dz] (named d0, d1, ...) or {name, direction}
          type: array
          minItems: 1
          items:
            oneOf:
              - $ref: "#/$defs/vec3"
              - type: object
                additionalProperties: false
                required: [name, direction]
                properties:
                  name:
                    description: direction name (the glare tables' direction column)
                    $ref: "#/$defs/name"
                  direction:
                    description: view direction [dx, dy, dz]
                    $ref: "#/$defs/vec3"
  window_groups:
    description: windows whose blinds are operated together (LM-83)
    type: array
    default: []
    items:
      type: object
      additionalProperties: false
      required: [name]
      anyOf:
        - required: [modifiers]
        - required: [apertures]
      properties:
        name:
          description: >
            window group name (blinds are operated per group; grids/<grid>.h5 names the rows of
            blinds_closed with it)
          $ref: "#/$defs/name"
        modifiers:
          description: glazing material names of this group's windows
          type: array
          items: {type: string}
          minItems: 1
        apertures:
          description: >
            openings without glass, each a plane polygon [[x, y, z], ...] [m] across the
            opening: invisible while the blinds are open, the group's shade when they close
          type: array
          minItems: 1
          items:
            type: array
            items: {$ref: "#/$defs/vec3"}
            minItems: 3
        shade_transmittance:
          description: >
            diffuse transmittance of this group's closed shade (LM-83 default 5 %); each group's
            glazing becomes its own shade when its blinds close (the group's one state beyond
            open, named closed, unless states is given)
          type: number
          minimum: 0
          maximum: 1
          default: 0.05
        states:
          description: >
            the group's shade states beyond open, from the most open to the most closed, each a
            diffusing shade over the group's glazing (its transmittance and reflectance) or the
            group's glazing made of another material of the scene files (a BSDF or BRTDfunc
            shade, a fritted or tinted pane, an electrochromic tint; engine embree); every state
            is one more sampled component of the light through this group (replaces
            shade_transmittance)
          type: array
          minItems: 1
          items:
            type: object
            additionalProperties: false
            required: [name]
            oneOf:
              - required: [transmittance]
              - required: [material]
            properties:
              name:
                description: state name (blinds/<group>.csv and a schedule name it); not open
                $ref: "#/$defs/name"
              transmittance:
                description: diffuse transmittance of the shade in this state
                type: number
                minimum: 0
                maximum: 1
              reflectance:
                description: diffuse reflectance of the shade in this state (with transmittance)
                type: number
                minimum: 0
                maximum: 1
              material:
                description: >
                  a material defined in the scene files that the group's glazing surfaces take
                  in this state (instead of transmittance)
                type: string
        rule:
          description: >
            the group's state in each hour: lm83 (the LM-83 rule: the last state when more than
            2 % of a grid's points get 1000 lx of beam sunlight through the group, per grid),
            schedule (the schedule file's state names), glare (the most open state in which
            every view direction that sees the group has DGP at most glare_limit, from the
            views' glare in each state with the other groups open; the last state when none
            is), open, or closed (the last state always)
          type: string
          enum: [lm83, schedule, glare, open, closed]
          default: lm83
        glare_limit:
          description: >
            the glare rule's DGP limit (rule glare only; 0.40 when not given): a state is kept
            when no view direction that sees the group has DGP above it
          type: number
          exclusiveMinimum: 0
          maximum: 1
        schedule:
          description: >
            rule schedule: a CSV file with a header and a column state holding a state name (open
            or one of states) in each of the 8760 hours of the year, in weather-file order (an
            EnergyPlus or building-controls export)
          type: string
  accuracy:
    description: sampling accuracy, a preset and overrides of its values
    type: object
    additionalProperties: false
    default: {}
    properties:
      preset:
        description: >
          accuracy preset (rtvcore/settings/presets.py: quick, default, high); every other accuracy key
          overrides one of its values
        type: string
        enum: [quick, default, high]
        default: default
      threshold:
        description: wavelet refinement threshold, a factor on the mean detail coefficient (sky and sun samplers)
        type: number
        exclusiveMinimum: 0
        maximum: 10
      levels:
        description: sky lightfield levels above the start resolution
        type: integer
        minimum: 1
        maximum: 12
      start_resolution:
        description: sky lightfield start resolution (cells across the Shirley-Chiu square's height)
        type: integer
        minimum: 2
        maximum: 256
      bounces:
        description: diffuse bounces of a path (as Radiance's -ab)
        type: integer
        minimum: 0
        maximum: 16
      sensor_samples:
        description: paths per grid point for the sky coefficients
        type: integer
        minimum: 1
        maximum: 1000000
      ray_samples:
        description: paths per sky lightfield direction
        type: integer
        minimum: 1
        maximum: 4096
      sun_start:
        description: sun lightfield start resolution (the specular view part)
        type: integer
        minimum: 2
        maximum: 256
      sun_levels:
        description: sun lightfield levels above its start resolution
        type: integer
        minimum: 1
        maximum: 12
      sun_ray_samples:
        description: paths per sun lightfield direction (the specular view part)
        type: integer
        minimum: 1
        maximum: 4096
      view_sun_spacing:
        description: cell size [deg] of the representative suns of the view lightfields and glare
        type: number
        minimum: 0.5
        maximum: 30
      sky_budget:
        description: largest share of a level's cells the sky sampler refines
        type: number
        exclusiveMinimum: 0
        maximum: 1
      scatter_resolution:
        description: >
          height of the uniform grid of directions for the sun scattered after a diffuse or
          rough bounce (width twice that)
        type: integer
        minimum: 2
        maximum: 512
      scatter_samples:
        description: paths per direction of the scattered-sun grid
        type: integer
        minimum: 1
        maximum: 4096
      grid_sun_samples:
        description: paths per grid point for the reflected and scattered sun, per representative sun
        type: integer
        minimum: 1
        maximum: 1000000
      sky_portals:
        description: >
          Embree engine: next-event estimates of the sky through the glazing at the sensor and
          every diffuse reflection (lower noise in side-lit rooms; the Radiance engine ignores
          it): true, false, or auto (illuminance grids try both on a few points of each job; with
          portals they take an eighth of accuracy.sensor_samples, at most as noisy as all of them
          without, else all of them without; lightfields only with true)
        enum: [auto, true, false]
      seed:
        description: random seed of every sampler (same seed, same result)
        type: integer
        minimum: 0
  chunks:
    description: how the work is split into jobs
    type: object
    additionalProperties: false
    default: {}
    properties:
      points:
        description: >
          grid points per grid job, at least (a grid of more than points x grid_jobs points
          gets grid_jobs jobs of more points each)
        type: integer
        minimum: 1
        default: 64
      grid_jobs:
        description: >
          most jobs per illuminance grid: a large grid's jobs take more points rather than
          multiply (each job has a fixed start-up cost, about 2-3 s of one core, and more points
          per job share more shadow rays); raise it for a cluster
        type: integer
        minimum: 1
        default: 16
      sun_jobs:
        description: >
          sun-lightfield jobs per view point, or auto: one per point unless there are fewer view
          points than workers (the cores of a local run, the jobs of a cluster profile), then
          enough to keep them busy (at most 8); each sun job repeats the work a point's suns
          share, so one job per point costs least. The view suns (known once the sky is built)
          are split evenly among them, so planning the workflow reads no weather
        oneOf:
          - {type: integer, minimum: 1}
          - {const: auto}
        default: auto
      lightfield_points:
        description: >
          lightfield-grid points per job (each job samples and integrates these points; its sun
          jobs split the view suns into chunks.lightfield_sun_jobs shares)
        type: integer
        minimum: 1
        default: 16
      lightfield_sun_jobs:
        description: >
          sun-lightfield jobs per lightfield-grid point chunk, or auto: one per chunk unless
          there are fewer point chunks (of all lightfield grids) than workers, then enough to
          keep them busy (at most 8); the view suns split evenly among them
        oneOf:
          - {type: integer, minimum: 1}
          - {const: auto}
        default: auto
  outputs:
    description: pictures and glare thresholds
    type: object
    additionalProperties: false
    default: {}
    properties:
      images:
        description: hours to picture as fisheye HDR and false-colour PNG per view
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [view, month, day, hour]
          properties:
            view:
              description: a view point's name (every direction of it is pictured)
              type: string
            month:
              description: month of the picture
              type: integer
              minimum: 1
              maximum: 12
            day:
              description: day of the month
              type: integer
              minimum: 1
              maximum: 31
            hour:
              description: hour ending, standard time
              type: number
              minimum: 0
              maximum: 24
            angle:
              description: angular fisheye field of view [deg]; 360 shows the whole sphere
              type: number
              enum: [180, 360]
              default: 180
      image_size:
        description: >
          pixels per side of the fisheye images; each pixel's own ray is traced (about 3 s per
          400 x 400 picture of the default office with the default image_samples on one core)
        type: integer
        minimum: 16
        maximum: 4096
        default: 400
      image_samples:
        description: >
          paths per pixel of the fisheye images (the light matte surfaces scatter is also
          averaged over neighbouring pixels of the same surface)
        type: integer
        minimum: 1
        maximum: 4096
        default: 8
      image_range:
        description: >
          [low, high] luminance [cd/m2] of the false-colour log scale shared by every PNG of
          the study; brighter pixels (the sun) are drawn white, darker ones black
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [10, 100000]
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
        description: DGP limits counted per view direction in glare_summary.csv (hours and percent above)
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        default: [0.35, 0.40, 0.45]
      sunlight_exposure:
        description: >
          EN 17037 exposure to sunlight (sunlight_exposure.csv): hours of possible direct sun on
          one date at the reference point of each window of every window group (the middle of
          its width, 1.2 m above the floor and 0.3 m above its sill, on the glazing's inner face),
          counted while the sun is above min_altitude and seen through the window past every
          obstruction and the window's own reveals; 1.5 / 3 / 4 h for minimum / medium / high
        type: object
        additionalProperties: false
        required: [date, min_altitude]
        properties:
          date:
            description: the day assessed, MM-DD, from 02-01 to 03-21 (EN 17037's range)
            type: string
            pattern: "^[0-9]{2}-[0-9]{2}$"
          min_altitude:
            description: >
              the minimum solar altitude [deg] the sun counts from: EN 17037 gives it by the
              site's latitude (its national annex may set another); no default, as it depends
              on the site
            type: number
            minimum: 0
            maximum: 60
          floor_z:
            description: the floor level the reference points' 1.2 m are measured from [m]
            type: number
            default: 0.0
