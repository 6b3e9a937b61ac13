# Input and params functions of the rules (functions only), each a short call into the plan.


def simulation_inputs(wildcards):
    """The spec (of the simulation's first dataset) and the files a replay is made from."""
    first = PLAN.simulation_dataset(wildcards.simulation)
    return {"spec": PLAN.spec_file(first.name), **first.simulation_inputs()}


def simulations(simulator):
    """The simulations of ``replay`` or ``demo``, as a wildcard regex."""
    return "|".join(PLAN.simulations(simulator)) or "(?!)"


def observation_inputs(wildcards):
    """The spec and every file of the dataset's observation table."""
    return {"spec": spec_file(wildcards), **spec(wildcards).table_files()}


def reference_file(wildcards):
    """The dataset's reference file ([] for a static reference)."""
    return spec(wildcards).reference_inputs()


def reference_options(wildcards):
    """The options naming the reference: a file and its format, or --static-reference."""
    return spec(wildcards).reference_options()


def simulated_labels(wildcards):
    """The injected-fault labels of a replay or demo dataset (none for real data)."""
    return PLAN.labels_files(wildcards.dataset)


def trace_errors(wildcards):
    """Each estimator's errors, when the ground traces draw them."""
    return runs("errors")(wildcards) if config["report"]["trace_estimators"] else []


def trace_option(wildcards):
    files = PLAN.run_files(wildcards.dataset, "errors")
    return f"--errors {pairs(files)}" if config["report"]["trace_estimators"] else ""


def detail_runs(kind):
    """Input function: the runs of ``kind`` of the dataset's detail estimators."""
    return lambda wildcards: list(detail_files(wildcards, kind).values())


def detail_pairs(kind):
    """Params function: ``est=path ...`` of those runs (bcead report)."""
    return lambda wildcards: pairs(detail_files(wildcards, kind))


def detail_files(wildcards, kind):
    names = PLAN.detail_estimators(wildcards.dataset)
    return PLAN.run_files(wildcards.dataset, kind, names)


def reference_label(wildcards):
    return spec(wildcards).reference_label


def dataset_title(wildcards):
    return spec(wildcards).title


def run_pairs(kind):
    """Params function: ``est=path ...`` of the job's runs of ``kind`` (bcead report)."""
    return lambda wildcards: pairs(PLAN.run_files(wildcards.dataset, kind))


def labels_option(wildcards, input):
    return f"--labels {input.labels}" if input.labels else ""


def report_outputs(groups):
    """Outputs of a report rule (bcead.plan.report_files), the first of each stem shown."""
    files = report_files(groups).items()
    return {
        key: shown(path, caption) if caption else path for key, (path, caption) in files
    }


def shown(path, caption):
    where = {"category": "{group}", "subcategory": "{dataset}"}
    return report(path, caption=f"../report/{caption}.rst", **where)


def out_stems(groups):
    """Params ``<prefix>stem``: each output group's first file without its extension."""
    return {name: stem_param(key) for name, key in out_stem_keys(groups).items()}


def stem_param(key):
    return lambda wildcards, output: output[key].rsplit(".", 1)[0]
