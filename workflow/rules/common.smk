# The configuration as the library's plan (bcead.plan.Plan: validated datasets, targets, files),
# validated when the workflow is parsed. Functions only, each a one-line call into the plan; the
# rules live in the other .smk files.

import shlex

from bcead.config_layers import config_error, workflow_layers
from bcead.data.fetch import export_mirror
from bcead.errors import InputError
from bcead.estimators.names import estimator_names
from bcead.plan import Plan, out_stem_keys, report_files
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

# a bad key is reported in one line, against the file (config/config.yaml, a --configfile
# overlay, or --config) that holds it
CONFIG_LAYERS = workflow_layers(
    "config/config.yaml",
    workflow.overwrite_configfiles,
    workflow.config_settings.config,
)
try:
    validate(config, "../schemas/config.schema.yaml")
    PLAN = Plan.from_config(config, "config/config.yaml")
except (WorkflowError, InputError) as exc:
    raise WorkflowError(config_error(exc, CONFIG_LAYERS)) from None

export_mirror(config["mirror"])  # to bcead fetch; not a rule param (see its docstring)
DATASETS, TARGETS = PLAN.datasets, PLAN.targets
ESTIMATOR_NAMES = PLAN.run_pattern()
SUMMARY_STEMS = "|".join(PLAN.summary_stems())
PROTOCOLS = PLAN.protocol_pattern()


def spec(wildcards):
    """The dataset of a job (bcead.datasets.Dataset)."""
    return PLAN.dataset(wildcards.dataset)


def spec_file(wildcards):
    return PLAN.spec_file(wildcards.dataset)


def compute(group, key):
    return config["compute"][group][key]


def pairs(files):
    """``est=path est=path`` arguments of bcead report."""
    return " ".join(f"{est}={path}" for est, path in files.items())


def runs(kind):
    """Input function: one file of ``kind`` per estimator of the job's dataset."""
    return lambda wildcards: list(PLAN.run_files(wildcards.dataset, kind).values())


def in_group(wildcards):
    """Input guard: results/<group>/<dataset>/ must be the dataset's own folder."""
    folder = PLAN.result_dir(wildcards.dataset)
    if folder != f"results/{wildcards.group}/{wildcards.dataset}":
        raise WorkflowError(f"{wildcards.dataset}: its results belong under {folder}/")
    return []


def option(flag, values):
    """``flag v1 v2 ...`` (shell-quoted) when ``values`` is not empty, else nothing."""
    return f"{flag} {' '.join(shlex.quote(str(v)) for v in values)}" if values else ""


def bootstrap_stem(wildcards):
    """Stem of the job's dataset's bootstrap files (rule bootstrap)."""
    return PLAN.bootstrap_stem(wildcards.dataset)


def bootstrap_files(wildcards):
    """Input function: the job's dataset's bootstrap files (rule bootstrap)."""
    return PLAN.bootstrap_files(wildcards.dataset)


def bootstrap_options():
    """``--resamples N --level L --seed S [--block B]`` of bcead report bootstrap."""
    return PLAN.bootstrap_options(config["evaluation"]["bootstrap"])
