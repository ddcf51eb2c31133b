# LM-83 grids: hourly illuminance parts per point chunk, then whole-grid metrics.

from rtvcore.job_plan import grid_chunks, grid_sizes

# points per grid from the config alone (geometry, no weather): the chunk count
GRID_SIZES = grid_sizes(SETTINGS.grids)
ILLUMINANCE_GRIDS = [g.name for g in SETTINGS.grids if g.mode == "illuminance"]
GRID_CHUNKS = {g: len(grid_chunks(GRID_SIZES[g], SETTINGS.chunks.points, SETTINGS.chunks.grid_jobs))
               for g in ILLUMINANCE_GRIDS}


rule grid_chunk:
    input:
        rad=RADIANCE_FILES,
        cfg=f"{CFG}/grid_chunk.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
    output:
        f"{OUT}/work/grid/{{grid}}/chunk_{{chunk}}.h5",
    log:
        f"{OUT}/logs/grid_{{grid}}_{{chunk}}.log",
    benchmark:
        f"{OUT}/benchmarks/grid_chunk_{{grid}}_{{chunk}}.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    shell:
        "rtv grid-chunk --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} --grid {wildcards.grid} --chunk {wildcards.chunk} -o {output} > {log} 2>&1"


rule grid_report:
    input:
        cfg=f"{CFG}/grid_report.json",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/work/points/grid_{{grid}}.h5",
        chunks=lambda wc: [f"{OUT}/work/grid/{wc.grid}/chunk_{k}.h5" for k in range(GRID_CHUNKS[wc.grid])],
        schedules=SHADE_SCHEDULES,
        glare_states=GLARE_STATES,
    output:
        csv=f"{OUT}/grids/{{grid}}.csv",
        h5=f"{OUT}/grids/{{grid}}.h5",
        summary=f"{OUT}/grids/{{grid}}.json",
    log:
        f"{OUT}/logs/grid_report_{{grid}}.log",
    benchmark:
        f"{OUT}/benchmarks/grid_report_{{grid}}.tsv"
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "rtv grid-report --config {input.cfg} --sky {input.sky} --points {input.points} "
        "--grid {wildcards.grid} -o {output.csv} --h5 {output.h5} --summary {output.summary} "
        "{GLARE_STATES_ARG} {input.chunks} > {log} 2>&1"
