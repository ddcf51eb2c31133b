# Scene compilation, analysis points and the plan picture.


rule scene:
    input:
        cfg=f"{CFG}/scene.json",
        files=STUDY_CONFIG["scene"]["files"] + [m["file"] for m in STUDY_CONFIG["scene"]["meshes"]],
    output:
        f"{OUT}/scene.h5",
    log:
        f"{OUT}/logs/scene.log",
    resources:
        mem_mb=2000,
        runtime=30,
    shell:
        "rtv scene compile --config {input.cfg} -o {output} > {log} 2>&1"


# all grids and views: points.h5 and the .pts files for users, the plan picture
rule points:
    input:
        cfg=f"{CFG}/points.json",
        scene=f"{OUT}/scene.h5",
        pts=[g["pts"] for g in STUDY_CONFIG["grids"] if "pts" in g],
    output:
        h5=f"{OUT}/points.h5",
        pts=[f"{OUT}/points/{g['name']}.pts" for g in STUDY_CONFIG["grids"]],
    log:
        f"{OUT}/logs/points.log",
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "rtv points {input.cfg} --scene {input.scene} -o {output.h5} --pts-dir {OUT}/points > {log} 2>&1"


# one grid's points, the input of its chunks: another grid or a view changes nothing here
rule grid_points:
    input:
        cfg=f"{CFG}/grid_points/{{grid}}.json",
        scene=f"{OUT}/scene.h5",
        pts=lambda wc: [g["pts"] for g in STUDY_CONFIG["grids"] if g["name"] == wc.grid and "pts" in g],
    output:
        f"{OUT}/work/points/grid_{{grid}}.h5",
    log:
        f"{OUT}/logs/points_grid_{{grid}}.log",
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "rtv points {input.cfg} --scene {input.scene} -o {output} > {log} 2>&1"


# one view point, the input of its lightfields and glare
rule view_point:
    input:
        cfg=f"{CFG}/view_point/{{view}}.json",
        scene=f"{OUT}/scene.h5",
    output:
        f"{OUT}/work/points/view_{{view}}.h5",
    log:
        f"{OUT}/logs/points_view_{{view}}.log",
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "rtv points {input.cfg} --scene {input.scene} -o {output} > {log} 2>&1"


rule plan:
    input:
        scene=f"{OUT}/scene.h5",
        points=f"{OUT}/points.h5",
    output:
        report(f"{OUT}/plots/plan.png", category="Scene", caption="../report/plan.rst"),
    log:
        f"{OUT}/logs/plan.log",
    shell:
        "rtv scene plan {input.scene} {input.points} -o {output} --title 'study {STUDY}' > {log} 2>&1"
