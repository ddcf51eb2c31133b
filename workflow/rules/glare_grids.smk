# Lightfield grids (mode: lightfield): annual glare at every point, several view directions.
# Per grid: sky lightfields per point chunk, sun lightfields per (point chunk, sun job), annual
# glare per point chunk, then the whole grid (glare_grids/<grid>.h5, .csv, .json, plot).
from rtvcore.job_plan import lightfield_grid_chunks

GLARE_GRIDS = [g.name for g in SETTINGS.grids if g.mode == "lightfield"]
GLARE_GRID_CHUNKS = {g: len(lightfield_grid_chunks(GRID_SIZES[g], SETTINGS.chunks.lightfield_points))
                     for g in GLARE_GRIDS}
GG = f"{OUT}/work/glare_grid"
GRID_SUN_CHUNKS = sun_jobs(SETTINGS.chunks.lightfield_sun_jobs, sum(GLARE_GRID_CHUNKS.values()),
                           WORKERS)
WORK_SPLIT = sun_jobs_text(len(VIEWS) * (1 + len(SHADE_FIELDS)), SUN_CHUNKS,
                           sum(GLARE_GRID_CHUNKS.values()), GRID_SUN_CHUNKS, WORKERS)


from rtvcore.job_plan import lightfield_grid_blinds

wildcard_constraints:
    grid=r"[^/]+",


# shades: operated: the grid's point chunks sample the views' shade fields too (SHADE_FIELDS)
# in {GG}/<grid>/shade_<field>/, and its glare takes the states of LF_BLINDS[grid]
LF_BLINDS = {g: lightfield_grid_blinds(SETTINGS.grids, g) for g in GLARE_GRIDS}
GRID_SHADE_FIELDS = {g: SHADE_FIELDS if LF_BLINDS[g] else [] for g in GLARE_GRIDS}


def glare_grid_lightfields(wc):
    dirs = [f"{GG}/{wc.grid}"] + [f"{GG}/{wc.grid}/shade_{f}" for f in GRID_SHADE_FIELDS[wc.grid]]
    return [p for d in dirs for p in
            [f"{d}/sky_{wc.chunk}.h5"] + [f"{d}/suns_{wc.chunk}_{k}of{GRID_SUN_CHUNKS}.h5"
                                          for k in range(GRID_SUN_CHUNKS)]]


rule glare_grid_sky:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/glare_grid_sky/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
    output:
        f"{GG}/{{grid}}/sky_{{chunk}}.h5",
    log:
        f"{OUT}/logs/glare_grid_sky_{{grid}}_{{chunk}}.log",
    benchmark:
        f"{OUT}/benchmarks/glare_grid_sky_{{grid}}_{{chunk}}.tsv"
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "rtv glare-grid sky --config {input.cfg} --scene {input.scene} --points {input.points} "
        "--grid {wildcards.grid} --chunk {wildcards.chunk} -o {output} > {log} 2>&1"


rule glare_grid_suns:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/glare_grid_suns/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        skylf=f"{GG}/{{grid}}/sky_{{chunk}}.h5",
    output:
        f"{GG}/{{grid}}/suns_{{chunk}}_{{sunjob}}of{{nsunjobs}}.h5",
    wildcard_constraints:
        sunjob=r"\d+",
        nsunjobs=r"\d+",
    log:
        f"{OUT}/logs/glare_grid_suns_{{grid}}_{{chunk}}_{{sunjob}}of{{nsunjobs}}.log",
    benchmark:
        f"{OUT}/benchmarks/glare_grid_suns_{{grid}}_{{chunk}}_{{sunjob}}of{{nsunjobs}}.tsv"
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "rtv glare-grid suns --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--sky-lightfield {input.skylf} --grid {wildcards.grid} --chunk {wildcards.chunk} "
        "--sun-job {wildcards.sunjob} --sun-jobs {wildcards.nsunjobs} -o {output} > {log} 2>&1"


rule glare_grid_shade_sky:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/glare_grid_shade_sky/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
    output:
        f"{GG}/{{grid}}/shade_{{field}}/sky_{{chunk}}.h5",
    log:
        f"{OUT}/logs/glare_grid_sky_{{grid}}_shade_{{field}}_{{chunk}}.log",
    benchmark:
        f"{OUT}/benchmarks/glare_grid_sky_{{grid}}_shade_{{field}}_{{chunk}}.tsv"
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "rtv glare-grid sky --config {input.cfg} --scene {input.scene} --points {input.points} "
        "--grid {wildcards.grid} --chunk {wildcards.chunk} --shade-field {wildcards.field} "
        "-o {output} > {log} 2>&1"


rule glare_grid_shade_suns:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/glare_grid_shade_suns/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        skylf=f"{GG}/{{grid}}/shade_{{field}}/sky_{{chunk}}.h5",
    output:
        f"{GG}/{{grid}}/shade_{{field}}/suns_{{chunk}}_{{sunjob}}of{{nsunjobs}}.h5",
    wildcard_constraints:
        sunjob=r"\d+",
        nsunjobs=r"\d+",
    log:
        f"{OUT}/logs/glare_grid_suns_{{grid}}_shade_{{field}}_{{chunk}}_{{sunjob}}of{{nsunjobs}}.log",
    benchmark:
        f"{OUT}/benchmarks/glare_grid_suns_{{grid}}_shade_{{field}}_{{chunk}}_{{sunjob}}of{{nsunjobs}}.tsv"
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "rtv glare-grid suns --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--sky-lightfield {input.skylf} --grid {wildcards.grid} --chunk {wildcards.chunk} "
        "--sun-job {wildcards.sunjob} --sun-jobs {wildcards.nsunjobs} "
        "--shade-field {wildcards.field} -o {output} > {log} 2>&1"


rule glare_grid_chunk:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/glare_grid/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
        lfs=glare_grid_lightfields,
        # shades: operated only: the states' grid, schedules and glare states
        schedules=lambda wc: SHADE_SCHEDULES if LF_BLINDS[wc.grid] else [],
        glare_states=lambda wc: GLARE_STATES if LF_BLINDS[wc.grid] else [],
        blinds=lambda wc: [f"{OUT}/grids/{LF_BLINDS[wc.grid]}.h5"] if LF_BLINDS[wc.grid] else [],
    params:
        blinds=lambda wc, input: (f"--blinds-grid {input.blinds[0]} {GLARE_STATES_ARG}"
                                  if input.blinds else ""),
    output:
        f"{GG}/{{grid}}/glare_{{chunk}}.h5",
    log:
        f"{OUT}/logs/glare_grid_{{grid}}_{{chunk}}.log",
    benchmark:
        f"{OUT}/benchmarks/glare_grid_chunk_{{grid}}_{{chunk}}.tsv"
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "rtv glare-grid glare --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} --grid {wildcards.grid} --chunk {wildcards.chunk} -o {output} "
        "{input.lfs} {params.blinds} > {log} 2>&1"


rule glare_grid_report:
    input:
        cfg=f"{CFG}/glare_grid_report/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
        chunks=lambda wc: [f"{GG}/{wc.grid}/glare_{k}.h5" for k in range(GLARE_GRID_CHUNKS[wc.grid])],
    output:
        h5=f"{OUT}/glare_grids/{{grid}}.h5",
        csv=f"{OUT}/glare_grids/{{grid}}.csv",
        summary=f"{OUT}/glare_grids/{{grid}}.json",
        plot=report(f"{OUT}/plots/glare_grid_{{grid}}.png", category="Glare grids",
                    caption="../report/glare_grid.rst"),
    log:
        f"{OUT}/logs/glare_grid_report_{{grid}}.log",
    resources:
        mem_mb=3000,
        runtime=20,
    shell:
        "rtv glare-grid report --config {input.cfg} --scene {input.scene} --points {input.points} "
        "--grid {wildcards.grid} "
        "--h5 {output.h5} -o {output.csv} --summary {output.summary} --plot {output.plot} "
        "{input.chunks} > {log} 2>&1"


rule glare_grid_summary:
    input:
        expand(f"{OUT}/glare_grids/{{grid}}.json", grid=GLARE_GRIDS),
    output:
        f"{OUT}/glare_grid_summary.csv",
    run:
        import pandas as pd
        from rtvcore.h5store import write_csv_atomic
        rows = [json.loads(open(p).read()) for p in input]
        write_csv_atomic(pd.DataFrame(rows), output[0])
