# The hand-off: summary.csv, glare_summary.csv, study.h5, plots.

GRIDS = [g["name"] for g in STUDY_CONFIG["grids"]]


rule report:
    input:
        cfg=f"{OUT}/study.json",
        summaries=expand(f"{OUT}/grids/{{grid}}.json", grid=GRIDS),
        h5=expand(f"{OUT}/grids/{{grid}}.h5", grid=GRIDS),
        glare=expand(f"{OUT}/glare/{{view}}.csv", view=VIEWS),
    output:
        summary=f"{OUT}/summary.csv",
        glare=f"{OUT}/glare_summary.csv",
        study=f"{OUT}/study.h5",
        plots=report(
            expand(f"{OUT}/plots/grid_{{grid}}.png", grid=GRIDS)
            + expand(f"{OUT}/plots/dgp_{{view}}.png", view=VIEWS),
            category="Results",
        ),
    log:
        f"{OUT}/logs/report.log",
    shell:
        "rtv report --config {input.cfg} --out-dir {OUT} --grid-summaries {input.summaries} "
        "--grid-h5 {input.h5} --glare {input.glare} > {log} 2>&1"
