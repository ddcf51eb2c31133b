# The hand-off: summary.csv, glare_summary.csv, study.h5, plots.

GRIDS = ILLUMINANCE_GRIDS


rule report:
    input:
        cfg=f"{CFG}/report.json",
        # the whole config, stored in study.h5 as provenance: any config change reruns the report
        study=f"{OUT}/study.json",
        summaries=expand(f"{OUT}/grids/{{grid}}.json", grid=GRIDS),
        h5=expand(f"{OUT}/grids/{{grid}}.h5", grid=GRIDS),
        csv=expand(f"{OUT}/grids/{{grid}}.csv", grid=GRIDS),
        glare=expand(f"{OUT}/glare/{{view}}.csv", view=VIEWS),
        # hashed into study.h5
        files=STUDY_CONFIG["scene"]["files"] + [STUDY_CONFIG["weather"]["file"]],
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
    params:
        out_dir=lambda wc, output: os.path.dirname(output.summary),
    shell:
        "rtv report --config {input.cfg} --study-json {input.study} --out-dir {params.out_dir} "
        "--grid-summaries {input.summaries} --grid-h5 {input.h5} --grid-csv {input.csv} "
        "--glare {input.glare} > {log} 2>&1"
