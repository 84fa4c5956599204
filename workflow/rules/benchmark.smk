# The grasp-generator benchmark (config["benchmark"], docs/benchmark.md): per gripper, the learned
# baseline trained on the dataset's train split, each baseline scored on its split, and their
# tables side by side. Only where config["benchmark"]["baselines"] names any (rule all asks for the
# tables then); the default run makes the dataset only.

rule train:
    input:
        store="results/dataset/{gripper}.zarr",
        spec=gripper_spec,
    output:
        directory("results/benchmark/{gripper}/model"),
    params:
        seeds=BENCHMARK_SEEDS,
        steps=BENCHMARK["train_steps"],
        version=GF_VERSION,
    threads: 1
    log:
        "results/logs/train/{gripper}.log",
    benchmark:
        "results/benchmarks/train/{gripper}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=120,
    shell:
        "graspfactory train {input.store:q} --gripper {input.spec:q} --out {output:q} --seeds {params.seeds} "
        "--steps {params.steps} --torch-threads {threads} > {log:q} 2>&1"


rule benchmark:
    input:
        unpack(benchmark_inputs),
    output:
        directory("results/benchmark/{gripper}/{baseline}"),
    wildcard_constraints:
        baseline="prior|retrieval|learned",
    params:
        generator=benchmark_generator,
        split=BENCHMARK["split"],
        grasps=BENCHMARK["grasps"],
        seeds=BENCHMARK_SEEDS,
        version=GF_VERSION,
    threads: 2
    log:
        "results/logs/benchmark/{gripper}/{baseline}.log",
    benchmark:
        "results/benchmarks/benchmark/{gripper}/{baseline}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=240,
    shell:
        "graspfactory benchmark {input.store:q} --split {params.split} --gripper {input.spec:q} "
        "--generator {params.generator:q} --grasps {params.grasps} --seeds {params.seeds} --threads {threads} "
        "--out {output:q} > {log:q} 2>&1"


rule benchmark_table:
    input:
        expand("results/benchmark/{{gripper}}/{baseline}", baseline=BASELINES),
    output:
        "results/benchmark/{gripper}/table.md",
    params:
        labels=" ".join(BASELINES),
        version=GF_VERSION,
    log:
        "results/logs/benchmark_table/{gripper}.log",
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "graspfactory benchmark-table {input:q} --labels {params.labels} --out {output:q} > {log:q} 2>&1"
