# Grasp stages, per gripper: sample -> collide -> cluster; and the run's report.


rule sample:
    input:
        repaired="results/objects/{object}/repair.zarr",
        decimated="results/objects/{object}/decimate.zarr",
        spec=gripper_spec,
    output:
        directory("results/grasps/{gripper}/{object}/candidates.zarr"),
    params:
        p=section_json("sample"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/sample/{gripper}/{object}.log",
    benchmark:
        "results/benchmarks/sample/{gripper}/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "graspfactory stage sample --repaired {input.repaired:q} --decimated {input.decimated:q} "
        "--gripper {input.spec:q} --object {wildcards.object} --out {output:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


rule collide:
    input:
        candidates="results/grasps/{gripper}/{object}/candidates.zarr",
        mesh="results/objects/{object}/repair.zarr",
        spec=gripper_spec,
    output:
        directory("results/grasps/{gripper}/{object}/collision_free.zarr"),
    params:
        p=section_json("collide"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/collide/{gripper}/{object}.log",
    benchmark:
        "results/benchmarks/collide/{gripper}/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=2000,
        runtime=15,
    shell:
        "graspfactory stage collide --candidates {input.candidates:q} --mesh {input.mesh:q} "
        "--gripper {input.spec:q} --object {wildcards.object} --out {output:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


rule cluster:
    input:
        grasps="results/grasps/{gripper}/{object}/collision_free.zarr",
        spec=gripper_spec,
    output:
        directory("results/grasps/{gripper}/{object}/clusters.zarr"),
    params:
        p=section_json("cluster"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/cluster/{gripper}/{object}.log",
    benchmark:
        "results/benchmarks/cluster/{gripper}/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=15,
    shell:
        "graspfactory stage cluster --grasps {input.grasps:q} --gripper {input.spec:q} "
        "--object {wildcards.object} --out {output:q} --params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


# The one rule that gathers every object's stores: merge waits for its table (not for each store),
# so that `snakemake --batch report=1/K` plans a K-th of the objects at a time (docs/cluster.md,
# "Planning a large run"). The command names no store: the list of 2 x N paths would pass the
# kernel's limit for one argument (128 KiB, about 2,600 paths) long before the paper's counts.
rule report:
    input:
        manifest=config["manifest"],
        evals=expand("results/grasps/{gripper}/{object}/eval.zarr", gripper=GRIPPERS, object=sorted(OBJECTS)),
    output:
        "results/report/objects.tsv",
    params:
        # results/, as the storage plugin (Kubernetes) maps it: four folders above an eval store
        results=lambda w, input: os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(input.evals[0])))),
        grippers=" ".join(f"--gripper-name {g}" for g in GRIPPERS),
    log:
        "results/logs/report/report.log",
    benchmark:
        "results/benchmarks/report/report.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "graspfactory report --manifest {input.manifest:q} --results {params.results:q} {params.grippers} "
        "--out {output:q} > {log:q} 2>&1"


rule decompose:
    input:
        "results/objects/{object}/repair.zarr",
    output:
        directory("results/objects/{object}/convex.zarr"),
    params:
        p=section_json("decompose"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/decompose/{object}.log",
    benchmark:
        "results/benchmarks/decompose/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    shell:
        "graspfactory stage decompose --mesh {input:q} --object {wildcards.object} --out {output:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


rule evaluate:
    input:
        clusters="results/grasps/{gripper}/{object}/clusters.zarr",
        grasps="results/grasps/{gripper}/{object}/collision_free.zarr",
        convex="results/objects/{object}/convex.zarr",
        mesh="results/objects/{object}/repair.zarr",
        spec=gripper_spec,
    output:
        store=directory("results/grasps/{gripper}/{object}/eval.zarr"),
        recording="results/grasps/{gripper}/{object}/eval.rrd",
    params:
        p=section_json("evaluate"),
        seed=config["seed"],
        version=GF_VERSION,
    # per engine (graspfactory.physics.engines.JOBS): one core for sapien and mujoco, two feeding
    # the GPU for mjx
    threads: EVALUATE_THREADS
    log:
        "results/logs/evaluate/{gripper}/{object}.log",
    benchmark:
        "results/benchmarks/evaluate/{gripper}/{object}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=120,
        **EVALUATE_GPU,
    shell:
        "graspfactory stage evaluate --clusters {input.clusters:q} --grasps {input.grasps:q} --convex {input.convex:q} "
        "--mesh {input.mesh:q} --gripper {input.spec:q} --object {wildcards.object} --out {output.store:q} "
        "--out-recording {output.recording:q} --threads {threads} --params {params.p:q} --seed {params.seed} > {log:q} 2>&1"
