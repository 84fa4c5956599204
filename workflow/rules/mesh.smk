# Mesh stages: import (sha256, units, canonical mesh) -> repair (watertight) -> decimate.


rule import_object:
    input:
        manifest=config["manifest"],
        mesh=object_source,
    output:
        directory("results/objects/{object}/import.zarr"),
    params:
        version=GF_VERSION,
    log:
        "results/logs/import_object/{object}.log",
    benchmark:
        "results/benchmarks/import_object/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "graspfactory stage import --manifest {input.manifest:q} --object {wildcards.object} --out {output:q} > {log:q} 2>&1"


rule repair:
    input:
        "results/objects/{object}/import.zarr",
    output:
        directory("results/objects/{object}/repair.zarr"),
    params:
        p=section_json("repair"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/repair/{object}.log",
    benchmark:
        "results/benchmarks/repair/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "graspfactory stage repair --mesh {input:q} --object {wildcards.object} --out {output:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


rule decimate:
    input:
        "results/objects/{object}/repair.zarr",
    output:
        directory("results/objects/{object}/decimate.zarr"),
    params:
        p=section_json("decimate"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/decimate/{object}.log",
    benchmark:
        "results/benchmarks/decimate/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "graspfactory stage decimate --mesh {input:q} --object {wildcards.object} --out {output:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"
