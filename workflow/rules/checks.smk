# Checks that need the rules or the DAG. check_config (names against the rules, registry
# entries) is called from the Snakefile once all rules are defined; the fail-fast availability
# check runs from onstart (real runs only, never dry runs). Functions only.


def check_config():
    """Dataset and target names against the rules, and every registry file they name."""
    try:
        PLAN.check_names([r.name for r in workflow.rules])
        PLAN.check_files()
    except InputError as exc:
        raise WorkflowError(str(exc)) from None


def check_downloads_available():
    """Stop before any job runs if a file the scheduled fetch jobs need cannot be obtained."""
    jobs = workflow.dag.needrun_jobs()
    message = PLAN.unobtainable(
        [j.wildcards_dict for j in jobs if j.rule.name == "fetch"]
    )
    if message:
        raise WorkflowError(message)
