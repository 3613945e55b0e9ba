"""Batch fits of many runners on Dask distributed, their result table, and the population defaults.

`run_batch(rows, out_dir)` fits every manifest row (gaitfit.io.manifest) on a LocalCluster or
an existing scheduler, resumably; `fit_runner` is the one task; `input_hash` the resume key.
"""
from gaitfit.batch._hash import input_hash as input_hash
from gaitfit.batch._results import COLUMNS as COLUMNS
from gaitfit.batch._results import read_table as read_table
from gaitfit.batch._run import check_scheduler as check_scheduler
from gaitfit.batch._run import run_batch as run_batch
from gaitfit.batch._worker import fit_runner as fit_runner
from gaitfit.batch._worker import xla_environment as xla_environment
from gaitfit.batch._results import USABLE_STATUSES as USABLE_STATUSES
