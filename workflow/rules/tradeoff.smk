# The speed/accuracy study (issue 8): `snakemake --workflow-profile profiles/local tradeoff`.
# Writes results/<study>/tradeoff/: test hours, every setting and reference per view point,
# grid runs, error tables, Pareto plot (rtvcore/tradeoff/).
from rtvcore.tradeoff.settings import COMPARISON_METHODS, TRADEOFF_SETTINGS, grid_runs, render_keys

TRADEOFF = f"{OUT}/tradeoff"
TRADEOFF_METHODS = (list(TRADEOFF_SETTINGS) + list(COMPARISON_METHODS)
                    + [f"dense_{k}" for k in render_keys(SETTINGS)])
TRADEOFF_GRID_RUNS = list(grid_runs(SETTINGS))


wildcard_constraints:
    method=r"[A-Za-z0-9_.]+",
    run=r"[A-Za-z0-9_.]+",


rule tradeoff_hours:
    input:
        cfg=f"{OUT}/study.json",
        scene=f"{OUT}/scene.h5",
        sky=f"{OUT}/sky.h5",
        points=f"{OUT}/points.h5",
    output:
        f"{TRADEOFF}/hours.csv",
    log:
        f"{OUT}/logs/tradeoff_hours.log",
    shell:
        "rtv tradeoff hours --config {input.cfg} --scene {input.scene} --sky {input.sky} "
        "--points {input.points} -o {output} > {log} 2>&1"


rule tradeoff_method:
    input:
        cfg=f"{OUT}/study.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/points.h5",
        hours=f"{TRADEOFF}/hours.csv",
        adaptive=lambda wc: [f"{TRADEOFF}/methods/default/{wc.view}.json"] if wc.method == "low" else [],
    output:
        rows=f"{TRADEOFF}/methods/{{method}}/{{view}}.csv",
        costs=f"{TRADEOFF}/methods/{{method}}/{{view}}.json",
    wildcard_constraints:
        method="|".join(m.replace(".", r"\.") for m in TRADEOFF_METHODS),
    log:
        f"{OUT}/logs/tradeoff_{{method}}_{{view}}.log",
    resources:
        mem_mb=6000,
        runtime=60,
    params:
        adaptive=lambda wc, input: f"--adaptive-costs {input.adaptive[0]}" if input.adaptive else "",
    shell:
        "rtv tradeoff method --config {input.cfg} --scene {input.scene} --points {input.points} "
        "--hours {input.hours} --method {wildcards.method} --view {wildcards.view} {params.adaptive} "
        "-o {output.rows} --costs {output.costs} > {log} 2>&1"


rule tradeoff_radiance:
    input:
        rad=list(SETTINGS.scene.files),
        cfg=f"{OUT}/study.json",
        points=f"{OUT}/points.h5",
        hours=f"{TRADEOFF}/hours.csv",
    output:
        rows=f"{TRADEOFF}/methods/radiance/{{view}}.csv",
        costs=f"{TRADEOFF}/methods/radiance/{{view}}.json",
    log:
        f"{OUT}/logs/tradeoff_radiance_{{view}}.log",
    resources:
        mem_mb=2000,
        runtime=120,
    shell:
        "rtv tradeoff radiance --config {input.cfg} --points {input.points} --hours {input.hours} "
        "--view {wildcards.view} -o {output.rows} --costs {output.costs} > {log} 2>&1"


rule tradeoff_grid:
    input:
        cfg=f"{OUT}/study.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/points.h5",
    output:
        f"{TRADEOFF}/grid/{{run}}.h5",
    log:
        f"{OUT}/logs/tradeoff_grid_{{run}}.log",
    resources:
        mem_mb=6000,
        runtime=60,
    shell:
        "rtv tradeoff grid --config {input.cfg} --scene {input.scene} --points {input.points} "
        "--run {wildcards.run} -o {output} > {log} 2>&1"


rule tradeoff:
    input:
        cfg=f"{OUT}/study.json",
        hours=f"{TRADEOFF}/hours.csv",
        methods=expand(f"{TRADEOFF}/methods/{{method}}/{{view}}.csv",
                       method=TRADEOFF_METHODS + ["radiance"], view=VIEWS),
        grids=expand(f"{TRADEOFF}/grid/{{run}}.h5", run=TRADEOFF_GRID_RUNS),
    output:
        md=f"{TRADEOFF}/tradeoff.md",
        errors=f"{TRADEOFF}/errors.csv",
        plot=report(f"{TRADEOFF}/pareto.png", category="Speed / accuracy"),
    log:
        f"{OUT}/logs/tradeoff_report.log",
    params:
        folder=lambda wc, output: os.path.dirname(output.md),
    shell:
        "rtv tradeoff report --config {input.cfg} --folder {params.folder} --out-dir {params.folder} > {log} 2>&1"
