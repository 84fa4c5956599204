# Dataset stages (the only rules that aggregate across objects): split -> merge -> stats, per gripper.


rule split:
    input:
        manifest=config["manifest"],
    output:
        table="results/dataset/split.tsv",
        lists=expand("results/dataset/split/{split}.txt", split=["train", "val", "test"]),
    params:
        lists=lambda w, output: os.path.dirname(output.lists[0]),
        p=section_json("split"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/split/split.log",
    benchmark:
        "results/benchmarks/split/split.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "graspfactory stage split --manifest {input.manifest:q} --out {output.table:q} "
        "--out-lists {params.lists:q} --params {params.p:q} --seed {params.seed} > {log:q} 2>&1"


rule merge:
    input:
        manifest=config["manifest"],
        split="results/dataset/split.tsv",
        # every object's stores, through the report that gathers them (rule report): merge reads
        # them from results/ by the path grammar
        report="results/report/objects.tsv",
        spec=gripper_spec,
    output:
        store=directory("results/dataset/{gripper}.zarr"),
        manifest="results/dataset/{gripper}.manifest.json",
    params:
        results=lambda w, input: os.path.dirname(os.path.dirname(input.split)),
        p=section_json("dataset"),
        # the config the dataset was made with: not the benchmark's section, which scores it
        # afterwards (a change there must not rebuild the dataset)
        config=lambda w: json.dumps({k: v for k, v in config.items() if k != "benchmark"}, sort_keys=True),
        version=GF_VERSION,
    threads: 2
    log:
        "results/logs/merge/{gripper}.log",
    benchmark:
        "results/benchmarks/merge/{gripper}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=120,
    shell:
        "graspfactory stage merge --manifest {input.manifest:q} --split {input.split:q} --results {params.results:q} "
        "--gripper {input.spec:q} --out {output.store:q} --out-manifest {output.manifest:q} "
        "--params {params.p:q} --full-config {params.config:q} --threads {threads} > {log:q} 2>&1"


rule stats:
    input:
        "results/dataset/{gripper}.zarr",
    output:
        table="results/dataset/stats/{gripper}/objects.tsv",
        summary="results/dataset/stats/{gripper}/summary.json",
        plots=multiext("results/dataset/stats/{gripper}/", "mesh_metrics.svg", "coverage.svg", "success_rate.svg"),
        mesh_metrics=report("results/dataset/stats/{gripper}/mesh_metrics.png", caption="../report/mesh_metrics.rst",
                            category="Dataset", subcategory="{gripper}", labels={"gripper": "{gripper}", "figure": "mesh metrics"}),
        coverage=report("results/dataset/stats/{gripper}/coverage.png", caption="../report/coverage.rst",
                        category="Dataset", subcategory="{gripper}", labels={"gripper": "{gripper}", "figure": "grasp coverage"}),
        success=report("results/dataset/stats/{gripper}/success_rate.png", caption="../report/success_rate.rst",
                       category="Dataset", subcategory="{gripper}", labels={"gripper": "{gripper}", "figure": "success rate"}),
    params:
        out_dir=lambda w, output: os.path.dirname(output.table),
        p=section_json("stats"),
        seed=config["seed"],
        version=GF_VERSION,
    log:
        "results/logs/stats/{gripper}.log",
    benchmark:
        "results/benchmarks/stats/{gripper}.tsv"
    conda:
        "../../envs/graspfactory.yaml"
    resources:
        mem_mb=4000,
        runtime=30,
    shell:
        "graspfactory stats --dataset {input:q} --out {params.out_dir:q} "
        "--params {params.p:q} --seed {params.seed} > {log:q} 2>&1"
