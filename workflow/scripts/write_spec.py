"""Write one dataset's resolved spec (bcead.datasets.Dataset) as YAML.

Input: ``snakemake.params.spec``, the resolved mapping of the dataset (``Dataset.to_dict``);
output: ``snakemake.output[0]``, read by ``--spec`` of bcead observations, simulate and estimate.
"""

import logging

from bcead.datasets import Dataset

if __name__ == "__main__":
    logging.basicConfig(filename=snakemake.log[0], level=logging.INFO)  # noqa: F821
    mapping = dict(snakemake.params.spec)  # noqa: F821
    spec = Dataset.from_config(mapping.pop("name"), mapping, source="config/config.yaml")
    spec.write(snakemake.output[0])  # noqa: F821
    logging.info("wrote %s", snakemake.output[0])  # noqa: F821
