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
    return spec(wildcards).reference_file()


def simulated_labels(wildcards):
    """The injected-fault labels of a replay or demo dataset (none for real data)."""
    return PLAN.labels_files(wildcards.dataset)


def trace_errors(wildcards):
    """Each estimator's errors, when the ground traces draw them."""
    return runs("errors")(wildcards) if config["report"]["trace_estimators"] else []


def trace_option(wildcards):
    files = PLAN.run_files(wildcards.dataset, "errors")
    return f"--errors {pairs(files)}" if config["report"]["trace_estimators"] else ""
