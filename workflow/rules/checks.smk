# Checks that need the rules or the DAG. check_config (names against the rules, registry
# entries) is called from the Snakefile once all rules are defined; the fail-fast availability
# check runs from onstart (real runs only, never dry runs). Functions only.


def check_config():
    """Dataset and target names against the rules, and every registry file they name."""
    from bcead.data.registry import load_registry

    try:
        PLAN.check_names([r.name for r in workflow.rules], "config/config.yaml")
        PLAN.check_files(load_registry(config["registry"]), "config/config.yaml")
    except InputError as exc:
        raise WorkflowError(str(exc)) from None


def check_downloads_available():
    """Stop before any job runs if a file the scheduled fetch jobs need cannot be obtained."""
    from bcead.data.availability import unobtainable_message

    if not config["fetch"]["check_before_run"]:
        return
    jobs = [
        j.wildcards_dict for j in workflow.dag.needrun_jobs() if j.rule.name == "fetch"
    ]
    message = unobtainable_message(
        jobs,
        config["registry"],
        config["mirror"],
        probe_network=config["fetch"]["probe_network"],
    )
    if message:
        raise WorkflowError(message)
