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
        scene=f"{OUT}/scene.h5",
        compliance=f"{OUT}/compliance.csv",
    output:
        summary=f"{OUT}/summary.csv",
        glare=f"{OUT}/glare_summary.csv",
        study=f"{OUT}/study.h5",
        grid_plots=report(expand(f"{OUT}/plots/grid_{{grid}}.png", grid=GRIDS), category="Grids",
                          caption="../report/grid_plot.rst"),
        dgp_plots=report(expand(f"{OUT}/plots/dgp_{{view}}.png", view=VIEWS), category="Glare",
                         caption="../report/dgp_plot.rst"),
    log:
        f"{OUT}/logs/report.log",
    params:
        out_dir=lambda wc, output: os.path.dirname(output.summary),
    shell:
        "rtv report --config {input.cfg} --study-json {input.study} --out-dir {params.out_dir} "
        "--grid-summaries {input.summaries} --grid-h5 {input.h5} --grid-csv {input.csv} "
        "--glare {input.glare} --scene {input.scene} --compliance {input.compliance} > {log} 2>&1"
