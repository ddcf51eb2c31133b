# Annual Perez sky, sun positions and representative suns.


rule sky:
    input:
        cfg=f"{CFG}/sky.json",
        weather=STUDY_CONFIG["weather"]["file"],
    output:
        f"{OUT}/sky.h5",
    log:
        f"{OUT}/logs/sky.log",
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "rtv sky --config {input.cfg} -o {output} > {log} 2>&1"
