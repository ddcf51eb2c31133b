# View lightfields: the sky per view point, suns per (view point, sun job); annual glare per view.
# The view suns are known only once the sky is built (weather, schedule, spacing), so they are
# split evenly into a number of jobs per view fixed at planning (chunks.sun_jobs, auto: only to
# keep the workers busy): planning reads no weather. The count is in the sun files' names
# (suns_<k>of<n>.h5), so files of another split are never merged. With one sun job per view
# (the usual case) the sky and its suns are one job (rules sample_view, sample_view_shade).
# A view with window groups whose shades close in some hours also samples one shade field per
# (group, state): that group in that state, the others open (rtvcore.shading.view_fields), in
# work/lightfields/<view>/shade_<group>.<state>/; view_glare combines them hour by hour.
from rtvcore.engine import views_take_shade_states
from rtvcore.job_plan import grid_at, sun_jobs, sun_jobs_text
from rtvcore.shading import field_name, view_fields

VIEWS = [v.name for v in SETTINGS.views]
_HAS_GRID = any(g.mode == "illuminance" for g in SETTINGS.grids)
SHADE_FIELDS = ([field_name(SETTINGS.shading, f) for f in view_fields(SETTINGS.shading, _HAS_GRID)]
                if views_take_shade_states(SETTINGS.engine) else [])
SUN_CHUNKS = sun_jobs(SETTINGS.chunks.sun_jobs, len(VIEWS) * (1 + len(SHADE_FIELDS)), WORKERS)
# the grid whose LM-83 blinds rule labels a view's glare hours
VIEW_GRID = {v.name: grid_at(SETTINGS.grids, v.position) for v in SETTINGS.views}

wildcard_constraints:
    view=r"[^/]+",


def view_lightfields(wc):
    """A view's sky lightfield and its SUN_CHUNKS sun lightfields, open and per shade field."""
    dirs = [f"{OUT}/work/lightfields/{wc.view}"] + [f"{OUT}/work/lightfields/{wc.view}/shade_{f}"
                                                    for f in SHADE_FIELDS]
    return [p for d in dirs for p in
            [f"{d}/sky.h5"] + [f"{d}/suns_{k}of{SUN_CHUNKS}.h5" for k in range(SUN_CHUNKS)]]


if SUN_CHUNKS == 1:
    # one sun job per lightfield: the sky and all its suns in one job (one start-up, scene read
    # and engine), the same two files; a sky change then samples the sky lightfield again too

    rule sample_view:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_sky.json",
            suns_cfg=f"{CFG}/sample_view_suns.json",
            scene=f"{OUT}/scene.h5",
            sky=f"{OUT}/sky.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
        output:
            sky=f"{OUT}/work/lightfields/{{view}}/sky.h5",
            suns=f"{OUT}/work/lightfields/{{view}}/suns_0of1.h5",
        log:
            f"{OUT}/logs/sample_{{view}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_{{view}}.tsv"
        resources:
            mem_mb=4000,
            runtime=150,
        shell:
            "rtv sample --config {input.cfg} --suns-config {input.suns_cfg} --scene {input.scene} "
            "--sky {input.sky} --points {input.points} --view {wildcards.view} -o {output.sky} "
            "--suns-output {output.suns} > {log} 2>&1"

    rule sample_view_shade:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_shade_sky.json",
            suns_cfg=f"{CFG}/sample_view_shade_suns.json",
            scene=f"{OUT}/scene.h5",
            sky=f"{OUT}/sky.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
        output:
            sky=f"{OUT}/work/lightfields/{{view}}/shade_{{field}}/sky.h5",
            suns=f"{OUT}/work/lightfields/{{view}}/shade_{{field}}/suns_0of1.h5",
        log:
            f"{OUT}/logs/sample_{{view}}_shade_{{field}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_{{view}}_shade_{{field}}.tsv"
        resources:
            mem_mb=4000,
            runtime=150,
        shell:
            "rtv sample --config {input.cfg} --suns-config {input.suns_cfg} --scene {input.scene} "
            "--sky {input.sky} --points {input.points} --view {wildcards.view} "
            "--shade-field {wildcards.field} -o {output.sky} --suns-output {output.suns} "
            "> {log} 2>&1"

else:
    rule sample_view_sky:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_sky.json",
            scene=f"{OUT}/scene.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
        output:
            f"{OUT}/work/lightfields/{{view}}/sky.h5",
        log:
            f"{OUT}/logs/sample_sky_{{view}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_sky_{{view}}.tsv"
        resources:
            mem_mb=4000,
            runtime=60,
        shell:
            "rtv sample --config {input.cfg} --scene {input.scene} --points {input.points} "
            "--view {wildcards.view} -o {output} > {log} 2>&1"


    rule sample_view_suns:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_suns.json",
            scene=f"{OUT}/scene.h5",
            sky=f"{OUT}/sky.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
            skylf=f"{OUT}/work/lightfields/{{view}}/sky.h5",
        output:
            f"{OUT}/work/lightfields/{{view}}/suns_{{chunk}}of{{nchunks}}.h5",
        wildcard_constraints:
            nchunks=r"\d+",
        log:
            f"{OUT}/logs/sample_suns_{{view}}_{{chunk}}of{{nchunks}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_suns_{{view}}_{{chunk}}of{{nchunks}}.tsv"
        resources:
            mem_mb=4000,
            runtime=120,
        shell:
            "rtv sample --config {input.cfg} --scene {input.scene} --sky {input.sky} "
            "--points {input.points} --view {wildcards.view} --sky-lightfield {input.skylf} "
            "--sun-chunk {wildcards.chunk} --sun-chunks {wildcards.nchunks} -o {output} > {log} 2>&1"


    rule sample_view_shade_sky:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_shade_sky.json",
            scene=f"{OUT}/scene.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
        output:
            f"{OUT}/work/lightfields/{{view}}/shade_{{field}}/sky.h5",
        log:
            f"{OUT}/logs/sample_sky_{{view}}_shade_{{field}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_sky_{{view}}_shade_{{field}}.tsv"
        resources:
            mem_mb=4000,
            runtime=60,
        shell:
            "rtv sample --config {input.cfg} --scene {input.scene} --points {input.points} "
            "--view {wildcards.view} --shade-field {wildcards.field} -o {output} > {log} 2>&1"


    rule sample_view_shade_suns:
        input:
            rad=RADIANCE_FILES,
            cfg=f"{CFG}/sample_view_shade_suns.json",
            scene=f"{OUT}/scene.h5",
            sky=f"{OUT}/sky.h5",
            points=f"{OUT}/work/points/view_{{view}}.h5",
            skylf=f"{OUT}/work/lightfields/{{view}}/shade_{{field}}/sky.h5",
        output:
            f"{OUT}/work/lightfields/{{view}}/shade_{{field}}/suns_{{chunk}}of{{nchunks}}.h5",
        wildcard_constraints:
            nchunks=r"\d+",
        log:
            f"{OUT}/logs/sample_suns_{{view}}_shade_{{field}}_{{chunk}}of{{nchunks}}.log",
        benchmark:
            f"{OUT}/benchmarks/sample_view_suns_{{view}}_shade_{{field}}_{{chunk}}of{{nchunks}}.tsv"
        resources:
            mem_mb=4000,
            runtime=120,
        shell:
            "rtv sample --config {input.cfg} --scene {input.scene} --sky {input.sky} "
            "--points {input.points} --view {wildcards.view} --sky-lightfield {input.skylf} "
            "--shade-field {wildcards.field} --sun-chunk {wildcards.chunk} "
            "--sun-chunks {wildcards.nchunks} -o {output} > {log} 2>&1"


# the glare rule (window groups of rule glare): each view's DGP in each state of such a group,
# then the states of the study from every view's
rule view_field_glare:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/view_field_glare.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/view_{{view}}.h5",
        lfs=view_lightfields,
    output:
        f"{OUT}/work/glare_fields/{{view}}.h5",
    log:
        f"{OUT}/logs/view_field_glare_{{view}}.log",
    benchmark:
        f"{OUT}/benchmarks/view_field_glare_{{view}}.tsv"
    resources:
        mem_mb=6000,
        runtime=60,
    shell:
        "rtv view-field-glare --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} --view {wildcards.view} -o {output} {input.lfs} > {log} 2>&1"


rule glare_states:
    input:
        cfg=f"{CFG}/glare_states.json",
        fields=expand(f"{OUT}/work/glare_fields/{{view}}.h5", view=VIEWS),
    output:
        f"{OUT}/work/glare_states.h5",
    log:
        f"{OUT}/logs/glare_states.log",
    shell:
        "rtv glare-states --config {input.cfg} -o {output} {input.fields} > {log} 2>&1"


rule view_glare:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/view_glare.json",
        schedules=SHADE_SCHEDULES,
        glare_states=GLARE_STATES,
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/view_{{view}}.h5",
        lfs=view_lightfields,
        # the grid whose LM-83 blinds rule labels the glare hours (VIEW_GRID)
        blinds=lambda wc: [f"{OUT}/grids/{g}.h5" for g in [VIEW_GRID[wc.view]] if g],
    output:
        f"{OUT}/glare/{{view}}.csv",
    log:
        f"{OUT}/logs/view_glare_{{view}}.log",
    benchmark:
        f"{OUT}/benchmarks/view_glare_{{view}}.tsv"
    resources:
        mem_mb=6000,
        runtime=60,
    params:
        blinds=lambda wc, input: f"--blinds-grid {input.blinds[0]}" if input.blinds else "",
    shell:
        "rtv view-glare --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} --view {wildcards.view} -o {output} {input.lfs} "
        "{params.blinds} {GLARE_STATES_ARG} > {log} 2>&1"


rule images:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/images/{{view}}.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/view_{{view}}.h5",
        schedules=SHADE_SCHEDULES,
        glare_states=GLARE_STATES,
        # the grid whose shade states the pictures take (as view_glare's)
        blinds=lambda wc: [f"{OUT}/grids/{g}.h5" for g in [VIEW_GRID[wc.view]] if g],
    output:
        f"{OUT}/images/{{view}}.done",
    log:
        f"{OUT}/logs/images_{{view}}.log",
    params:
        out_dir=lambda wc, output: os.path.dirname(output[0]),
        blinds=lambda wc, input: f"--blinds-grid {input.blinds[0]}" if input.blinds else "",
    shell:
        "rtv images --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} --view {wildcards.view} --out-dir {params.out_dir} "
        "{params.blinds} {GLARE_STATES_ARG} > {log} 2>&1"
