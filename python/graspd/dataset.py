"""Grasp datasets at scale (docs/dataset.md): one hand over a set of objects and scales, every
grasp judged and accepted or rejected by a rule, resumable, on a local process pool or a Dask
cluster. `import graspd` does not import this module; it needs the `dataset` extra (pyarrow;
rich for the live bar; dask distributed for the Dask executor).

    import graspd.dataset
    graspd.dataset.run("examples/dataset_small.toml", "out/ds", workers=2)
    print(graspd.dataset.format_status(graspd.dataset.status("out/ds"), "out/ds"))

The pieces: dataset_spec (the TOML spec), dataset_rule (the acceptance rule), dataset_units
(objects, units, seeds), dataset_unit (one unit in a worker), dataset_io (atomic files,
manifest, lock), dataset_exec (executors), dataset_table (Parquet), dataset_progress,
dataset_run, dataset_status; dataset_read, dataset_summary (the report), dataset_export."""

from __future__ import annotations

from .dataset_export import FORMATS as EXPORT_FORMATS, export
from .dataset_summary import summary
from .dataset_exec import DaskExecutor, Inline, LocalPool, make_executor
from .dataset_io import read_manifest
from .dataset_rule import Rule
from .dataset_run import run
from .dataset_spec import METRIC_FIELDS, Spec, load_spec, metric_names
from .dataset_status import format_status, status
from .dataset_unit import prepare_object, run_unit
from .dataset_units import grasp_seed, plan_units

__all__ = ["run", "status", "format_status", "load_spec", "Spec", "Rule", "plan_units", "grasp_seed", "run_unit",
           "prepare_object", "read_manifest", "LocalPool", "Inline", "DaskExecutor", "make_executor", "METRIC_FIELDS",
           "metric_names", "summary", "export", "EXPORT_FORMATS"]
