# Hand-off files (issue 18): compliance.csv, blinds/<group>.csv, the honeybee results folder,
# and the report's HTML tables and image gallery (snakemake --report).
GROUPS = [g["name"] for g in STUDY_CONFIG.get("window_groups", [])]
IMAGE_VIEWS = sorted({i["view"] for i in STUDY_CONFIG["outputs"]["images"]})


rule handoff:
    input:
        cfg=f"{CFG}/handoff.json",
        sky=f"{OUT}/sky.h5",
        weather=STUDY_CONFIG["weather"]["file"],
        chunks=[f"{OUT}/work/grid/{g}/chunk_{k}.h5" for g in GRID_CHUNKS for k in range(GRID_CHUNKS[g])],
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/points.h5",
        glare=expand(f"{OUT}/glare/{{view}}.csv", view=VIEWS),
        schedules=SHADE_SCHEDULES,
        glare_states=GLARE_STATES,
    output:
        compliance=f"{OUT}/compliance.csv",
        blinds=expand(f"{OUT}/blinds/{{group}}.csv", group=GROUPS),
    log:
        f"{OUT}/logs/handoff.log",
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "rtv handoff --config {input.cfg} --sky {input.sky} --out-dir {OUT} --scene {input.scene} "
        "--points {input.points} --glare {input.glare} {GLARE_STATES_ARG} -- {input.chunks} "
        "> {log} 2>&1"


# EN 17037 exposure to sunlight (outputs.sunlight_exposure): the windows' sun hours on one day
rule sunlight_exposure:
    input:
        cfg=f"{CFG}/sunlight_exposure.json",
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/points.h5",
        weather=SETTINGS.weather_file,
    output:
        f"{OUT}/sunlight_exposure.csv",
    log:
        f"{OUT}/logs/sunlight_exposure.log",
    shell:
        "rtv sunlight --config {input.cfg} --scene {input.scene} --points {input.points} "
        "-o {output} > {log} 2>&1"


# its own job: the report waits for compliance.csv only
rule honeybee:
    input:
        cfg=f"{CFG}/honeybee.json",
        sky=f"{OUT}/sky.h5",
        chunks=[f"{OUT}/work/grid/{g}/chunk_{k}.h5" for g in GRID_CHUNKS for k in range(GRID_CHUNKS[g])],
        schedules=SHADE_SCHEDULES,
        glare_states=GLARE_STATES,
    output:
        honeybee=directory(f"{OUT}/honeybee"),
    log:
        f"{OUT}/logs/honeybee.log",
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "rtv honeybee --config {input.cfg} --sky {input.sky} --out-dir {OUT} {GLARE_STATES_ARG} "
        "-- {input.chunks} > {log} 2>&1"


rule report_tables:
    input:
        summary=f"{OUT}/summary.csv",
        compliance=f"{OUT}/compliance.csv",
        glare=f"{OUT}/glare_summary.csv",
    output:
        summary=report(f"{OUT}/report/summary.html", category="Tables", caption="../report/summary.rst"),
        compliance=report(f"{OUT}/report/compliance.html", category="Tables",
                          caption="../report/compliance.rst"),
        glare=report(f"{OUT}/report/glare_summary.html", category="Tables",
                     caption="../report/glare_summary.rst"),
    run:
        from rtvcore.outputs.report import report_tables

        report_tables(input, output)


# the study's own page: tables, maps, plots, fisheyes and each lightfield grid's points
rule study_page:
    input:
        summary=f"{OUT}/summary.csv",
        compliance=f"{OUT}/compliance.csv",
        glare=f"{OUT}/glare_summary.csv",
        plan=f"{OUT}/plots/plan.png",
        grid_plots=expand(f"{OUT}/plots/grid_{{grid}}.png", grid=GRIDS),
        dgp_plots=expand(f"{OUT}/plots/dgp_{{view}}.png", view=VIEWS),
        glare_grids=[f"{OUT}/glare_grid_summary.csv"] if GLARE_GRIDS else [],
        glare_grid_plots=expand(f"{OUT}/plots/glare_grid_{{grid}}.png", grid=GLARE_GRIDS),
        glare_grid_h5=expand(f"{OUT}/glare_grids/{{grid}}.h5", grid=GLARE_GRIDS),
        images=f"{OUT}/report/images",
    output:
        f"{OUT}/report/index.html",
    params:
        thresholds=STUDY_CONFIG["outputs"]["dgp_thresholds"],
    run:
        from rtvcore.h5store import write_text_atomic
        from rtvcore.outputs.study_page import study_page

        write_text_atomic(output[0], study_page(
            OUT, os.path.join(workflow.basedir, "workflow", "report"), STUDY, params.thresholds,
            input.grid_plots, input.dgp_plots, input.glare_grid_plots, input.glare_grid_h5))


rule report_images:
    input:
        done=expand(f"{OUT}/images/{{view}}.done", view=IMAGE_VIEWS),
    output:
        report(directory(f"{OUT}/report/images"), patterns=["{name}.png"], category="Images",
               caption="../report/images.rst"),
    run:
        from rtvcore.outputs.report import report_images

        report_images(input.done, output[0])
